#!/usr/bin/python3
"""Figures of an aqueous output folder, drawn from its HDF5/CSV/JSON outputs.

Usage: /usr/bin/python3 scripts/figures.py [--wait] OUT_DIR
Writes OUT_DIR/figures/*.png and prints their paths. With --wait (a command that starts it
ahead of its data) it loads its libraries, then draws once "draw" arrives on stdin. One plotting route for the
whole project: Debian's matplotlib + h5py, reading only what the C++ code wrote
(plus the literature table data/literature/shen2020_dog_aqueous_humour.csv).

What is drawn depends on what OUT_DIR holds (sub-folders that are transport or
compare-routes folders, e.g. a run's routes/ and its injection/implant/lens, are
visited too; their PNGs also go to OUT_DIR/figures/, named by route):
  heat.h5, flow.h5            temperature_midplanes.png, flow_midplanes_<posture>.png (Fig. 2 top)
  transport_summary.json      transport_<route>_planes.png   mid-sagittal (and horizontal) c at t* = 0, 0.5, 1
   (+ metrics.csv, .h5)       transport_<route>_metrics.png  mass fractions, AC/quadrant means, CV vs t*
                              implant_vs_shen2020.png        implant only: AC mean vs Shen 2020 dog Cav (Fig. 2 bottom)
  compare_routes.csv          routes_retention.png (Fig. 5), routes_cv.png (Fig. 4), routes_planes.png (Fig. 3)
   (+ particles/<route>)      compare-routes --particles: particle_cv.png (Fig. 8, with the checks of
                              compare_routes.json) and particle_trajectories_<route>.png (Fig. 7)
  explore.csv + explore.json  explore_<route>.png   heat maps of a reduced-model grid (aqueous explore)
  *.singular_values.csv       pod_singular_values.png  POD singular-value decay per route (aqueous train)
  particle_summary.json       particle_trajectories_<route>.png  Fig. 7: paths to early/intermediate/late age, by speed
   (+ particles.h5)           particle_cv_<route>.png; particle_cv.png for a folder of particle runs (Fig. 8):
                              particle CV vs t* (+- batching error; dotted: the release-convolution
                              estimate of the release routes) per route, with the dissolved CV of a
                              compare_routes.csv in the folder or its parent
  saccade.csv + saccade_summary.json  saccade_<A>deg.png  omega(t), corneal WSS (Fig. 2 middle), KE' (aqueous saccade)
  saccade_transport.h5 + .csv        saccade_<A>deg_transport.png  Figure 6: drug with and without the saccade (--transport)
  reproduce.json              (aqueous reproduce) each step's figures under figures/steps/, then the paper's
                              fig2_flow.png ... fig8_particle_cv.png and rom_explore_<route>.png
A missing optional input prints one "figures: skip ..." line; nothing else is skipped silently.
"""
import csv
import json
import os
import signal
import sys

if __name__ == "__main__" and "--wait" in sys.argv[1:2] and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
    # started ahead by a command that handles Ctrl-C itself: end quietly, no traceback
    # (an ignored SIGINT, as under nohup, stays ignored)
    signal.signal(signal.SIGINT, signal.SIG_DFL)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.colors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402


def h5open(path):
    """An HDF5 file for reading; h5py is imported here, so figures that need no HDF5 (explore) start faster."""
    import h5py
    return h5py.File(path, "r")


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
    with h5open(path) as h5:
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


# ---------------------------------------------------------------------------
# Transport (eqs. (4)-(7)): one run folder of `aqueous transport`, and the three
# routes of `aqueous compare-routes` (paper §3.2-3.3, Figures 2 bottom, 3, 4, 5).

ROUTES = ("injection", "implant", "lens")
ROUTE_COLOURS = {"injection": "tab:blue", "implant": "tab:red", "lens": "tab:green"}
QUADRANTS = (("q1", "superior-nasal"), ("q2", "superior-temporal"), ("q3", "inferior-temporal"),
             ("q4", "inferior-nasal"))
SHEN_CSV = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "data", "literature",
                        "shen2020_dog_aqueous_humour.csv")


def skip(what, path):
    print(f"figures: skip {what}: no {path}")
    return None


def read_table(path):
    """A numeric CSV with a header row, as {column: 1-D array}."""
    a = np.genfromtxt(path, delimiter=",", names=True)
    return {n: np.atleast_1d(a[n]) for n in a.dtype.names}


