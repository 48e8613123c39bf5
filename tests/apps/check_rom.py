#!/usr/bin/env python3
"""Checks the reduced-model smoke runs on tiny (tests/apps/CMakeLists.txt).

Usage: check_rom.py SMOKE_DIR
- the restarted train reused every full-order run (no new run folder) and wrote the same ranks;
- query metrics.csv has the full order's columns + error_estimate, cv_error_estimate; retention +
  cleared + in_source = 1 to 1e-8 (the constant field is in the basis: exact reduced mass balance);
  in_source = exp(-t/timescale) to 1e-12 (the reservoir is analytic online);
- query --outputs-only: the same metrics.csv, no field estimate (null in query.json);
- verify: finite true errors and estimates, relative L2 field error below 0.2 on this tiny training set;
- explore: one row per grid point, finite outputs, the CV smallest for the implant at 0 deg, on the
  upright flow's symmetry plane y = 0 (which is also a quadrant plane), at every timescale;
- bench rom: one row per route in the file, positive times ordered median <= p95 <= max.
"""
import csv
import json
import sys

import numpy as np

d = sys.argv[1]
errors = []


def check(name, ok, value=""):
    print(f"{name}: {value} {'ok' if ok else 'FAILED'}")
    if not ok:
        errors.append(name)


a = json.load(open(d + "/rom/rom.h5.train.json"))
b = json.load(open(d + "/rom/rom-again.h5.train.json"))
for route in a["routes"]:
    check(f"restart reuses runs ({route})", b["routes"][route]["full_order_s"] == 0.0, b["routes"][route]["full_order_s"])
    check(f"restart same rank ({route})", a["routes"][route]["rank"] == b["routes"][route]["rank"], b["routes"][route]["rank"])

rows = list(csv.reader(open(d + "/rom-query/metrics.csv")))
check("query header", rows[0] == "t_s,t_star,retention,cleared,in_source,mean_ac_ng_ml,q1,q2,q3,q4,cv,error_estimate,cv_error_estimate".split(","),
      ",".join(rows[0]))
m = np.array([[float(x) for x in r] for r in rows[1:]])
bal = np.max(np.abs(m[:, 2] + m[:, 3] + m[:, 4] - 1))
check("reduced mass balance", bal < 1e-8, bal)
q = json.load(open(d + "/rom-query/query.json"))
src = np.max(np.abs(m[:, 4] - np.exp(-m[:, 0] / q["timescale_s"])))
check("in_source analytic (CSV has 10 digits)", src < 1e-9, src)
check("query estimate present", q["error_estimate"]["relative_l2_field"] > 0, q["error_estimate"])
# --outputs-only: the same outputs and bounds (metrics.csv), no field estimate
o = np.array([[float(x) for x in r] for r in list(csv.reader(open(d + "/rom-query-outputs/metrics.csv")))[1:]])
same = o.shape == m.shape and np.array_equal(o, m, equal_nan=True)  # CV is NaN at t = 0 (no drug yet)
check("outputs-only metrics equal the full query's", same, np.nanmax(np.abs(o - m)) if o.shape == m.shape else o.shape)
qo = json.load(open(d + "/rom-query-outputs/query.json"))
check("outputs-only has no field estimate", qo["error_estimate"]["relative_l2_field"] is None, qo["error_estimate"]["relative_l2_field"])

v = json.load(open(d + "/rom-verify/verify.json"))
for route, x in v["routes"].items():
    check(f"verify {route} errors finite", np.isfinite(x["max_true_rel_l2"]) and np.isfinite(x["effectivity_max"]), x["max_true_rel_l2"])
    check(f"verify {route} rel L2 < 0.2", x["max_true_rel_l2"] < 0.2, x["max_true_rel_l2"])

e = np.genfromtxt(d + "/rom-explore/explore.csv", delimiter=",", names=True)
check("explore rows", len(e) == 30, len(e))
check("explore finite", np.all(np.isfinite(e["cv_time_mean"])) and np.all(np.isfinite(e["estimate_rel_l2"])), "")
cv = e["cv_time_mean"].reshape(5, 6)  # location rows (-30..30), timescale columns
check("explore CV smallest at 0 deg (the flow's symmetry plane)", np.all(np.argmin(cv, axis=0) == 2), cv[:, 0])

b = json.load(open(d + "/rom-bench/bench_rom.json"))
check("bench rom routes", sorted(r["route"] for r in b["rows"]) == ["implant", "lens"], [r["route"] for r in b["rows"]])
check("bench rom times ordered",
      all(0 < r["median_ms"] <= r["p95_ms"] <= r["max_ms"] and r["first_query_ms"] > 0 for r in b["rows"]), b["rows"])

if errors:
    print("FAILED:", ", ".join(errors))
    sys.exit(1)
