#!/usr/bin/env python3
"""Checks an `aqueous saccade --transport` smoke run (Figure 6).

Usage: check_saccade.py DIR
DIR/saccade_summary.json: one factorisation per time-step size, one solve per step (extrapolated
Coriolis) but for the defect correction of a step-size change; the "transport" entry: both runs
conserve in-fluid + cleared + reservoir to 1e-9 of the drug in the fluid (conservative form), the
POD basis meets its tolerance, the saccade changes the field (max |dc| > 0) but stays bounded
(|dc| < max c, AC mean within 1 %: a blow-up gave 1.5e4 and -25 %). DIR/saccade_transport.csv:
the columns, first row identical for both runs, the steady run's AC mean constant to 1e-6 over the
window (drug changes over days, not seconds). DIR/saccade_transport.h5: the three vertex fields and
mid-sagittal planes.
"""
import csv
import json
import sys

import h5py
import numpy as np

d = sys.argv[1]
errors = []


def check(name, ok, value=""):
    print(f"{name}: {value} {'ok' if ok else 'FAILED'}")
    if not ok:
        errors.append(name)


s = json.load(open(d + "/saccade_summary.json"))
t = s["transport"]
check("coriolis", s["coriolis"] == "extrapolated", s["coriolis"])
flow = list(csv.DictReader(open(d + "/saccade.csv")))
times = np.array([float(r["t_s"]) for r in flow])
n_dt = len(set(np.round(np.diff(times), 12)))
check("one factorisation per step size", s["factorisations"] == n_dt, f"{s['factorisations']} for {n_dt} step sizes")
# extrapolated Coriolis: one solve per step, a few more only on the first step of each new size
extra = s["solves"] - s["steps"]
check("one solve per step", 0 <= extra <= 8 * (n_dt - 1), f"{s['solves']} solves, {s['steps']} steps")
check("mass balance", t["mass_balance_error_of_fluid_drug"] < 1e-9, t["mass_balance_error_of_fluid_drug"])
check("pod tolerance", t["pod_projection_error"] <= t["pod_tolerance"], t["pod_projection_error"])
check("saccade moves drug", t["max_abs_difference_end_ng_ml"] > 0, t["max_abs_difference_end_ng_ml"])
check("bounded difference", t["max_difference_over_max_c"] < 1.0, t["max_difference_over_max_c"])
check("AC mean within 1 %", abs(t["mean_ac_relative_difference"]) < 1e-2, t["mean_ac_relative_difference"])

rows = list(csv.DictReader(open(d + "/saccade_transport.csv")))
want = ["t_s", "retention_saccade", "retention_steady", "cleared_saccade", "cleared_steady",
        "mean_ac_saccade_ng_ml", "mean_ac_steady_ng_ml", "cv_saccade", "cv_steady", "max_abs_difference_ng_ml"]
check("csv header", list(rows[0].keys()) == want, list(rows[0].keys()))
check("same start", rows[0]["mean_ac_saccade_ng_ml"] == rows[0]["mean_ac_steady_ng_ml"])
steady = np.array([float(r["mean_ac_steady_ng_ml"]) for r in rows])
check("steady AC mean constant", np.ptp(steady) < 1e-6 * steady[0], np.ptp(steady) / steady[0])
check("window = flow run", abs(float(rows[-1]["t_s"]) - s["end_time_s"]) < 1e-12, rows[-1]["t_s"])

with h5py.File(d + "/saccade_transport.h5", "r") as h5:
    for f in ["concentration_saccade_ng_ml", "concentration_steady_ng_ml", "concentration_difference_ng_ml"]:
        check("plane " + f, f in h5["planes"]["mid_sagittal"])
# the streamline panels' data: the mid-planes at each leg's peak omega and end and at the end of
# the run, the first at or just after D/2 (a step end), all after the steady flow's samples
with h5py.File(d + "/saccade.h5", "r") as h5:
    inst = h5["planes"]["instant_times_s"][...]
    labels = h5["planes"]["instant_times_s"].attrs["labels"].decode().split(";")
    D = s["duration_ms"] * 1e-3
    check("five instants", len(inst) == 5 and len(labels) == 5, list(inst))
    check("instants in order", bool(np.all(np.diff(inst) > 0)), list(inst))
    check("first instant at D/2", 0.5 * D - 1e-12 <= inst[0] <= 0.5 * D + 2 * D / 20, inst[0])
    check("last instant at the end", abs(inst[-1] - s["end_time_s"]) < 1e-12, inst[-1])
    for plane in ("mid_sagittal", "horizontal"):
        g = h5["planes"][plane]
        for suffix in ["_steady"] + [f"_t{k}" for k in range(len(inst))]:
            for f in ("speed_um_s", "velocity_u_um_s", "velocity_v_um_s"):
                check(f"plane {plane} {f}{suffix}", f + suffix in g)
    sp = h5["planes"]["horizontal"]
    check("peak-omega flow faster than the steady flow",
          np.nanmax(sp["speed_um_s_t0"][...]) > np.nanmax(sp["speed_um_s_steady"][...]),
          (np.nanmax(sp["speed_um_s_t0"][...]), np.nanmax(sp["speed_um_s_steady"][...])))
if errors:
    print("FAILED:", ", ".join(errors))
    sys.exit(1)