def time_unit(span_s):
    """(factor_s, name) of the largest unit of which span_s holds at least two."""
    for name, f in (("d", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if span_s >= 2 * f:
            return f, name
    return 1.0, "s"


def duration(t_s):
    f, name = time_unit(t_s)
    return f"{t_s / f:.3g} {name}"


def add_time_axis(ax, t_char_s, t_end_star):
    """Physical time on the top axis: t = t* · t_char (t* differs in meaning between routes)."""
    f, name = time_unit(t_char_s * t_end_star)
    top = ax.secondary_xaxis("top", functions=(lambda ts: ts * t_char_s / f, lambda t: t * f / t_char_s))
    top.set_xlabel(f"t [{name}]")


def load_summary(run_dir):
    path = os.path.join(run_dir, "transport_summary.json")
    return json.load(open(path)) if os.path.exists(path) else None


def concentration_planes(h5, kind):
    """[(t_star, t_s, U, V, C)] of the planes '<kind>_tstar_*' sorted by t*; C in ng/mL, NaN outside the fluid."""
    names = [n for n in h5.get("planes", {}) if n.startswith(kind + "_tstar_")]
    out = []
    for n in names:
        u, v, z = plane(h5, n, "concentration_ng_ml")
        attrs = h5["planes"][n].attrs
        out.append((float(attrs["t_star"]), float(attrs["t_s"]), u, v, z))
    return sorted(out, key=lambda p: p[0])


def colour_scale(fields):
    """(levels, norm, is_log) shared by all panels. Log when the largest value exceeds the pooled
    median by more than a decade (a plume near a source over a mixed bulk, or routes of very different
    concentration: linear would paint the bulk one colour); the log floor keeps each panel >= 2 decades
    below its own 95th percentile, so a weak route still shows its plume on a scale set by a strong one."""
    live = [z[np.isfinite(z)] for z in fields]
    live = [z for z in live if z.size and z.max() > 0]
    if not live:
        return np.linspace(0.0, 1.0, 25), matplotlib.colors.Normalize(0.0, 1.0), False
    pooled = np.concatenate(live)
    hi = float(pooled.max())
    median = float(np.median(pooled))
    if median > 0 and hi / median <= 10:
        levels = matplotlib.ticker.MaxNLocator(24).tick_values(0.0, hi)
        return levels, matplotlib.colors.Normalize(levels[0], levels[-1]), False
    lo = max(hi * 1e-8, min(float(np.percentile(z, 95)) for z in live) / 100)
    n_decades = np.log10(hi / lo)
    levels = np.logspace(np.log10(lo), np.log10(hi), max(13, int(4 * n_decades) + 1))
    return levels, matplotlib.colors.LogNorm(lo, hi), True


def draw_concentration(ax, u, v, z, levels, norm):
    """Filled contours of c (clipped into the common scale), the fluid outline from the NaN mask,
    and dotted white lines around negative undershoots when they exceed 0.1 % of the panel max."""
    inside = np.isfinite(z)
    clipped = np.ma.masked_where(~inside, np.clip(np.where(inside, z, 0.0), levels[0], levels[-1]))
    cs = ax.contourf(u, v, clipped, levels=levels, norm=norm, cmap="viridis")
    ax.contour(u, v, inside.astype(float), levels=[0.5], colors="k", linewidths=0.6)
    z_max = np.nanmax(np.abs(z)) if inside.any() else 0.0
    if z_max > 0 and np.nanmin(z) < -1e-3 * z_max:
        ax.contour(u, v, np.ma.masked_invalid(z), levels=[0.0], colors="w", linewidths=0.6, linestyles=":")
    if z_max == 0:
        ax.text(0.5, 0.5, "c = 0 (no drug in the fluid yet)", transform=ax.transAxes, ha="center", va="center",
                fontsize=8, color="w")
    ax.set_aspect("equal")
    return cs


def panel_title(t_star, t_s, z):
    return (f"t* = {t_star:.2f} (t = {duration(t_s)}): max {np.nanmax(z):.3g}, "
            f"min {np.nanmin(z):.2g} ng/mL")


def colourbar(fig, cs, axes, is_log):
    cb = fig.colorbar(cs, ax=axes, shrink=0.9, pad=0.01)
    cb.set_label("c [ng/mL]" + (" (log scale)" if is_log else ""))
    if is_log:
        cb.locator = matplotlib.ticker.LogLocator()
        cb.formatter = matplotlib.ticker.LogFormatterSciNotation()
        cb.update_ticks()
    return cb


def transport_planes_figure(run_dir, fig_dir, s):
    """c on the mid-sagittal (and horizontal) plane at the sampled t* of one route, one colour scale."""
    path = os.path.join(run_dir, "transport.h5")
    if not os.path.exists(path):
        return skip(f"transport_{s['route']}_planes.png", path)
    with h5open(path) as h5:
        rows = [(k, concentration_planes(h5, k)) for k in ("mid_sagittal", "horizontal")]
    rows = [(k, p) for k, p in rows if p]
    if not rows:
        return skip(f"transport_{s['route']}_planes.png", f"concentration planes in {path}")
    n_t = max(len(p) for _, p in rows)
    levels, norm, is_log = colour_scale([q[4] for _, p in rows for q in p])
    fig, axes = plt.subplots(len(rows), n_t, figsize=(5.0 * n_t, 1.9 * len(rows) + 0.8),
                             constrained_layout=True, squeeze=False)
    for r, (kind, planes) in enumerate(rows):
        for c, ax in enumerate(axes[r]):
            if c >= len(planes):
                ax.set_axis_off()
                continue
            t_star, t_s, u, v, z = planes[c]
            cs = draw_concentration(ax, u, v, z, levels, norm)
            ax.set_title(panel_title(t_star, t_s, z), fontsize=8)
            ax.set_xlabel(PLANE_LABELS[kind][0])
            ax.set_ylabel(kind.replace("_", "-") + "\n" + PLANE_LABELS[kind][1])
    colourbar(fig, cs, axes, is_log)
    fig.suptitle(f"Drug concentration, route '{s['route']}', eqs. (4)-(7): dose {s['dose']['ug']:.3g} µg, "
                 f"preset '{s.get('mesh_preset', '?')}', t* = t / t_char, t_char = {duration(s['t_char_s'])} "
                 f"({s['t_char_definition']}); dotted white: c < 0 (numerical undershoot)", fontsize=9)
    out = os.path.join(fig_dir, f"transport_{s['route']}_planes.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def transport_metrics_figure(run_dir, fig_dir, s):
    """Dose fractions (AC+PC retention, cleared, left in the source), AC mean and quadrant means, CV vs t*."""
    path = os.path.join(run_dir, "metrics.csv")
    if not os.path.exists(path):
        return skip(f"transport_{s['route']}_metrics.png", path)
    m = read_table(path)
    t = m["t_star"]
    fig, (ax_m, ax_c, ax_cv) = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)

    ax_m.plot(t, m["cleared"], color="tab:orange", label="cleared (left through the outflow)")
    ax_m.plot(t, m["in_source"], color="tab:purple", label="still in the source")
    ax_ret, where, scale = ax_m, "", 1.0
    if 0 < np.max(m["retention"]) < 0.05:  # too small to see next to the others: own axis, own scale
        ax_ret, where = ax_m.twinx(), ", right axis"
        scale = 10.0 ** np.floor(np.log10(np.max(m["retention"])))
        ax_ret.set_ylabel(f"retention [{scale:.0e} × dose] (dashed)")
    ax_ret.plot(t, m["retention"] / scale, color="k", ls="--", label=f"retention (in the fluid{where})")
    if ax_ret is not ax_m:
        ax_ret.set_ylim(0, 1.1 * np.max(m["retention"]) / scale)
    handles = ax_m.get_legend_handles_labels()[0]
    if ax_ret is not ax_m:
        handles += ax_ret.get_legend_handles_labels()[0]
    ax_m.legend(handles=handles, fontsize=8, loc="center right")
    ax_m.set_ylim(-0.02, 1.02)
    ax_m.set_ylabel("fraction of dose [-]")
    ax_m.set_title("(a) mass balance (dose-normalised)", fontsize=9)

    for q, label in QUADRANTS:
        ax_c.plot(t, m[q], lw=0.8, label=f"{q} {label}")
    ax_c.plot(t, m["mean_ac_ng_ml"], color="k", lw=1.8, label="AC mean")
    positive = m["mean_ac_ng_ml"][m["mean_ac_ng_ml"] > 0]
    if positive.size and positive.max() / positive.min() > 100:
        ax_c.set_yscale("log")
    ax_c.set_ylabel("concentration [ng/mL]")
    ax_c.legend(fontsize=7, title="AC quadrant means", title_fontsize=7)
    ax_c.set_title("(b) anterior-chamber concentration", fontsize=9)

    has_drug = m["mean_ac_ng_ml"] > 0  # CV is undefined (written 0) before any drug reaches the AC
    ax_cv.plot(t[has_drug], m["cv"][has_drug], color="k")
    cv = m["cv"][has_drug & (m["cv"] > 0)]
    if cv.size and cv.max() / cv.min() > 10:
        ax_cv.set_yscale("log")
    else:
        ax_cv.set_ylim(0, 1.15 * max(np.max(m["cv"]), 1e-12))
        ax_cv.ticklabel_format(axis="y", useOffset=False)
    ax_cv.set_ylabel("CV of the four quadrant means [-]")
    ax_cv.set_title("(c) spatial non-uniformity", fontsize=9)

    for ax in (ax_m, ax_c, ax_cv):
        ax.set_xlabel("t* = t / t_char [-]")
        ax.grid(alpha=0.3)
        add_time_axis(ax, s["t_char_s"], t[-1])
    fig.suptitle(f"Route '{s['route']}', dose {s['dose']['ug']:.3g} µg, preset '{s.get('mesh_preset', '?')}': "
                 f"t_char = {duration(s['t_char_s'])} ({s['t_char_definition']}); peak AC mean "
                 f"{s['peak_mean_ac_ng_ml']:.3g} ng/mL at t* = {s['t_star_of_peak']:.2f}; "
                 f"mass balance max rel. error {s['mass_balance_max_rel_error']:.1e}", fontsize=9)
    out = os.path.join(fig_dir, f"transport_{s['route']}_metrics.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def shen_dog_rows():
    """[(dose_ug, Cav_ng_ml)] of the measured dog rows of Shen et al. 2020 Table 2, sorted by dose."""
    import csv
    rows = [r for r in csv.DictReader(open(SHEN_CSV)) if r["species"] == "dog"]
    return sorted((float(r["implant_dose_ug"]), float(r["concentration_ng_ml"])) for r in rows)


def implant_vs_shen_figure(run_dir, fig_dir, s):
    """Figure 2 bottom: our implant AC mean vs time against the dog steady-state averages (no time
    axis in Table 2, so each dose is a horizontal level), plus the dog level interpolated to our dose."""
    name = "implant_vs_shen2020.png"
    path = os.path.join(run_dir, "metrics.csv")
    if not os.path.exists(path):
        return skip(name, path)
    if not os.path.exists(SHEN_CSV):
        return skip(name, os.path.normpath(SHEN_CSV))
    m = read_table(path)
    dog = shen_dog_rows()
    t_d = m["t_s"] / 86400.0
    c = m["mean_ac_ng_ml"]
    q = np.vstack([m[k] for k, _ in QUADRANTS])
    fig, ax = plt.subplots(figsize=(9, 5), constrained_layout=True)
    ax.fill_between(t_d, q.min(axis=0), q.max(axis=0), color="tab:red", alpha=0.2, lw=0,
                    label="model, range of the 4 AC quadrant means")
    ax.plot(t_d, c, color="tab:red", lw=2, label=f"model, AC mean ({s['dose']['ug']:.3g} µg implant)")
    greys = plt.cm.Greys(np.linspace(0.45, 0.9, len(dog)))
    for (dose, cav), col in zip(dog, greys):
        ax.axhline(cav, color=col, lw=1.2)
        ax.text(t_d[-1], cav, f" dog {dose:.0f} µg: {cav:.3g} ng/mL", color=col, va="center", ha="left", fontsize=8)
    ax.axhspan(dog[0][1], dog[-1][1], color="0.5", alpha=0.08,
               label=f"Shen 2020 dog Cav, {dog[0][0]:.0f}-{dog[-1][0]:.0f} µg (steady-state average, no time)")
    doses = np.array([d for d, _ in dog])
    if doses[0] <= s["dose"]["ug"] <= doses[-1]:
        c_interp = float(np.interp(s["dose"]["ug"], doses, [cav for _, cav in dog]))
        ax.axhline(c_interp, color="k", ls="--", lw=1.2,
                   label=f"dog Cav interpolated to {s['dose']['ug']:.3g} µg: {c_interp:.2f} ng/mL")
    else:
        print(f"figures: {name}: dose {s['dose']['ug']:.3g} µg outside the Shen doses, no interpolated level")
    live = t_d > 0
    mean_c = np.trapz(c[live], t_d[live]) / (t_d[-1] - t_d[live][0]) if live.sum() > 1 else float("nan")
    values = np.concatenate([c[live], [cav for _, cav in dog]])
    values = values[values > 0]
    if values.size and values.max() / values.min() > 30:
        ax.set_yscale("log")
    else:
        ax.set_ylim(bottom=0)
    ax.set_xlim(0, t_d[-1])
    ax.set_xlabel("time after implantation [days]")
    ax.set_ylabel("aqueous-humour concentration [ng/mL]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right", bbox_to_anchor=(0.86, 1.0))
    ax.set_title(f"Implant route vs Shen et al. 2020 (TVST 9(4):20, Table 2; beagle dogs, bimatoprost + acid)\n"
                 f"model: preset '{s.get('mesh_preset', '?')}', "
                 f"t_char = {duration(s['t_char_s'])} ({s['t_char_definition']}); "
                 f"time mean over "
                 f"{t_d[-1]:.0f} d = {mean_c:.3g} ng/mL, peak {np.max(c):.3g} ng/mL", fontsize=9)
    out = os.path.join(fig_dir, name)
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def transport_run_figures(run_dir, fig_dir):
    s = load_summary(run_dir)
    if s is None:
        return []
    made = [transport_planes_figure(run_dir, fig_dir, s), transport_metrics_figure(run_dir, fig_dir, s)]
    if s["route"] == "implant":
        made.append(implant_vs_shen_figure(run_dir, fig_dir, s))
    return made


def route_legend(route, summaries, extra=""):
    s = summaries.get(route)
    return route + (f" (t_char = {duration(s['t_char_s'])})" if s else "") + extra


def routes_retention_figure(cmp_dir, fig_dir, table, summaries):
    """Figure 5: dose fraction in the fluid vs t*; the implant's stays so small it gets an inset."""
    t = table["t_star"]
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    for r in ROUTES:
        ax.plot(t, table[f"retention_{r}"], color=ROUTE_COLOURS[r], lw=1.8, label=route_legend(r, summaries))
    ax.set_xlabel("t* = t / t_char (per route) [-]")
    ax.set_ylabel("retention: drug in the fluid / dose [-]")
    ax.set_ylim(-0.02, 1.05)
    ax.set_xlim(t[0], t[-1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.12, 1.0))
    inset = ax.inset_axes([0.52, 0.47, 0.45, 0.4])
    inset.plot(t, table["retention_implant"], color=ROUTE_COLOURS["implant"], lw=1.5)
    inset.set_title("implant (zoom)", fontsize=8)
    inset.tick_params(labelsize=7)
    inset.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    inset.yaxis.get_offset_text().set_fontsize(7)
    inset.set_xlabel("t*", fontsize=7)
    inset.grid(alpha=0.3)
    fig.suptitle("Figure 5: normalised drug mass in the aqueous humour, equal dose per route", fontsize=10)
    out = os.path.join(fig_dir, "routes_retention.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def routes_cv_figure(cmp_dir, fig_dir, table, summaries, info):
    """Figure 4: coefficient of variation of the four AC quadrant means vs t*."""
    t = table["t_star"]
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    all_cv = []
    for r in ROUTES:
        has_drug = table[f"mean_ac_ng_ml_{r}"] > 0  # CV undefined (written 0) before drug reaches the AC
        cv = table[f"cv_{r}"][has_drug]
        all_cv.append(cv[cv > 0])
        mean = info.get("routes", {}).get(r, {}).get("cv_time_mean")
        extra = f", time mean {mean:.3g}" if mean is not None else ""
        ax.plot(t[has_drug], cv, color=ROUTE_COLOURS[r], lw=1.8, label=route_legend(r, summaries, extra))
    all_cv = np.concatenate(all_cv)
    if all_cv.size and all_cv.max() / all_cv.min() > 10:
        ax.set_yscale("log")
    ax.set_xlabel("t* = t / t_char (per route) [-]")
    ax.set_ylabel("CV of the four AC quadrant means [-]")
    ax.set_xlim(t[0], t[-1])
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    checks = info.get("paper_checks", {})
    order = checks.get("cv_lens_lt_injection_lt_implant")
    note = "" if order is None else f" — paper's order lens < injection < implant: {'holds' if order else 'FAILS'}"
    fig.suptitle("Figure 4: spatial non-uniformity in the anterior chamber" + note, fontsize=10)
    out = os.path.join(fig_dir, "routes_cv.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def routes_planes_figure(cmp_dir, fig_dir, summaries):
    """Figure 3: mid-sagittal c, one row per route, one column per sampled t*, one colour scale."""
    rows = []
    for r in ROUTES:
        path = os.path.join(cmp_dir, r, "transport.h5")
        if not os.path.exists(path):
            return skip("routes_planes.png", path)
        with h5open(path) as h5:
            rows.append((r, concentration_planes(h5, "mid_sagittal")))
    n_t = max(len(p) for _, p in rows)
    if n_t == 0:
        return skip("routes_planes.png", f"mid-sagittal concentration planes in {cmp_dir}/*/transport.h5")
    levels, norm, is_log = colour_scale([q[4] for _, p in rows for q in p])
    fig, axes = plt.subplots(len(rows), n_t, figsize=(5.0 * n_t, 1.9 * len(rows) + 0.8),
                             constrained_layout=True, squeeze=False)
    for i, (r, planes) in enumerate(rows):
        for j, ax in enumerate(axes[i]):
            if j >= len(planes):
                ax.set_axis_off()
                continue
            t_star, t_s, u, v, z = planes[j]
            cs = draw_concentration(ax, u, v, z, levels, norm)
            ax.set_title(panel_title(t_star, t_s, z), fontsize=8)
            ax.set_xlabel(PLANE_LABELS["mid_sagittal"][0])
            ax.set_ylabel(f"{r}\n" + PLANE_LABELS["mid_sagittal"][1], color=ROUTE_COLOURS[r])
    colourbar(fig, cs, axes, is_log)
    fig.suptitle("Figure 3: drug concentration on the mid-sagittal plane at t* = t / t_char (per route), equal dose; "
                 "dotted white: c < 0 (numerical undershoot)", fontsize=10)
    out = os.path.join(fig_dir, "routes_planes.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def compare_routes_figures(cmp_dir, fig_dir):
    path = os.path.join(cmp_dir, "compare_routes.csv")
    if not os.path.exists(path):
        return []
    table = read_table(path)
    info_path = os.path.join(cmp_dir, "compare_routes.json")
    info = json.load(open(info_path)) if os.path.exists(info_path) else {}
    summaries = {r: s for r in ROUTES if (s := load_summary(os.path.join(cmp_dir, r)))}
    made = [routes_retention_figure(cmp_dir, fig_dir, table, summaries),
            routes_cv_figure(cmp_dir, fig_dir, table, summaries, info),
            routes_planes_figure(cmp_dir, fig_dir, summaries)]
    particle_dir = os.path.join(cmp_dir, "particles")
    if os.path.isdir(particle_dir):  # compare-routes --particles
        runs = particle_runs(particle_dir)
        made.append(particle_cv_figure(cmp_dir, fig_dir, runs, "particle_cv.png", comparison=info.get("particles")))
        made += [particle_trajectories_figure(d, fig_dir) for d in runs.values()]
    return made


EXPLORE_PANELS = [("cv_time_mean", "time-mean CV [-]", False),
                  ("peak_mean_ac_ng_ml", "peak AC mean [ng/mL]", True),
                  ("time_above_target_s", "time with AC mean >= target [d]", False),
                  ("estimate_rel_l2", "estimated rel. L2 field error [-]", True)]


def explore_figure(out_dir, fig_dir):
    """Heat maps of an `aqueous explore` grid (two axes; one axis gives curves)."""
    csv_path, json_path = os.path.join(out_dir, "explore.csv"), os.path.join(out_dir, "explore.json")
    if not (os.path.exists(csv_path) and os.path.exists(json_path)):
        return None
    info = json.load(open(json_path))
    table = np.genfromtxt(csv_path, delimiter=",", names=True)
    axes = info["axes"]
    panels = list(EXPLORE_PANELS)
    if not np.isfinite(table["estimate_rel_l2"]).any():  # explore --outputs-only: no field estimate
        panels[-1] = ("estimate_max_retention_error", "estimated max |retention error| [-]", True)
    # fixed margins: constrained_layout measured every tick label and took 60 % of the time of a 100 x 100 grid
    fig, grid = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8))
    fig.subplots_adjust(left=0.045, right=0.965, bottom=0.15, top=0.8, wspace=0.55)
    for ax, (col, label, log) in zip(grid, panels):
        z = table[col] / (86400.0 if col == "time_above_target_s" else 1.0)
        if len(axes) == 1:
            x = table[axes[0]["name"]]
            ax.plot(x, z)
            ax.set_xscale("log" if axes[0]["log"] else "linear")
            ax.set_xlabel(axes[0]["name"])
            ax.set_ylabel(label)
            continue
        a0, a1 = axes[0], axes[1]
        n0, n1 = a0["n"], a1["n"]
        shape = (len(z) // (n0 * n1), n1, n0)  # rows vary fastest along axis 0 (see explore.csv)
        x = table[a0["name"]].reshape(shape)[0]
        y = table[a1["name"]].reshape(shape)[0]
        zz = z.reshape(shape)[0]
        positive = zz[np.isfinite(zz) & (zz > 0)]
        norm = matplotlib.colors.LogNorm(positive.min(), positive.max()) if log and positive.size else None
        m = ax.pcolormesh(x, y, zz, shading="auto", norm=norm, cmap="viridis")
        cb = fig.colorbar(m, ax=ax, label=label)
        if norm is None or positive.max() > 10.0 * positive.min():  # a log bar within a decade has only minor labels
            cb.minorticks_off()
        ax.set_xscale("log" if a0["log"] else "linear")
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())  # minor log ticks: most of the drawing time
        ax.set_xlabel(a0["name"].replace("_s", " [s]") if a0["name"] == "timescale_s" else a0["name"])
        ax.set_ylabel(a1["name"] + (" [deg]" if a1["name"] == "location" else ""))
        ax.set_title(label, fontsize=9)
    fig.suptitle(f"aqueous explore: {info['route']} ROM (rank {info['rank']}), {info['points']} points, "
                 f"target {info['target_ng_ml']} ng/mL")
    out = os.path.join(fig_dir, f"explore_{info['route']}.png")
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def pod_figure(out_dir, fig_dir):
    """Singular-value decay of the POD of every route (aqueous train writes <rom>.singular_values.csv)."""
    files = sorted(f for f in os.listdir(out_dir) if f.endswith(".singular_values.csv"))
    if not files:
        return None
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for f in files:
        rows = list(csv.DictReader(open(os.path.join(out_dir, f))))
        for route in sorted({r["route"] for r in rows}):
            sv = np.array([float(r["relative"]) for r in rows if r["route"] == route])
            ax.semilogy(np.arange(1, sv.size + 1), sv, label=f"{route} ({f.split('.')[0]})")
    ax.set_xlabel("mode k")
    ax.set_ylabel("sigma_k / sigma_1 (M inner product)")
    ax.set_title("POD singular values of the weighted snapshots")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    out = os.path.join(fig_dir, "pod_singular_values.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def particle_trajectories_figure(run_dir, fig_dir):
    """Figure 7: the stored paths up to an early, an intermediate and the last age since release (on the
    AC residence-time scale, the same for every route), coloured by speed, seen from the front (x-y, along the optical axis) and from the side (x-z)."""
    from matplotlib.collections import LineCollection
    s = json.load(open(os.path.join(run_dir, "particle_summary.json")))
    with h5open(os.path.join(run_dir, "particles.h5")) as h5:
        if "trajectories" not in h5:
            return skip("particle trajectories", os.path.join(run_dir, "particles.h5:/trajectories"))
        xyz = h5["trajectories/positions"][...] * 1e3  # [n, K, 3] mm
        speed = h5["trajectories/speed"][...] * 1e6    # um/s
        age_s = h5["trajectories/age_s"][...]
    k_end = len(age_s) - 1
    panels = [max(1, k_end // 20), max(1, k_end // 4), k_end]
    finite = speed[np.isfinite(speed) & (speed > 0)]
    norm = matplotlib.colors.LogNorm(vmin=max(finite.min(), 1e-3), vmax=finite.max()) if finite.size else None
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), constrained_layout=True)
    lc = None
    for col, k in enumerate(panels):
        for row, (a, b, la, lb) in enumerate([(1, 0, "y [mm]", "x [mm] (superior +)"), (2, 0, "z [mm] (optical axis)", "x [mm]")]):
            ax = axes[row, col]
            segs, cols = [], []
            for p in range(xyz.shape[0]):
                pts = xyz[p, : k + 1][:, [a, b]]
                ok = np.all(np.isfinite(pts), axis=1)
                pts, sp = pts[ok], speed[p, : k + 1][ok]
                if len(pts) >= 2:
                    segs.extend(np.stack([pts[:-1], pts[1:]], axis=1))
                    cols.extend(sp[1:])
            if segs:
                lc = LineCollection(segs, cmap="viridis", norm=norm, linewidths=0.6)
                lc.set_array(np.asarray(cols))
                ax.add_collection(lc)
            ax.autoscale()
            ax.set_aspect("equal")
            ax.set_xlabel(la)
            ax.set_ylabel(lb)
            if row == 0:
                ax.set_title(f"age since release <= {duration(age_s[k])}", fontsize=9)
    if lc is not None:
        fig.colorbar(lc, ax=axes, shrink=0.8, label="particle speed [um/s]")
    fig.suptitle(f"Figure 7: nanocarrier paths, {s['route']} ({xyz.shape[0]} of {s['n_particles']} particles, "
                 f"walls {s['walls']})", fontsize=10)
    out = os.path.join(fig_dir, f"particle_trajectories_{s['route']}.png")
    fig.savefig(out, dpi=150)
def saccade_figure(out_dir, fig_dir):
    """Figure 6 (flow part): omega(t) and theta(t); max and mean corneal wall shear stress against the
    steady value; perturbation KE; streamlines of the flow in the eye's frame on the mid-plane normal to
    the rotation axis, steady and at the instants the run sampled (each leg's peak omega and end, relaxed)."""
    path = os.path.join(out_dir, "saccade.csv")
    if not os.path.exists(path):
        return None
    s = json.load(open(os.path.join(out_dir, "saccade_summary.json")))
    t = read_table(path)
    ms = t["t_s"] * 1e3
    h5_path = os.path.join(out_dir, "saccade.h5")
    panels = []  # (plane, suffix, title)
    if os.path.exists(h5_path):
        with h5open(h5_path) as h5:
            if "planes" in h5 and "instant_times_s" in h5["planes"]:
                name = "horizontal" if s["axis"] == "vertical" else "mid_sagittal"
                times = h5["planes"]["instant_times_s"][...]
                labels = h5["planes"]["instant_times_s"].attrs["labels"]
                labels = (labels.decode() if isinstance(labels, bytes) else str(labels)).split(";")
                panels.append((name, "_steady", "steady (no saccade)"))
                for k, (tk, label) in enumerate(zip(times, labels)):
                    panels.append((name, f"_t{k}", f"{label}, t = {tk * 1e3:.0f} ms"))
    n_rows = 1 + (len(panels) + 2) // 3
    # the panels are wide and flat (the chamber is 2.6 mm deep, 11 mm across)
    fig = plt.figure(figsize=(13, 3.4 + 2.3 * (n_rows - 1)), constrained_layout=True)
    grid = fig.add_gridspec(n_rows, 3, height_ratios=[1.5] + [1.0] * (n_rows - 1))
    ax = fig.add_subplot(grid[0, 0])
    ax.plot(ms, t["omega_deg_s"], label="omega")
    ax.set_ylabel("omega [deg/s]")
    ax.set_xlabel("t [ms]")
    ax2 = ax.twinx()
    ax2.plot(ms, t["theta_deg"], color="tab:gray", ls="--", label="theta")
    ax2.set_ylabel("theta [deg]")
    ax = fig.add_subplot(grid[0, 1])
    c = s["walls"]["cornea"]
    ax.plot(ms, t["max_wss_cornea_pa"], label="max")
    ax.plot(ms, t["mean_wss_cornea_pa"], label="area mean")
    ax.axhline(c["steady_max_wss_Pa"], color="k", ls=":", label="steady max")
    ax.set_ylabel("corneal WSS [Pa]")
    ax.set_xlabel("t [ms]")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(grid[0, 2])
    ke = np.maximum(t["ke_perturbation"], 1e-30)
    ax.semilogy(ms, ke)
    ax.set_ylim(ke.max() * 1e-6, ke.max() * 3)
    ax.set_ylabel("perturbation KE [J]")
    ax.set_xlabel("t [ms]")
    if panels:
        with h5open(h5_path) as h5:
            for k, (name, suffix, title) in enumerate(panels):
                ax = fig.add_subplot(grid[1 + k // 3, k % 3])
                u, v, speed = plane(h5, name, "speed_um_s" + suffix)
                _, _, vu = plane(h5, name, "velocity_u_um_s" + suffix)
                _, _, vv = plane(h5, name, "velocity_v_um_s" + suffix)
                inside = np.isfinite(speed)
                cs = ax.contourf(u, v, np.ma.masked_where(~inside, speed), levels=20, cmap="viridis")
                ax.streamplot(u, v, np.where(inside, vu, 0.0), np.where(inside, vv, 0.0), density=1.2,
                              color="w", linewidth=0.5, arrowsize=0.6)
                ax.contour(u, v, inside.astype(float), levels=[0.5], colors="k", linewidths=0.6)
                ax.set_aspect("equal")
                ax.set_xlabel(PLANE_LABELS[name][0], fontsize=8)
                ax.set_ylabel(PLANE_LABELS[name][1], fontsize=8)
                ax.set_title(f"{title}; max {np.nanmax(speed):.0f} µm/s", fontsize=8)
                cb = fig.colorbar(cs, ax=ax, label="|u| [µm/s]", location="bottom", shrink=0.7, aspect=30)
                cb.locator = matplotlib.ticker.MaxNLocator(5)
                cb.update_ticks()
    fig.suptitle(f"{s['amplitude_deg']:g} deg saccade, D = {s['duration_ms']:.1f} ms, axis {s['axis']}, "
                 f"Wo = {s['womersley']['value']:.1f} ({s['mesh_preset']})"
                 + ("; streamlines of the flow relative to the eye" if panels else ""), fontsize=10)
    out = os.path.join(fig_dir, f"saccade_{s['amplitude_deg']:g}deg.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def saccade_transport_figure(out_dir, fig_dir):
    """Figure 6: omega(t) and the corneal WSS; the route's AC mean and CV with and without the saccade;
    c on the mid-sagittal plane at the end of the run without and with the saccade, and their difference."""
    path = os.path.join(out_dir, "saccade_transport.h5")
    if not os.path.exists(path):
        return None
    s = json.load(open(os.path.join(out_dir, "saccade_summary.json")))
    tr = s["transport"]
    t = read_table(os.path.join(out_dir, "saccade.csv"))
    c = read_table(os.path.join(out_dir, "saccade_transport.csv"))
    fig = plt.figure(figsize=(13, 7.5), constrained_layout=True)
    grid = fig.add_gridspec(2, 3)
    ax = fig.add_subplot(grid[0, 0])
    ax.plot(t["t_s"] * 1e3, t["omega_deg_s"], color="tab:blue")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("omega [deg/s]", color="tab:blue")
    ax2 = ax.twinx()
    ax2.plot(t["t_s"] * 1e3, t["max_wss_cornea_pa"], color="tab:red")
    ax2.set_ylabel("max corneal WSS [Pa]", color="tab:red")
    ax.set_title(f"{s['amplitude_deg']:g} deg saccade, Wo = {s['womersley']['value']:.1f}", fontsize=9)
    ax = fig.add_subplot(grid[0, 1])
    ax.plot(c["t_s"] * 1e3, c["mean_ac_saccade_ng_ml"] / c["mean_ac_steady_ng_ml"] - 1.0, label="AC mean")
    ax.plot(c["t_s"] * 1e3, c["retention_saccade"] / c["retention_steady"] - 1.0, label="retention")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("saccade / steady - 1")
    ax.legend(fontsize=8)
    ax.set_title(f"{tr['route']} from t* = {tr['restart_t_star']:g}", fontsize=9)
    ax = fig.add_subplot(grid[0, 2])
    ax.plot(c["t_s"] * 1e3, c["cv_saccade"], label="saccade")
    ax.plot(c["t_s"] * 1e3, c["cv_steady"], ls="--", label="steady flow")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("CV of the AC quadrant means")
    ax.legend(fontsize=8)
    with h5open(path) as h5:
        u, v, steady = plane(h5, "mid_sagittal", "concentration_steady_ng_ml")
        _, _, saccade = plane(h5, "mid_sagittal", "concentration_saccade_ng_ml")
        _, _, diff = plane(h5, "mid_sagittal", "concentration_difference_ng_ml")
    levels, norm, is_log = colour_scale([steady, saccade])
    axes = []
    for col, (z, name) in enumerate([(steady, "steady flow"), (saccade, "with the saccade")]):
        ax = fig.add_subplot(grid[1, col])
        cs = draw_concentration(ax, u, v, z, levels, norm)
        ax.set_title(f"c at t = {c['t_s'][-1] * 1e3:.0f} ms, {name}", fontsize=9)
        ax.set_xlabel(PLANE_LABELS["mid_sagittal"][0])
        ax.set_ylabel(PLANE_LABELS["mid_sagittal"][1])
        axes.append(ax)
    colourbar(fig, cs, axes, is_log)
    ax = fig.add_subplot(grid[1, 2])
    m = float(np.nanmax(np.abs(diff))) if np.isfinite(diff).any() else 0.0
    m = m if m > 0 else 1.0
    cs = ax.contourf(u, v, np.ma.masked_invalid(diff), levels=np.linspace(-m, m, 25), cmap="RdBu_r")
    ax.contour(u, v, np.isfinite(diff).astype(float), levels=[0.5], colors="k", linewidths=0.6)
    ax.set_aspect("equal")
    ax.set_title("c(saccade) - c(steady)", fontsize=9)
    ax.set_xlabel(PLANE_LABELS["mid_sagittal"][0])
    fig.colorbar(cs, ax=ax, shrink=0.9, label="[ng/mL]")
    fig.suptitle(f"Figure 6: {tr['route']} drug through a {s['amplitude_deg']:g} deg saccade ({s['mesh_preset']}): "
                 f"AC mean {tr['mean_ac_relative_difference']:+.2e}, CV {tr['cv_difference']:+.2e}, "
                 f"retention {tr['retention_difference']:+.2e} of the dose", fontsize=10)
    out = os.path.join(fig_dir, f"saccade_{s['amplitude_deg']:g}deg_transport.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def particle_runs(out_dir):
    """Particle run folders: out_dir itself and its sub-folders, by route."""
    runs = {}
    for d in [out_dir] + [os.path.join(out_dir, x) for x in sorted(os.listdir(out_dir))]:
        path = os.path.join(d, "particle_summary.json")
        if os.path.isdir(d) and os.path.exists(path):
            runs[json.load(open(path))["route"]] = d
    return runs


def particle_cv_figure(out_dir, fig_dir, runs, name, dissolved_dirs=None, comparison=None):
    """Figure 8: CV of the quadrant particle densities vs t* per route (band: +- batching standard error),
    with the dissolved CV of compare_routes.csv (this folder or its parent, or the first of dissolved_dirs) dashed;
    `comparison`: the "particles" entry of compare_routes.json (time means and the paper's checks, in the title)."""
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    dissolved = None
    for d in dissolved_dirs or (out_dir, os.path.dirname(os.path.abspath(out_dir))):
        if os.path.exists(os.path.join(d, "compare_routes.csv")):
            dissolved = read_table(os.path.join(d, "compare_routes.csv"))
            break
    for route, d in runs.items():
        s = json.load(open(os.path.join(d, "particle_summary.json")))
        with h5open(os.path.join(d, "particles.h5")) as h5:
            m = h5["metrics"][...]
        t, cv, se, in_ac = m[:, 1], m[:, 10], m[:, 11], m[:, 6:10].sum(axis=1) > 0
        colour = ROUTE_COLOURS.get(route)
        ax.plot(t[in_ac], cv[in_ac], color=colour, lw=1.8,
                label=f"{route}, particles (N = {s['n_particles']}, time mean {s['cv_time_mean']:.3g} "
                      f"+- {s['cv_time_mean_standard_error']:.2g})")
        ax.fill_between(t[in_ac], (cv - se)[in_ac], (cv + se)[in_ac], color=colour, alpha=0.2, lw=0)
        if "cv_convolution_time_mean" in s:  # release routes: the release-convolution estimate
            cc = m[:, 12]
            ax.plot(t[1:], cc[1:], color=colour, lw=1.2, ls=":",
                    label=f"{route}, particles, release convolution (time mean {s['cv_convolution_time_mean']:.3g})")
        if dissolved is not None and f"cv_{route}" in dissolved:
            has = dissolved[f"mean_ac_ng_ml_{route}"] > 0
            ax.plot(dissolved["t_star"][has], dissolved[f"cv_{route}"][has], color=colour, lw=1.2, ls="--",
                    label=f"{route}, dissolved")
    if dissolved is None:
        skip("the dissolved CV in particle_cv.png", os.path.join(out_dir, "compare_routes.csv"))
    ax.set_xlabel("t* = t / t_char (per route) [-]")
    ax.set_ylabel("CV of the four AC quadrant concentrations [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    title = "Figure 8: spatial non-uniformity of nanocarriers in the anterior chamber"
    if comparison:
        c = comparison["paper_checks"]
        title += ("\nnanocarriers more heterogeneous for every route: %s\nranking %s (particles) vs %s (dissolved): %s"
                  % ("yes" if c["particles_more_heterogeneous_every_route"] else "NO", comparison["ranking_particles"],
                     comparison["ranking_dissolved"], "same" if c["same_ranking"] else "DIFFERENT"))
    fig.suptitle(title, fontsize=9)
    out = os.path.join(fig_dir, name)
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def particle_figures(out_dir, fig_dir):
    runs = particle_runs(out_dir)
    if not runs:
        return []
    if os.path.exists(os.path.join(out_dir, "particle_summary.json")):  # one run
        route = next(iter(runs))
        return [particle_trajectories_figure(out_dir, fig_dir),
                particle_cv_figure(out_dir, fig_dir, runs, f"particle_cv_{route}.png")]
    return [particle_cv_figure(out_dir, fig_dir, runs, "particle_cv.png")]  # runs in sub-folders


def is_transport_folder(d):
    return any(os.path.exists(os.path.join(d, f))
               for f in ("transport_summary.json", "compare_routes.csv", "particle_summary.json"))


def folder_figures(out_dir, fig_dir, depth):
    """Every figure out_dir's files allow; then the transport/compare-routes sub-folders, `depth` levels down
    (a run's routes/ and, below it, injection/implant/lens)."""
    made = [temperature_figure(out_dir, fig_dir), flow_figure(out_dir, fig_dir)]
    made += transport_run_figures(out_dir, fig_dir) + compare_routes_figures(out_dir, fig_dir)
    made.append(explore_figure(out_dir, fig_dir))
    made.append(pod_figure(out_dir, fig_dir))
    made += particle_figures(out_dir, fig_dir)
    made.append(saccade_figure(out_dir, fig_dir))
    made.append(saccade_transport_figure(out_dir, fig_dir))
    if depth > 0:
        for sub in sorted(os.listdir(out_dir)):
            d = os.path.join(out_dir, sub)
            if sub != "figures" and os.path.isdir(d) and is_transport_folder(d):
                made += folder_figures(d, fig_dir, depth - 1)
    return [f for f in made if f]


# ---------------------------------------------------------------------------
# aqueous reproduce: the paper's figures from the step folders of a reproduce run
# (reproduce/study.hpp): each step's own figures under figures/steps/<step>/, then
# fig2_flow.png ... fig8_particle_cv.png and rom_explore_<route>.png in figures/.

def copy_figure(src, dst):
    if not os.path.exists(src):
        return skip(os.path.basename(dst), src)
    import shutil
    shutil.copyfile(src, dst)
    return dst


def fig2_flow(out_dir, fig_dir):
    """Figure 2: flow upright and supine (mid-sagittal speed and streamlines), the maximum corneal WSS
    of the 6 deg saccade, our implant's AC mean against the Shen 2020 dog levels."""
    name = "fig2_flow.png"
    up = os.path.join(out_dir, "flow", "upright", "flow.h5")
    if not os.path.exists(up):
        return skip(name, up)
    fig, axes = plt.subplots(2, 2, figsize=(13, 8), constrained_layout=True)
    for ax, posture in zip(axes[0], ("upright", "supine")):
        path = os.path.join(out_dir, "flow", posture, "flow.h5")
        if not os.path.exists(path):
            ax.set_axis_off()
            ax.set_title(f"{posture}: not run")
            continue
        s = json.load(open(os.path.join(out_dir, "flow", posture, "flow_summary.json")))
        with h5open(path) as h5:
            cs, label = draw_flow(ax, h5, "mid_sagittal")
        ax.set_aspect("equal")
        ax.set_xlabel(PLANE_LABELS["mid_sagittal"][0])
        ax.set_ylabel(PLANE_LABELS["mid_sagittal"][1])
        ax.set_title(f"{posture}: AC mean {s['ac_mean_velocity_um_s']:.1f} µm/s, max {s['max_velocity_um_s']:.0f} µm/s "
                     f"(paper upright: 36.4 / ~171)", fontsize=9)
        fig.colorbar(cs, ax=ax, label=label)
    ax = axes[1, 0]
    sacc = os.path.join(out_dir, "saccade", "6deg", "saccade.csv")
    if os.path.exists(sacc):
        t = read_table(sacc)
        s = json.load(open(os.path.join(out_dir, "saccade", "6deg", "saccade_summary.json")))
        ax.plot(t["t_s"] * 1e3, t["max_wss_cornea_pa"] * 1e3, color="tab:purple", label="max corneal WSS, 6° saccade")
        ax.axhline(s["walls"]["cornea"]["steady_max_wss_Pa"] * 1e3, color="k", ls=":", label="no saccade")
        ax.set_xlabel("t [ms]")
        ax.set_ylabel("max corneal WSS [mPa]")
        ax.set_title(f"6° saccade, D = {s['duration_ms']:.0f} ms per leg (preset '{s['mesh_preset']}')", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    else:
        ax.set_axis_off()
        ax.set_title("6° saccade: not run")
    ax = axes[1, 1]
    metrics = os.path.join(out_dir, "routes", "implant", "metrics.csv")
    if os.path.exists(metrics) and os.path.exists(SHEN_CSV):
        m = read_table(metrics)
        s = json.load(open(os.path.join(out_dir, "routes", "implant", "transport_summary.json")))
        t_d = m["t_s"] / 86400.0
        ax.plot(t_d, m["mean_ac_ng_ml"], color="tab:red", lw=2, label=f"model, {s['dose']['ug']:.3g} µg implant, AC mean")
        for (dose, cav), col in zip(shen_dog_rows(), plt.cm.Greys(np.linspace(0.45, 0.9, 4))):
            ax.axhline(cav, color=col, lw=1.2, label=f"Shen 2020 dog Cav, {dose:.0f} µg")
        ax.set_yscale("log")
        ax.set_xlabel("time after implantation [days]")
        ax.set_ylabel("AC concentration [ng/mL]")
        ax.set_title("implant vs Shen et al. 2020 (dog, steady-state averages)", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3, which="both")
    else:
        ax.set_axis_off()
        ax.set_title("Shen 2020 panel: the routes step did not run")
    fig.suptitle("Figure 2: flow without saccade upright and supine; corneal WSS of a saccade; Shen 2020 plausibility",
                 fontsize=11)
    out = os.path.join(fig_dir, name)
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def stacked_figure(sources, dst, title):
    """The PNGs `sources` (those that exist) one above the other."""
    images = [plt.imread(p) for p in sources if os.path.exists(p)]
    if not images:
        return skip(os.path.basename(dst), sources[0])
    width = 12
    heights = [width * im.shape[0] / im.shape[1] for im in images]
    fig, axes = plt.subplots(len(images), 1, figsize=(width, sum(heights) + 0.4), squeeze=False,
                             gridspec_kw={"height_ratios": heights})
    for ax, im in zip(axes[:, 0], images):
        ax.imshow(im)
        ax.set_axis_off()
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    fig.savefig(dst, dpi=110)
    plt.close(fig)
    return dst


def reproduce_figures(out_dir, fig_dir):
    steps_dir = os.path.join(fig_dir, "steps")
    made = []

    def step_figures(folder, name, depth=2):
        src = os.path.join(out_dir, folder)
        if not os.path.isdir(src):
            return os.path.join(steps_dir, name)
        d = os.path.join(steps_dir, name)
        os.makedirs(d, exist_ok=True)
        made.extend(folder_figures(src, d, depth))
        return d

    routes = step_figures("routes", "routes")
    particles_src = os.path.join(out_dir, "particles")
    particles = os.path.join(steps_dir, "particles")
    if os.path.isdir(particles_src):
        os.makedirs(particles, exist_ok=True)
        runs = particle_runs(particles_src)
        for d in runs.values():
            made.append(particle_trajectories_figure(d, particles))
        if runs:
            made.append(particle_cv_figure(particles_src, particles, runs, "particle_cv.png",
                                           dissolved_dirs=[os.path.join(out_dir, "routes")]))
    sacc50 = step_figures(os.path.join("saccade", "50deg"), "saccade_50deg", 0)
    made.append(fig2_flow(out_dir, fig_dir))
    made.append(copy_figure(os.path.join(routes, "routes_planes.png"), os.path.join(fig_dir, "fig3_concentration.png")))
    made.append(copy_figure(os.path.join(routes, "routes_cv.png"), os.path.join(fig_dir, "fig4_cv.png")))
    made.append(copy_figure(os.path.join(routes, "routes_retention.png"), os.path.join(fig_dir, "fig5_retention.png")))
    made.append(stacked_figure([os.path.join(sacc50, "saccade_50deg.png"), os.path.join(sacc50, "saccade_50deg_transport.png")],
                               os.path.join(fig_dir, "fig6_saccade.png"),
                               "Figure 6: a 50° there-and-back saccade and the implant's drug through it"))
    made.append(stacked_figure([os.path.join(particles, f"particle_trajectories_{r}.png") for r in ROUTES],
                               os.path.join(fig_dir, "fig7_particle_trajectories.png"),
                               "Figure 7: nanocarrier trajectories (injection, implant, lens)"))
    made.append(copy_figure(os.path.join(particles, "particle_cv.png"), os.path.join(fig_dir, "fig8_particle_cv.png")))
    for r in ROUTES:
        d = os.path.join(out_dir, "rom", f"explore_{r}")
        if os.path.isdir(d):
            sd = os.path.join(steps_dir, f"explore_{r}")
            os.makedirs(sd, exist_ok=True)
            src = explore_figure(d, sd)
            if src:
                made.append(copy_figure(src, os.path.join(fig_dir, f"rom_explore_{r}.png")))
    also = os.path.join(out_dir, "also")
    if os.path.isdir(also):
        for name in sorted(os.listdir(also)):
            d = os.path.join(also, name, "routes")
            if os.path.isdir(d):
                sd = os.path.join(steps_dir, f"also_{name}")
                os.makedirs(sd, exist_ok=True)
                made.extend(compare_routes_figures(d, sd))
    return [f for f in made if f]


def main(argv):
    # --wait: started ahead of the data (aqueous explore), with the libraries loaded, draw
    # once "draw" arrives on stdin; anything else, or the end of input, ends without drawing
    if len(argv) == 3 and argv[1] == "--wait":
        if sys.stdin.readline().strip() != "draw":
            return 0
        argv = [argv[0], argv[2]]
    if len(argv) != 2:
        print("usage: figures.py [--wait] OUT_DIR", file=sys.stderr)
        return 2
    out_dir = argv[1]
    if not os.path.isdir(out_dir):
        print(f"figures.py: output folder '{out_dir}' does not exist", file=sys.stderr)
        return 2
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    if os.path.exists(os.path.join(out_dir, "reproduce.json")):
        made = reproduce_figures(out_dir, fig_dir)
    else:
        made = folder_figures(out_dir, fig_dir, depth=2)
    for f in made:
        print(f"figures: wrote {f}")
    if not made:
        print(f"figures.py: nothing to plot in '{out_dir}'", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
