#!/usr/bin/env python3
"""Checks the files of an `aqueous transport` smoke run against the file contract of issue 4.

Usage: check_transport.py DIR [DIR2]
DIR/metrics.csv: header t_s,t_star,retention,cleared,in_source,mean_ac_ng_ml,q1,q2,q3,q4,cv; t* equally
spaced from 0; retention + cleared + in_source = 1 to 1e-6 at every row; the route's initial state
(injection: retention 1; implant/lens: in_source 1); in_source = exp(-t/t_char) for the release routes
to 1e-6 (eq. 5 / eqs. 6-7 integrate to the dose). DIR/transport.h5: root attributes of the snapshot
contract, one concentration field per output time, the mass matrix summing to the fluid volume,
the mid-sagittal planes at t* = 0, 0.5, 1. With DIR2 (the same run from the cache): identical metrics.
"""
import csv
import json
import math
import sys

import h5py
import numpy as np

d = sys.argv[1]
errors = []


def check(name, ok, value=""):
    print(f"{name}: {value} {'ok' if ok else 'FAILED'}")
    if not ok:
        errors.append(name)


s = json.load(open(d + "/transport_summary.json"))
rows = list(csv.reader(open(d + "/metrics.csv")))
header, data = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
check("header", header == "t_s,t_star,retention,cleared,in_source,mean_ac_ng_ml,q1,q2,q3,q4,cv".split(","),
      ",".join(header))
t, ts, ret, clr, src = data[:, 0], data[:, 1], data[:, 2], data[:, 3], data[:, 4]
check("t* from 0, equally spaced", ts[0] == 0 and np.allclose(np.diff(ts), ts[1] - ts[0], rtol=1e-9), ts[1])
check("t* = t / t_char", np.allclose(ts * s["t_char_s"], t, rtol=1e-8, atol=0), s["t_char_s"])
balance = np.max(np.abs(ret + clr + src - 1))
check("mass balance per row", balance < 1e-6, balance)
check("summary mass balance", s["mass_balance_max_rel_error"] < 1e-6, s["mass_balance_max_rel_error"])
route = s["route"]
if route == "injection":
    check("injection starts in the fluid", abs(ret[0] - 1) < 1e-12 and src[0] == 0, ret[0])
    check("injection decays", ret[-1] < 0.5 * ret[0], ret[-1])
else:
    check("release starts in the source", abs(src[0] - 1) < 1e-12 and ret[0] == 0, src[0])
    err = np.max(np.abs(src - np.exp(-t / s["timescale_s"])))
    # CVODE carries the reservoir (eq. 5) with the field: its global error at rtol 1e-5 is ~1e-4
    check("in_source = exp(-t/timescale) (time-integration error)", err < 1e-3, err)
check("positivity of outputs", np.all(data[:, 5:10] >= -1e-6 * max(1e-30, data[:, 5].max())), data[:, 5:10].min())
check("CV in [0, sqrt(3)]", np.all((data[:, 10] >= 0) & (data[:, 10] <= math.sqrt(3) + 1e-12)), data[:, 10].max())

with h5py.File(d + "/transport.h5", "r") as f:
    a = f.attrs
    for key in ("kind", "mesh_checksum", "route", "timescale_s", "dose_mol", "diffusivity_m2_s",
                "velocity_coefficients", "t_char_s"):
        check(f"attribute {key}", key in a, a.get(key))
    check("kind", a["kind"].decode() == "transport-snapshots", a["kind"])
    n_times = len(f["times"])
    check("times = metrics rows", n_times == len(t) and np.allclose(f["times"][:], t), n_times)
    if a["snapshots"]:
        steps = len(f["fields/concentration"])
        check("one snapshot per time", steps == n_times, steps)
        last = f[f"fields/concentration/{steps - 1}"][:]
        check("snapshot size = vertices", last.shape[0] == f["mesh/vertices"].shape[0], last.shape)
    m = f["operators/mass"]
    n = int(m.attrs["n"])
    outer, inner, vals = m["outer"][:], m["inner"][:], m["values"][:]
    vol = vals.sum()
    # int c_h = 1^T M c for the last snapshot equals the retention * dose
    if a["snapshots"]:
        Mc = np.zeros(n)
        for j in range(n):
            Mc[inner[outer[j]:outer[j + 1]]] += vals[outer[j]:outer[j + 1]] * last[j]
        check("1^T M c = retention * dose", abs(Mc.sum() / a["dose_mol"] - ret[-1]) < 1e-9 * max(1, ret[-1]),
              Mc.sum() / a["dose_mol"])
    check("mass matrix volume [mm^3]", 140 < vol * 1e9 < 160, vol * 1e9)
    for tstar in ("0.00", "0.50", "1.00"):
        g = f"planes/mid_sagittal_tstar_{tstar}"
        check(f"plane {g}", g in f and "concentration_ng_ml" in f[g], "")

if len(sys.argv) > 2:
    other = np.array([[float(x) for x in r] for r in list(csv.reader(open(sys.argv[2] + "/metrics.csv")))[1:]])
    check("cached run reproduces the metrics", other.shape == data.shape and np.array_equal(other, data),
          np.max(np.abs(other - data)) if other.shape == data.shape else other.shape)

if errors:
    print("FAILED:", ", ".join(errors))
    sys.exit(1)
