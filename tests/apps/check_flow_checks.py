#!/usr/bin/env python3
"""Checks the numbers of the `aqueous flow --heat-advection --calibrate-tm` smoke run.

Usage: check_flow_checks.py DIR   (DIR/flow_summary.json of that run)
TM calibration: inlet pressure = IOP (27 mmHg) to 1e-3 mmHg, facility = Q / (IOP - EVP),
AC velocity unchanged by K_TM (relative change < 1e-6).
Heat advection: Picard converged (last change <= 1e-6), Peclet numbers of order 1-10,
no maximum-principle violation above 1 mK, AC mean velocity changed by less than 50 %.
"""
import json
import sys

s = json.load(open(sys.argv[1] + "/flow_summary.json"))
errors = []


def check(name, ok, value):
    print(f"{name}: {value} {'ok' if ok else 'FAILED'}")
    if not ok:
        errors.append(name)


t = s["tm_calibration"]
check("tm inlet pressure [mmHg]", abs(t["inlet_pressure_mmHg"] - t["target_inlet_pressure_mmHg"]) < 1e-3,
      t["inlet_pressure_mmHg"])
facility = s["inflow_ul_min"] / (t["target_inlet_pressure_mmHg"] - t["outlet_pressure_mmHg"])
check("tm facility [uL/min/mmHg]", abs(t["outflow_facility_ul_min_mmHg"] / facility - 1) < 1e-4,
      t["outflow_facility_ul_min_mmHg"])
check("tm AC mean velocity change", abs(t["ac_mean_velocity_rel_change"]) < 1e-6, t["ac_mean_velocity_rel_change"])
h = s["heat_advection"]
check("heat-advection last Picard change", h["picard_history"][-1] <= 1e-6, h["picard_history"][-1])
check("heat-advection Peclet (AC mean)", 0.5 < h["peclet_ac_mean"] < 50, h["peclet_ac_mean"])
check("heat-advection overshoot [K]", h["temperature_overshoot_K"] < 1e-3, h["temperature_overshoot_K"])
check("heat-advection AC mean change", abs(h["ac_mean_velocity_rel_change"]) < 0.5, h["ac_mean_velocity_rel_change"])
sys.exit(1 if errors else 0)
