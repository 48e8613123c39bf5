#!/usr/bin/python3
"""Checks an `aqueous reproduce` folder, then its restart.

Usage: check_reproduce.py DIR -- AQUEOUS_COMMAND...   (the command that made DIR)

1. report.md names every table and figure of the paper and embeds or links its file;
   every PNG under DIR/figures is a valid PNG (signature and IHDR with a positive size);
   report.html is self-contained (no external src/href);
   reproduce.json holds every comparison id below, each with paper, ours, check, why,
   and every step is done; with --also, the diagnostic scenario's steps are done, its AC mean
   speed is well below ours and near the paper's, and the rankings have a verdict in both flows.
2. Deleting DIR/routes and rerunning redoes the routes step only: routes/step.json is
   written again and the other steps' step.json are untouched.
"""
import json
import os
import struct
import subprocess
import sys

IDS = (["table1." + k for k in ("cornea_radius_mm", "chamber_height_mm", "lens_radius_mm", "iris_lens_channel_mm",
                                 "iris_thickness_mm", "pupil_radius_mm")] + ["table1.ac_volume"] +
       [f"table2.{p}.{q}" for p in ("coarse", "normal", "fine", "finer") for q in ("elements", "ac_mean")] +
       ["table2.last_difference", "fig2.ac_mean_upright", "fig2.peak_upright", "fig2.reynolds", "fig2.supine_ac_mean",
        "fig2.saccade_6deg_cornea_wss", "fig2.shen2020", "fig3.injection_localised_then_uniform",
        "fig3.implant_persistently_localised", "fig4.cv_ranking", "fig5.injection_highest_then_decays",
        "fig5.lens_early_maximum", "fig5.implant_small_fraction", "fig6.womersley", "fig6.cornea_wss",
        "fig6.drug_effect", "fig7.implant_inferior", "fig8.cv_ranking", "fig8.more_heterogeneous_than_dissolved",
        "fig8.lens_cv_to_zero", "fig8.implant_cv_ge_1", "s3.4.diffusivity", "s3.4.peclet"] +
       [f"rom.{r}.{q}" for r in ("implant", "lens", "injection") for q in ("field_error", "effectivity", "speed_up")])
FIGURES = ["fig2_flow.png", "fig3_concentration.png", "fig4_cv.png", "fig5_retention.png", "fig6_saccade.png",
           "fig7_particle_trajectories.png", "fig8_particle_cv.png", "table1_geometry.csv", "table2_mesh_study.csv"]
TITLES = ["Table 1", "Table 2"] + [f"Figure {k}" for k in range(2, 9)]


def fail(msg):
    print("check_reproduce: FAIL: " + msg)
    sys.exit(1)


def png_ok(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return False
    w, h = struct.unpack(">II", head[16:24])
    return w > 0 and h > 0


def check_outputs(d):
    report = open(os.path.join(d, "report.md"), encoding="utf-8").read()
    for t in TITLES:
        if f"## {t}" not in report:
            fail(f"report.md has no section '{t}'")
    for f in FIGURES:
        if not os.path.exists(os.path.join(d, "figures", f)):
            fail(f"figures/{f} missing")
        if f"figures/{f}" not in report:
            fail(f"report.md does not show figures/{f}")
    n_png = 0
    for root, _, files in os.walk(os.path.join(d, "figures")):
        for f in files:
            if f.endswith(".png"):
                n_png += 1
                if not png_ok(os.path.join(root, f)):
                    fail(f"{os.path.join(root, f)} is not a valid PNG")
    html = open(os.path.join(d, "report.html"), encoding="utf-8").read()
    if html.count("data:image/png;base64,") < 7:
        fail("report.html embeds fewer than 7 figures")
    for bad in ('src="http', "src='http", 'href="http', "<script src", 'src="figures/'):
        if bad in html:
            fail(f"report.html refers to an external resource ({bad})")
    j = json.load(open(os.path.join(d, "reproduce.json")))
    ids = {c["id"]: c for c in j["comparisons"]}
    for i in IDS:
        if i not in ids:
            fail(f"reproduce.json has no comparison '{i}'")
        for k in ("paper", "ours", "check", "why", "paper_source", "ratio"):
            if k not in ids[i]:
                fail(f"comparison '{i}' lacks '{k}'")
    for name, s in j["steps"].items():
        if s["status"] != "done":
            fail(f"step {name}: {s['status']} {s.get('error', '')}")
    # Numbers that must be there when every step ran: a check that cannot be null.
    for i in ("fig4.cv_ranking", "fig6.womersley", "fig8.cv_ranking", "table1.pupil_radius_mm"):
        if ids[i]["check"] is None:
            fail(f"comparison '{i}' has no verdict although its step ran")
    if ids["table1.pupil_radius_mm"]["check"] is not True:
        fail("Table 1 pupil radius differs from the paper's")
    also = ""
    for name in j.get("also", []):
        # The diagnostic scenario ran its flow, routes and particles, and the report compares each
        # conclusion in both flows: the slow flow is slower by the factor its rule aims at
        # (the paper's 36 um/s), and every verdict is stated for both.
        for step in ("flow", "routes", "particles"):
            if f"also/{name}/{step}" not in j["steps"]:
                fail(f"steps lack also/{name}/{step}")
        dep = j["flow_speed_dependence"][name]
        fast = dep["paper_parameters"]["ac_mean_velocity_um_s"]
        slow = dep[name]["ac_mean_velocity_um_s"]
        if not (isinstance(fast, float) and isinstance(slow, float) and slow < fast / 3 and 18 < slow < 54):
            fail(f"{name}: AC mean {slow} um/s against {fast} um/s; expected well below and near the paper's 36")
        for k in ("cv_lens_lt_injection_lt_implant", "particle_cv_lens_lt_injection_lt_implant"):
            c = dep["conclusions"].get(k)
            if c is None or not isinstance(c["paper_parameters"], bool) or not isinstance(c[name], bool):
                fail(f"{name}: conclusion '{k}' lacks a verdict in one of the flows: {c}")
        if f"## " not in report or name not in report:
            fail(f"report.md does not mention the diagnostic scenario {name}")
        also += f", {name}: AC mean {fast:.1f} -> {slow:.1f} um/s"
    print(f"check_reproduce: {len(ids)} comparisons, {n_png} PNGs, {len(j['steps'])} steps done{also}")


def main(argv):
    if len(argv) < 4 or argv[2] != "--":
        print(__doc__)
        return 2
    d, cmd = argv[1], argv[3:]
    check_outputs(d)
    steps = [s for s in os.listdir(d) if os.path.exists(os.path.join(d, s, "step.json"))]
    before = {s: os.stat(os.path.join(d, s, "step.json")).st_mtime_ns for s in steps}
    import shutil
    shutil.rmtree(os.path.join(d, "routes"))
    subprocess.run(cmd, check=True)
    if not os.path.exists(os.path.join(d, "routes", "step.json")):
        fail("the rerun did not redo the routes step")
    for s, t in before.items():
        if s != "routes" and os.stat(os.path.join(d, s, "step.json")).st_mtime_ns != t:
            fail(f"the rerun redid step '{s}' although its outputs were complete")
    check_outputs(d)
    print("check_reproduce: the rerun redid the routes step only")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
