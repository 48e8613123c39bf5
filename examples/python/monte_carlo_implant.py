#!/usr/bin/python3
"""Monte Carlo of implant placement with a reduced model: random angles (uniform) and
release timescales (log-uniform) over the ROM's trained range, evaluated in one batched
call (rom.query_many, all cores), histograms of the peak AC mean concentration, the time
above a target and the time-mean CV, written as a PNG.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/monte_carlo_implant.py ROM.h5
           [--samples 10000] [--target-ng-ml 1.0] [--preset tiny] [--out monte_carlo_implant.png]
"""
import argparse
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import aqueous


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rom", help="rom.h5 with an implant route (aqueous train)")
    p.add_argument("--samples", type=int, default=10000)
    p.add_argument("--target-ng-ml", type=float, default=1.0)
    p.add_argument("--preset", default=None, help="scenario mesh preset (only dose and output times matter)")
    p.add_argument("--threads", type=int, default=0, help="0: one per core")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="monte_carlo_implant.png")
    args = p.parse_args()

    rom = aqueous.Rom(args.rom)
    rng_info = rom.info()["routes"]["implant"]
    (a_lo, a_hi), (t_lo, t_hi) = rng_info["location_deg"], rng_info["timescale_s"]
    rng = np.random.default_rng(args.seed)
    angles = rng.uniform(a_lo, a_hi, args.samples)
    scales = 10.0 ** rng.uniform(np.log10(t_lo), np.log10(t_hi), args.samples)
    sc = aqueous.Scenario.load("paper", preset=args.preset)

    start = time.perf_counter()
    b = rom.query_many("implant", timescale_s=scales, location=angles, scenario=sc, estimate=False,
                       threads=args.threads)
    wall = time.perf_counter() - start

    peak = b.mean_ac_ng_ml.max(axis=1)
    dt = np.diff(b.t_s, axis=1)
    above = (b.mean_ac_ng_ml >= args.target_ng_ml).astype(float)
    days_above = np.sum(0.5 * (above[:, 1:] + above[:, :-1]) * dt, axis=1) / 86400.0
    cv = b.cv[:, 1:]
    cv_mean = np.sum(0.5 * (cv[:, 1:] + cv[:, :-1]) * dt[:, 1:], axis=1) / (b.t_s[:, -1] - b.t_s[:, 1])

    print(f"{args.samples} implant placements in {wall:.2f} s ({b.threads} threads, "
          f"C++ solve median {np.median(b.solve_ms):.3f} ms, rank {b.rank})")
    print(f"peak AC mean: median {np.median(peak):.4g} ng/mL, 5-95 % [{np.percentile(peak, 5):.4g}, "
          f"{np.percentile(peak, 95):.4g}]")
    print(f"days above {args.target_ng_ml} ng/mL: median {np.median(days_above):.3g}; "
          f"time-mean CV median {np.nanmedian(cv_mean):.3g}")

    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    ax[0].hist(peak, bins=60, color="C0")
    ax[0].set_xlabel("peak AC mean [ng/mL]")
    ax[1].hist(days_above, bins=60, color="C1")
    ax[1].set_xlabel(f"days with AC mean >= {args.target_ng_ml} ng/mL")
    ax[2].hist(cv_mean[np.isfinite(cv_mean)], bins=60, color="C2")
    ax[2].set_xlabel("time-mean CV of the quadrant means")
    for a in ax:
        a.set_ylabel("placements")
    fig.suptitle(f"{args.samples} random implant placements (angle {a_lo:g}..{a_hi:g} deg, "
                 f"1/gamma {t_lo:.3g}..{t_hi:.3g} s)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
