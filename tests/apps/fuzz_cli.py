#!/usr/bin/env python3
"""Seeded random-mutation fuzzing of the command line (the CLI parsers and the option checks
behind them), as a user's typos and a script's bugs reach it.

Each case takes a valid command line of a fast command (query, explore and query --info on
a reduced model, a tiny transport, scenario overrides), applies one to three mutations
(a value replaced by a hostile one, a token deleted, duplicated, swapped or garbled, an
option of the command inserted with a hostile value, a --set key or value changed, a grid
string garbled) and runs it. Every case must end with

  - exit code 0, or exit code 2 with exactly one line on stderr (what is wrong);
  - no crash (signal), no other exit code, no hang (a time limit per case);
  - stderr without raw control bytes or malformed UTF-8;
  - no temporary file (*.tmp-*) left in the output folder.

Usage: fuzz_cli.py AQUEOUS ROM WORK_DIR [--cases N] [--seed S] [--timeout SECONDS] [--log FILE]
The ROM is a tiny reduced model of the implant and lens routes (aqueous train --preset tiny).
Prints one line per failing case and a summary; exit code 1 if any case failed.
"""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import time

HOSTILE = [
    "nan", "NaN", "inf", "-inf", "-1", "0", "-0", "1e308", "-1e308", "1e-320", "1e999", "", " ",
    "x" * 5000, "9" * 400, "\x01\x02", "\x7f", "\u00e9", "\u00b5m", "\ufeff", "-", "--", "=", ",", ":", ":::",
    "1,2", "1,2,3,4", "1,,2", "0x10", "1e", "1.2.3", "--quiet", "--help-me", "[[[]]]", "{a={a=1}}", "a=b",
    "../../../../etc/passwd", "/dev/null", "/dev/full", "/nonexistent/dir/x", "/proc/self/mem", "'", '"',
    "\\", "$HOME", "%s%s%n", "true", "720", "-200", "180.0000001", "4294967296", "-2147483649", "1_000",
    "timescale_s=1e6:1e8:3", "location=-60:60:3,location=-60:60:3", "implant", "injection", "lens", "tiny",
]
HOSTILE_BYTES = [b"\xff\xfe", b"\xc3\x28", b"\xed\xa0\x80", b"a\xf4\x90\x80\x80b", b"\x80"]
SET_KEYS = ["drug.dose_ug", "transport.n_times", "transport.t_star_end", "mesh.preset", "geometry.pupil_radius_mm",
            "numerics.flow_solver", "flow.inflow_ul_min", "bogus.key", "transport", "", "drug.dose_ug.x", "=",
            "transport.injection_radius_mm"]


def corpus(rom, out):
    """Valid command lines of commands that finish in about a second on tiny."""
    n41 = ["--set", "transport.n_times=41"]
    return [
        ["query", "--rom", rom, "--preset", "tiny", *n41, "--route", "implant", "--timescale-s", "5e6",
         "--location", "12.5", "--out", out],
        ["query", "--rom", rom, "--preset", "tiny", *n41, "--route", "lens", "--timescale-s", "2e5",
         "--outputs-only", "--out", out],
        ["query", "--rom", rom, "--preset", "tiny", *n41, "--route", "implant", "--timescale-s", "1e7",
         "--location", "-20", "--no-estimate", "--set", "drug.dose_ug=5"],
        ["query", "--rom", rom, "--info"],
        ["explore", "--rom", rom, "--preset", "tiny", *n41, "--route", "implant", "--grid",
         "timescale_s=1e6:1e8:3:log,location=-30:30:3", "--no-figures", "--target-ng-ml", "1", "--out", out],
        ["explore", "--rom", rom, "--preset", "tiny", *n41, "--route", "lens", "--grid", "timescale_s=1e5:1e6:3",
         "--no-figures", "--quiet", "--out", out],
        ["transport", "--preset", "tiny", "--route", "lens", "--timescale-s", "86400", "--set", "transport.n_times=5",
         "--quiet", "--out", out],
    ]


def options_of(command):
    """Options of the command that take a value or are flags (inserted with hostile values by the
    mutator); a hand-kept subset of what its --help lists."""
    return {
        "query": ["--rom", "--route", "--timescale-s", "--location", "--out", "--set", "--config", "--preset",
                  "--enrichment-vectors", "--fields", "--info", "--enrich-field", "--outputs-only"],
        "explore": ["--rom", "--route", "--grid", "--target-ng-ml", "--out", "--set", "--config", "--preset",
                    "--outputs-only"],
        "transport": ["--route", "--timescale-s", "--location", "--set", "--config", "--preset", "--out", "--cache"],
    }[command]


def garble(rng, token):
    if isinstance(token, bytes) or not token:
        return rng.choice(HOSTILE)
    chars = list(token)
    for _ in range(rng.randint(1, 3)):
        k = rng.randrange(len(chars))
        op = rng.randrange(4)
        if op == 0:
            chars[k] = rng.choice("0123456789.,:=-+eE x\u00e9")
        elif op == 1:
            del chars[k]
            if not chars:
                chars = ["-"]
        elif op == 2:
            chars.insert(k, rng.choice(":,=.-e"))
        else:
            chars[k] = chars[k] * rng.randint(2, 40)
    return "".join(chars)


