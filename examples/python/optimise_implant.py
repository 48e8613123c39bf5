#!/usr/bin/python3
"""Implant design with a reduced model: the angle and release timescale that keep the
anterior-chamber mean concentration above a target for the longest time, with the
time-mean coefficient of variation of the quadrant means (uniformity) bounded.

SciPy's COBYLA over (angle [deg], log10 timescale [s]), scaled to the ROM's trained range,
from a few starting points; every objective evaluation is one ROM query (milliseconds).

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/optimise_implant.py ROM.h5
           [--target-ng-ml 1.0] [--cv-max 0.5] [--preset tiny] [--dose-ug 10]
"""
import argparse
import math

import numpy as np
from scipy.optimize import minimize

import aqueous


def time_above(t, y, target):
    """Total time [s] during which y(t) >= target (linear between output times)."""
    total = 0.0
    for k in range(len(t) - 1):
        a, b = y[k] - target, y[k + 1] - target
        dt = t[k + 1] - t[k]
        if a >= 0 and b >= 0:
            total += dt
        elif a >= 0 or b >= 0:
            total += dt * (max(a, b) / (abs(a) + abs(b)))
    return total


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rom", help="rom.h5 with an implant route (aqueous train)")
    p.add_argument("--target-ng-ml", type=float, default=1.0, help="AC mean concentration to stay above [ng/mL]")
    p.add_argument("--cv-max", type=float, default=0.5, help="bound on the time-mean CV of the quadrant means")
    p.add_argument("--preset", default=None, help="scenario mesh preset (only dose and output times matter)")
    p.add_argument("--dose-ug", type=float, default=None, help="drug dose [ug] (default: the scenario's)")
    args = p.parse_args()

    rom = aqueous.Rom(args.rom)
    rng = rom.info()["routes"]["implant"]
    (a_lo, a_hi), (t_lo, t_hi) = rng["location_deg"], rng["timescale_s"]
    l_lo, l_hi = math.log10(t_lo), math.log10(t_hi)
    overrides = {} if args.dose_ug is None else {"drug.dose_ug": args.dose_ug}
    sc = aqueous.Scenario.load("paper", overrides, preset=args.preset)

    # the design variables scaled to [0, 1]: u = (angle, log10 timescale) over the trained box
    def design(u):
        u = np.clip(u, 0.0, 1.0)
        return a_lo + u[0] * (a_hi - a_lo), 10.0 ** (l_lo + u[1] * (l_hi - l_lo))

    seen = {}

    def evaluate(u):
        key = tuple(np.round(np.asarray(u, dtype=float), 12))
        if key not in seen:
            angle, scale = design(u)
            r = rom.query("implant", timescale_s=scale, location=angle, scenario=sc, estimate=False)
            seen[key] = (r, time_above(r.t_s, r.mean_ac_ng_ml, args.target_ng_ml), r.summary["cv_time_mean"])
        return seen[key]

    objective = lambda u: -evaluate(u)[1] / 86400.0  # days above the target, maximised
    constraints = [{"type": "ineq", "fun": lambda u: args.cv_max - evaluate(u)[2]}]
    for i in range(2):
        constraints += [{"type": "ineq", "fun": lambda u, i=i: u[i]}, {"type": "ineq", "fun": lambda u, i=i: 1.0 - u[i]}]
    best = None
    for u0 in [(a, l) for a in (0.1, 0.5, 0.9) for l in (0.25, 0.75)]:
        res = minimize(objective, u0, method="COBYLA", constraints=constraints,
                       options={"rhobeg": 0.2, "maxiter": 200, "tol": 1e-4})
        feasible = all(c["fun"](res.x) >= -1e-6 for c in constraints)
        if feasible and (best is None or res.fun < best.fun):
            best = res
    if best is None:
        print(f"no placement keeps the time-mean CV below {args.cv_max}")
        return 1
    r, above_s, cv = evaluate(best.x)
    angle, scale = design(best.x)
    print(f"best implant: angle {angle:.2f} deg, timescale {scale:.4g} s ({len(seen)} ROM queries)")
    print(f"  AC mean >= {args.target_ng_ml} ng/mL for {above_s / 86400:.2f} days, "
          f"peak {r.mean_ac_ng_ml.max():.4g} ng/mL, time-mean CV {cv:.3f} (<= {args.cv_max})")
    print(f"  ROM rank {r.rank}, {r.solve_ms:.2f} ms per query")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
