#!/usr/bin/env python3
"""Why an injection field is hard to reduce: how far the bolus moves in the first output
intervals and how well a reduced basis represents each output state (docs/rom.md).

    /usr/bin/python3 scripts/injection_early_states.py ROM.h5 RUN/transport.h5

ROM.h5: written by `aqueous train` with the injection route (basis, mass, M_eff, A);
RUN/transport.h5: `aqueous transport --route injection` at a point the ROM was not trained on.
Prints the bolus centroid and spread at the first output times, the share of the first
states in the trapezoidal L2(0,T; M) norm, and the relative M-norm best-approximation error
per output time and over [0, T] in span(Phi) and span(Phi, c0). Needs numpy, scipy, h5py.
"""
import sys

import h5py
import numpy as np
import scipy.sparse as sp


def csc(group):
    # Eigen column-major storage: outer = column starts, inner = row indices
    outer = group["outer"][:]
    return sp.csc_matrix((group["values"][:], group["inner"][:], outer), shape=(len(outer) - 1,) * 2)


def main(rom_path, run_path):
    rom = h5py.File(rom_path, "r")
    M = csc(rom["mass"])
    Phi = rom["routes/injection/basis"][:].T
    run = h5py.File(run_path, "r")
    fields = run["fields/concentration"]
    C = np.stack([fields[str(k)][:] for k in range(len(fields))], axis=1)
    X = run["mesh/vertices"][:]
    if C.shape[0] != Phi.shape[0]:
        sys.exit(f"{run_path}: {C.shape[0]} dofs, the ROM has {Phi.shape[0]} (another mesh?)")
    lumped = M @ np.ones(M.shape[0])
    norm2 = np.einsum("ij,ij->j", C, M @ C)
    w = np.ones(C.shape[1])
    w[0] = w[-1] = 0.5
    print(f"{C.shape[0]} dofs, {C.shape[1]} output times; c0 nonzero at {np.count_nonzero(C[:, 0])} dofs")
    for k in range(min(4, C.shape[1])):
        m = lumped * C[:, k]
        centre = (X * m[:, None]).sum(0) / m.sum()
        spread = np.sqrt(((X - centre) ** 2 * m[:, None]).sum() / m.sum())
        print(f"  t_{k}: centroid {np.round(centre * 1e3, 2)} mm, spread {spread * 1e3:.2f} mm")
    print(f"share of the L2(0,T) norm^2: t_0 {w[0] * norm2[0] / (w @ norm2):.3f}, "
          f"t_0..t_5 {(w[:6] @ norm2[:6]) / (w @ norm2):.3f}")
    for name, B in (("span(Phi)", Phi), ("span(Phi, c0)", np.column_stack([Phi, C[:, 0]]))):
        G = B.T @ (M @ B)
        E = C - B @ np.linalg.lstsq(G, B.T @ (M @ C), rcond=1e-13)[0]
        e2 = np.einsum("ij,ij->j", E, M @ E)
        per_time = np.sqrt(e2 / norm2)
        picks = [k for k in (0, 1, 2, 5, 10, 50, 100, 200) if k < C.shape[1]]
        print(f"{name}: rank {B.shape[1]}, best approximation over [0,T] {np.sqrt(w @ e2 / (w @ norm2)):.4f}; "
              + ", ".join(f"t_{k} {per_time[k]:.3f}" for k in picks))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
