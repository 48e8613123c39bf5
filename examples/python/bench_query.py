#!/usr/bin/python3
"""Cost of the Python layer: the wall time of rom.query seen from Python against the C++
evaluation time it reports (solve_ms), over random implant queries, and the wall time of
one rom.query_many over many random implant points.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/bench_query.py ROM.h5
           [--queries 1000] [--points 10000] [--preset tiny] [--n-times 41] [--threads 0]
"""
import argparse
import time

import numpy as np

import aqueous


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rom")
    p.add_argument("--queries", type=int, default=1000)
    p.add_argument("--points", type=int, default=10000)
    p.add_argument("--preset", default="tiny")
    p.add_argument("--n-times", type=int, default=41, help="transport.n_times of the scenario")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--no-estimate", action="store_true")
    args = p.parse_args()

    rom = aqueous.Rom(args.rom)
    info = rom.info()["routes"]["implant"]
    (a_lo, a_hi), (t_lo, t_hi) = info["location_deg"], info["timescale_s"]
    sc = aqueous.Scenario.load("paper", {"transport.n_times": args.n_times}, preset=args.preset)
    rng = np.random.default_rng(7)
    estimate = not args.no_estimate

    def draw(n):
        return 10.0 ** rng.uniform(np.log10(t_lo), np.log10(t_hi), n), rng.uniform(a_lo, a_hi, n)

    rom.query("implant", 5e6, 0.5 * (a_lo + a_hi), sc)  # the evaluator's per-flow set-up
    scales, angles = draw(args.queries)
    py_ms, cpp_ms = [], []
    for t, a in zip(scales, angles):
        start = time.perf_counter()
        r = rom.query("implant", float(t), float(a), sc, estimate=estimate)
        py_ms.append((time.perf_counter() - start) * 1e3)
        cpp_ms.append(r.solve_ms)
    py_ms, cpp_ms = np.array(py_ms), np.array(cpp_ms)
    print(f"rom.query, {args.queries} implant queries (rank {r.rank}, {args.n_times} output times, "
          f"estimate {estimate}): median Python {np.median(py_ms):.3f} ms, C++ solve_ms {np.median(cpp_ms):.3f} ms, "
          f"median difference {np.median(py_ms - cpp_ms):.3f} ms")

    scales, angles = draw(args.points)
    start = time.perf_counter()
    b = rom.query_many("implant", timescale_s=scales, location=angles, scenario=sc, estimate=estimate,
                       threads=args.threads)
    wall = time.perf_counter() - start
    print(f"rom.query_many, {args.points} implant points on {b.threads} threads: {wall:.3f} s wall "
          f"({wall / args.points * 1e3:.3f} ms per point; evaluations {b.wall_s:.3f} s, "
          f"sum of solve_ms {b.solve_ms.sum() / 1e3:.3f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