def hostile(rng):
    return rng.choice(HOSTILE_BYTES) if rng.random() < 0.1 else rng.choice(HOSTILE)


def mutate(rng, args):
    args = list(args)
    command, rest = args[0], args[1:]
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        # mostly values (what gets past the parser to the checks behind it), then structure
        op = rng.choice([0, 0, 0, 0, 1, 2, 3, 4, 4, 5, 6, 6, 7])
        values = [i for i, a in enumerate(rest) if isinstance(a, bytes) or not str(a).startswith("--")]
        if op == 0 and values:  # a value replaced by a hostile one
            rest[rng.choice(values)] = hostile(rng)
        elif op == 1 and rest:  # a token deleted
            del rest[rng.randrange(len(rest))]
        elif op == 2 and rest:  # an option with its value given twice
            k = rng.randrange(len(rest))
            rest[k:k] = rest[k:k + 2]
        elif op == 3 and len(rest) > 1:  # two tokens swapped
            i, j = rng.randrange(len(rest)), rng.randrange(len(rest))
            rest[i], rest[j] = rest[j], rest[i]
        elif op == 4 and rest:  # a token garbled character by character
            k = rng.randrange(len(rest))
            rest[k] = garble(rng, rest[k])
        elif op == 5:  # an option of the command inserted with a hostile value
            k = rng.randrange(len(rest) + 1)
            rest[k:k] = [rng.choice(options_of(command)), hostile(rng)]
        elif op == 6:  # a scenario override with a key or value from the hostile lists
            value = hostile(rng)
            key = rng.choice(SET_KEYS)
            rest += ["--set", (key + "=").encode() + value if isinstance(value, bytes) else key + "=" + value]
        elif op == 7:  # an unknown option or a stray positional argument
            rest.insert(rng.randrange(len(rest) + 1), rng.choice(["--bogus", "-x", "stray", "--timescale", "-"]))
    return [command] + rest


def clean_text(data):
    """stderr holds no raw control bytes (but newlines) and is well-formed UTF-8."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return all(c in "\n" or ord(c) >= 0x20 and c != "\x7f" for c in text)


def show(args):
    def one(a):
        s = a.decode("utf-8", "backslashreplace") if isinstance(a, bytes) else a
        return repr(s if len(s) < 60 else s[:57] + "...")
    return " ".join(one(a) for a in args)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("aqueous")
    ap.add_argument("rom")
    ap.add_argument("work")
    ap.add_argument("--cases", type=int, default=120)
    ap.add_argument("--seed", type=int, default=20261222)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--log", help="write every case (arguments, exit code, last stderr line) to this file")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    env = dict(os.environ)
    env.setdefault("AQUEOUS_CACHE", os.path.join(a.work, "cache"))
    counts = {"0": 0, "2": 0}
    failures = []
    start = time.time()
    for case in range(a.cases):
        out = os.path.join(a.work, f"out{case}")
        base = corpus(a.rom, out)
        # the transport line is the slow one (a few seconds when it is valid): drawn less often
        args = mutate(rng, rng.choice(base[:-1]) if rng.random() < 0.9 else base[-1])
        try:
            p = subprocess.run([a.aqueous] + args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, timeout=a.timeout, env=env, cwd=a.work)
        except subprocess.TimeoutExpired:
            failures.append(f"case {case}: no answer within {a.timeout:.0f} s (hang?): {show(args)}")
            continue
        err = p.stderr
        lines = [line for line in err.split(b"\n") if line.strip()]
        problem = None
        if p.returncode < 0:
            problem = f"killed by {signal.Signals(-p.returncode).name}"
        elif p.returncode not in (0, 2):
            problem = f"exit code {p.returncode}"
        elif p.returncode == 2 and len(lines) != 1:
            problem = f"exit 2 with {len(lines)} stderr lines"
        elif not clean_text(err):
            problem = "raw control bytes or malformed UTF-8 on stderr"
        left = [os.path.join(d, f) for d, dirs, files in os.walk(a.work) for f in files + dirs if ".tmp-" in f]
        if left:
            problem = (problem + "; " if problem else "") + f"temporaries left: {left[:3]}"
        if a.log:
            with open(a.log, "a") as log:
                log.write(f"{p.returncode} {show(args)}\n    {lines[-1][:300] if lines else b''!r}\n")
        if problem:
            failures.append(f"case {case}: {problem}: {show(args)}\n    stderr: {err[:400]!r}")
        else:
            counts[str(p.returncode)] += 1
        shutil.rmtree(out, ignore_errors=True)
    for f in failures:
        print("FAIL", f)
    print(f"fuzz_cli: {a.cases} cases (seed {a.seed}) in {time.time() - start:.1f} s: {counts['0']} exit 0, "
          f"{counts['2']} exit 2 with one line, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
