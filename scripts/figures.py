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


def midplane_figure(out_dir, fig_dir, stem, draw, title, png_name):
    """One panel per mid-plane of OUT_DIR/<stem>.h5; draw(ax, h5, plane_name) fills a panel
    and returns its mappable and colour-bar label; title(summary) is the figure title."""
    path = os.path.join(out_dir, f"{stem}.h5")
    if not os.path.exists(path):
        return None
    summary = json.load(open(os.path.join(out_dir, f"{stem}_summary.json")))
    with h5py.File(path, "r") as h5:
        names = [n for n in ("mid_sagittal", "horizontal") if n in h5.get("planes", {})]
        fig, axes = plt.subplots(len(names), 1, figsize=(8, 3.2 * len(names)), constrained_layout=True)
        for ax, name in zip(np.atleast_1d(axes), names):
            mappable, label = draw(ax, h5, name)
            ax.set_aspect("equal")
            ax.set_xlabel(PLANE_LABELS[name][0])
            ax.set_ylabel(PLANE_LABELS[name][1])
            ax.set_title(name.replace("_", "-") + " plane")
            fig.colorbar(mappable, ax=ax, label=label)
    fig.suptitle(title(summary), fontsize=10)
    out = os.path.join(fig_dir, png_name(summary))
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def draw_temperature(ax, h5, name):
    u, v, z = plane(h5, name, "temperature_C")
    cs = ax.contourf(u, v, z, levels=24, cmap="coolwarm")
    ax.contour(u, v, z, levels=12, colors="k", linewidths=0.3)
    return cs, "T [°C]"


def draw_flow(ax, h5, name):
    """Figure 2 analogue: speed contours with in-plane streamlines."""
    u, v, speed = plane(h5, name, "speed_um_s")
    _, _, vu = plane(h5, name, "velocity_u_um_s")
    _, _, vv = plane(h5, name, "velocity_v_um_s")
    inside = np.isfinite(speed)
    cs = ax.contourf(u, v, np.ma.masked_where(~inside, speed), levels=24, cmap="viridis")
    ax.streamplot(u, v, np.where(inside, vu, 0.0), np.where(inside, vv, 0.0), density=1.6,
                  color="w", linewidth=0.5, arrowsize=0.6)
    ax.contour(u, v, inside.astype(float), levels=[0.5], colors="k", linewidths=0.6)
    return cs, "|u| [µm/s]"


def temperature_figure(out_dir, fig_dir):
    return midplane_figure(
        out_dir, fig_dir, "heat", draw_temperature,
        lambda s: f"Steady heat, eq. (3) — scenario '{s['scenario']}', preset '{s['preset']}': "
                  f"AC mean {s['ac_mean_temperature_C']:.3f} °C",
        lambda s: "temperature_midplanes.png")


def flow_figure(out_dir, fig_dir):
    return midplane_figure(
        out_dir, fig_dir, "flow", draw_flow,
        lambda s: f"Steady flow, eqs. (1)-(2) — '{s['scenario']}', {s['posture']}, preset '{s['preset']}': "
                  f"AC mean {s['ac_mean_velocity_um_s']:.1f} µm/s, max {s['max_velocity_um_s']:.0f} µm/s",
        lambda s: f"flow_midplanes_{s['posture'].replace(',', '_')}.png")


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
    made = [f for f in (temperature_figure(out_dir, fig_dir), flow_figure(out_dir, fig_dir)) if f]
    for f in made:
        print(f"figures: wrote {f}")
    if not made:
        print(f"figures.py: nothing to plot in '{out_dir}'", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
