#!/usr/bin/python3
"""Figures of an aqueous run folder, drawn from its HDF5/JSON outputs.

Usage: /usr/bin/python3 scripts/figures.py OUT_DIR
Writes OUT_DIR/figures/*.png. One plotting route for the whole project:
Debian's matplotlib + h5py, reading only what the C++ code wrote.
"""
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plane(h5, name, field):
    """Returns (U, V, Z) in mm for a regular-grid plane written by io::write_plane_field."""
    g = h5["planes"][name]
    z = g[field][...]
    n_v, n_u = z.shape
    du, dv = g.attrs["spacing"]
    origin = np.asarray(g.attrs["origin"])
    axis_u = np.asarray(g.attrs["axis_u"])
    axis_v = np.asarray(g.attrs["axis_v"])
    u0 = float(origin @ axis_u)
    v0 = float(origin @ axis_v)
    u = (u0 + du * np.arange(n_u)) * 1e3
    v = (v0 + dv * np.arange(n_v)) * 1e3
    return u, v, z


PLANE_LABELS = {
    "mid_sagittal": ("x [mm] (superior +)", "z [mm] (optical axis)"),
    "horizontal": ("y [mm] (nasal +)", "z [mm] (optical axis)"),
}


def temperature_figure(out_dir, fig_dir):
    path = os.path.join(out_dir, "heat.h5")
    if not os.path.exists(path):
        return None
    summary = json.load(open(os.path.join(out_dir, "heat_summary.json")))
    with h5py.File(path, "r") as h5:
        names = [n for n in ("mid_sagittal", "horizontal") if n in h5.get("planes", {})]
        fig, axes = plt.subplots(len(names), 1, figsize=(8, 3.2 * len(names)), constrained_layout=True)
        axes = np.atleast_1d(axes)
        for ax, name in zip(axes, names):
            u, v, z = plane(h5, name, "temperature_C")
            cs = ax.contourf(u, v, z, levels=24, cmap="coolwarm")
            ax.contour(u, v, z, levels=12, colors="k", linewidths=0.3)
            ax.set_aspect("equal")
            ax.set_xlabel(PLANE_LABELS[name][0])
            ax.set_ylabel(PLANE_LABELS[name][1])
            ax.set_title(f"Temperature, {name.replace('_', '-')} plane")
            fig.colorbar(cs, ax=ax, label="T [°C]")
    fig.suptitle(
        f"Steady heat, eq. (3) — scenario '{summary['scenario']}', preset '{summary['preset']}': "
        f"AC mean {summary['ac_mean_temperature_C']:.3f} °C"
    )
    out = os.path.join(fig_dir, "temperature_midplanes.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def main(argv):
    if len(argv) != 2:
        print("usage: figures.py OUT_DIR", file=sys.stderr)
        return 2
    out_dir = argv[1]
    if not os.path.isdir(out_dir):
        print(f"figures.py: output folder '{out_dir}' does not exist", file=sys.stderr)
        return 2
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    made = [f for f in (temperature_figure(out_dir, fig_dir),) if f]
    for f in made:
        print(f"figures: wrote {f}")
    if not made:
        print(f"figures.py: nothing to plot in '{out_dir}'", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
