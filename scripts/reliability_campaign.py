#!/usr/bin/env python3
"""The reliability campaign, as a new user would meet the failures, on the tiny mesh:

  bad-input      random mutations of valid command lines (tests/apps/fuzz_cli.py) and of the
                 shipped scenario file, run through the CLI;
  corruption     byte flips and truncations of a rom.h5 (query), of a snapshot file (train
                 from it) and of a cache entry's flow.h5 (transport);
  kill-train     SIGKILL of `train` at random times, then the same train again: the ROM must
                 equal an uninterrupted train's, nothing may be left behind;
  term-train     SIGTERM of `train`: exit 143 with one line, nothing left, then resume;
  concurrency    pairs of `query` writing to one output folder;
  signals        SIGINT / SIGTERM of `transport` at random times within a run.

Every case must end in exit 0 (with a result equal to the reference where one exists) or
exit 2 with one line (a signal: 128 + signal, one line); no crash, no hang, no silent wrong
result, no *.tmp-* file left. Prints one line per campaign and writes WORK/campaign.json.

Usage: scripts/reliability_campaign.py [--aqueous build/apps/aqueous/aqueous] [--work /tmp/aqueous-campaign]
                                       [--kills 20] [--terms 10] [--flips 200] [--fuzz 500] [--seed 1]
"""
import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TRAIN = ["train", "--preset", "tiny", "--quiet", "--set", "transport.n_times=41", "--routes", "implant,lens",
         "--max-runs", "4", "--tol", "0.02"]
QUERY = ["query", "--preset", "tiny", "--set", "transport.n_times=41", "--route", "implant", "--location", "12.5"]


class Campaign:
    def __init__(self, name):
        self.name, self.cases, self.failures, self.notes = name, 0, [], []
        self.start = time.time()

    def fail(self, text):
        self.failures.append(text)
        print(f"  FAIL {self.name}: {text}", flush=True)

    def summary(self):
        return {"campaign": self.name, "cases": self.cases, "failures": len(self.failures),
                "failure_texts": self.failures[:20], "notes": self.notes, "wall_s": round(time.time() - self.start, 1)}


def run(aq, args, env, timeout=300, **kw):
    return subprocess.run([aq] + args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          timeout=timeout, env=env, **kw)


def lines(data):
    return [line for line in data.split(b"\n") if line.strip()]


def temporaries(root):
    return [os.path.join(d, f) for d, dirs, files in os.walk(root) for f in files + dirs if ".tmp-" in f]


def rom_signature(path):
    """What must not change between two trainings of the same ROM: every dataset's stored
    hash and every attribute but the snapshot paths (the run folders differ)."""
    import h5py
    sig = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            for k, v in obj.attrs.items():
                if k in ("snapshot_files", "checksum_attributes_xxh64"):
                    continue
                sig[name + "@" + k] = repr(v.tolist() if hasattr(v, "tolist") else v)
        f.visititems(visit)
        for k, v in f.attrs.items():
            if k != "checksum_attributes_xxh64":
                sig["/@" + k] = repr(v)
    return sig


def check_exit(c, label, p, allowed=(0, 2)):
    err = lines(p.stderr)
    if p.returncode < 0:
        c.fail(f"{label}: killed by {signal.Signals(-p.returncode).name}")
    elif p.returncode not in allowed:
        c.fail(f"{label}: exit {p.returncode}: {p.stderr[-300:]!r}")
    elif p.returncode == 2 and len(err) != 1:
        c.fail(f"{label}: exit 2 with {len(err)} stderr lines: {p.stderr[:300]!r}")
    return p.returncode


def bad_input(aq, work, env, rom, rng, n_fuzz):
    c = Campaign("bad-input")
    # the command line
    p = subprocess.run([sys.executable, os.path.join(ROOT, "tests", "apps", "fuzz_cli.py"), aq, rom,
                        os.path.join(work, "fuzz"), "--cases", str(n_fuzz), "--seed", str(rng.randrange(1 << 30))],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True)
    c.cases += n_fuzz
    for line in p.stdout.splitlines():
        if line.startswith("FAIL"):
            c.fail(line[5:400])
    c.notes.append(p.stdout.strip().splitlines()[-1] if p.stdout.strip() else "fuzz_cli printed nothing")
    # the scenario file: line and byte mutations of paper.toml, loaded by `mesh` (which then
    # meshes tiny when the mutant is valid)
    with open(os.path.join(ROOT, "data", "scenarios", "paper.toml"), "rb") as f:
        paper = f.read()
    d = os.path.join(work, "scenario")
    os.makedirs(d, exist_ok=True)
    for k in range(100):
        text = bytearray(paper)
        for _ in range(rng.randint(1, 4)):
            op = rng.randrange(4)
            i = rng.randrange(len(text))
            if op == 0:
                text[i] = rng.randrange(256)
            elif op == 1:
                del text[i:i + rng.randint(1, 40)]
            elif op == 2:
                text[i:i] = rng.choice([b"[", b"]", b"=", b"\"", b"\n", b"1e999", b"nan", b"-", b"[[[[[[", b"\x00"])
            else:
                j = text.find(b"\n", i)
                text[i:i] = text[i:j + 1 if j >= 0 else len(text)] * rng.randint(1, 3)
        path = os.path.join(d, f"mutant{k}.toml")
        with open(path, "wb") as f:
            f.write(bytes(text))
        out = os.path.join(d, f"out{k}")
        try:
            p = run(aq, ["mesh", "--config", path, "--preset", "tiny", "--quiet", "--out", out], env, timeout=120)
        except subprocess.TimeoutExpired:
            c.fail(f"scenario mutant {k}: no answer in 120 s")
            continue
        c.cases += 1
        check_exit(c, f"scenario mutant {k}", p)
        shutil.rmtree(out, ignore_errors=True)
    return c


def flip_bytes(src, dst, rng, n):
    data = bytearray(open(src, "rb").read())
    for _ in range(n):
        data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
    open(dst, "wb").write(bytes(data))


def corruption(aq, work, env, rom, rng, n_flips):
    c = Campaign("corruption")
    d = os.path.join(work, "corrupt")
    os.makedirs(d, exist_ok=True)
    ref = run(aq, QUERY + ["--rom", rom, "--timescale-s", "5e6"], env)
    if ref.returncode != 0:
        c.fail(f"reference query failed: {ref.stderr[:300]!r}")
        return c
    reference = json.loads(ref.stdout)
    silent = 0
    for k in range(n_flips):
        bad = os.path.join(d, "rom.h5")
        if k % 10 == 9:  # truncated
            data = open(rom, "rb").read()
            open(bad, "wb").write(data[: rng.randrange(len(data))])
        else:
            flip_bytes(rom, bad, rng, rng.choice([1, 1, 4, 100]))
        p = run(aq, QUERY + ["--rom", bad, "--timescale-s", "5e6"], env)
        c.cases += 1
        if check_exit(c, f"rom.h5 mutant {k}", p) == 0:
            got = json.loads(p.stdout)
            same = all(got.get(key) == reference.get(key) for key in ("final", "peak_mean_ac_ng_ml", "cv_time_mean"))
            if not same:
                silent += 1
                c.fail(f"rom.h5 mutant {k}: exit 0 with other numbers (silent wrong result)")
    c.notes.append(f"rom.h5: {n_flips} mutants (every 10th truncated), {silent} silent wrong results")
    # a cache entry's flow.h5 flipped: the next transport warns, rebuilds and gives the same metrics
    cache = os.path.join(d, "cache")
    env2 = dict(env, AQUEOUS_CACHE=cache)
    base = ["transport", "--preset", "tiny", "--route", "lens", "--set", "transport.n_times=11", "--quiet"]
    first = run(aq, base + ["--out", os.path.join(d, "t0")], env2)
    check_exit(c, "cache reference", first, (0,))
    metrics0 = open(os.path.join(d, "t0", "metrics.csv")).read() if first.returncode == 0 else None
    for k in range(8):
        entries = [os.path.join(cache, e) for e in os.listdir(cache) if os.path.isdir(os.path.join(cache, e))
                   and not e.endswith(".lock") and ".tmp-" not in e]
        flows = [os.path.join(e, "flow.h5") for e in entries if os.path.exists(os.path.join(e, "flow.h5"))]
        if not flows:
            c.fail("no cache entry with a flow.h5")
            break
        target = flows[0]
        flip_bytes(target, target + ".bad", rng, rng.choice([1, 10, 100]))
        os.replace(target + ".bad", target)
        out = os.path.join(d, f"t{k + 1}")
        p = run(aq, base + ["--out", out], env2)
        c.cases += 1
        if check_exit(c, f"flow.h5 mutant {k}", p) == 0 and open(os.path.join(out, "metrics.csv")).read() != metrics0:
            c.fail(f"flow.h5 mutant {k}: exit 0 with other metrics (silent wrong result)")
    left = temporaries(d)
    if left:
        c.fail(f"temporaries left: {left[:3]}")
    return c


def train_interrupted(aq, work, env, rng, n, sig, reference_sig, duration_s):
    c = Campaign("kill-train" if sig == signal.SIGKILL else "term-train")
    d = os.path.join(work, c.name)
    interrupted = 0
    for k in range(n):
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        out = os.path.join(d, "rom.h5")
        at = rng.uniform(0.2, 0.95) * duration_s
        p = subprocess.Popen([aq] + TRAIN + ["--out", out], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, env=env)
        try:
            p.wait(timeout=at)
            finished = True
        except subprocess.TimeoutExpired:
            finished = False
            p.send_signal(sig)
        err = p.communicate(timeout=120)[1]
        c.cases += 1
        interrupted += not finished
        if not finished:
            if sig == signal.SIGTERM:
                if p.returncode != 128 + signal.SIGTERM:
                    c.fail(f"{k}: SIGTERM at {at:.1f} s gave exit {p.returncode}: {err[-300:]!r}")
                elif len(lines(err)) != 1:
                    c.fail(f"{k}: SIGTERM at {at:.1f} s: {len(lines(err))} stderr lines: {err[:300]!r}")
                left = temporaries(d)
                if left:
                    c.fail(f"{k}: SIGTERM at {at:.1f} s left {left[:3]}")
        resumed = run(aq, TRAIN + ["--out", out], env)
        if check_exit(c, f"{k}: resume after the signal at {at:.1f} s", resumed, (0,)) != 0:
            continue
        if rom_signature(out) != reference_sig:
            c.fail(f"{k}: resumed ROM (signal at {at:.1f} s) differs from the uninterrupted one")
        left = temporaries(d)
        if left:
            c.fail(f"{k}: after the resume, temporaries left: {left[:3]}")
    c.notes.append(f"{n} signals at uniform times in [0.2, 0.95] x {duration_s:.1f} s (an uninterrupted train), "
                   f"{interrupted} landed before the train ended")
    return c


def concurrency(aq, work, env, rom, n):
    c = Campaign("concurrency")
    d = os.path.join(work, "pairs")
    refused = 0
    for k in range(n):
        out = os.path.join(d, f"q{k}")
        ps = [subprocess.Popen([aq] + QUERY + ["--rom", rom, "--timescale-s", ts, "--out", out],
                               stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
              for ts in ("5e6", "2e7")]
        codes = []
        for p in ps:
            err = p.communicate(timeout=120)[1]
            codes.append(p.returncode)
            if p.returncode == 2:
                refused += 1
                if len(lines(err)) != 1:
                    c.fail(f"pair {k}: refused with {len(lines(err))} lines")
            elif p.returncode != 0:
                c.fail(f"pair {k}: exit {p.returncode}: {err[-300:]!r}")
        c.cases += 1
        # the folder holds one query's files, not a mixture: query.json's final retention is
        # metrics.csv's last row
        try:
            q = json.load(open(os.path.join(out, "query.json")))
            rows = open(os.path.join(out, "metrics.csv")).read().strip().splitlines()
            header, last = rows[0].split(","), rows[-1].split(",")
            retention = float(last[header.index("retention")])
            if abs(retention - q["final"]["retention"]) > 1e-9 * max(1.0, abs(retention)):
                c.fail(f"pair {k}: query.json and metrics.csv are of different queries")
        except (OSError, ValueError, KeyError) as e:
            c.fail(f"pair {k}: outputs unreadable after exits {codes}: {e}")
    left = temporaries(d)
    if left:
        c.fail(f"temporaries left: {left[:3]}")
    c.notes.append(f"{n} pairs, {refused} second writers refused with one line")
    return c


def signals(aq, work, env, rng, n):
    c = Campaign("signals")
    d = os.path.join(work, "signals")
    command = ["transport", "--preset", "tiny", "--route", "implant", "--quiet"]

    def start(k, cache):
        return subprocess.Popen([aq] + command + ["--out", os.path.join(d, f"t{k}")], stdin=subprocess.DEVNULL,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=dict(env, AQUEOUS_CACHE=cache))

    # how long a run takes with a cold and with a warm cache entry: the signals land within it
    durations = []
    for k, cache in enumerate((os.path.join(d, "timing-cache"),) * 2):
        t0 = time.time()
        start(f"timing{k}", cache).communicate(timeout=600)
        durations.append(time.time() - t0)
    stopped = before_main = 0
    for k in range(n):
        cold = k % 2 == 0  # every other run builds its cache entry
        cache = os.path.join(d, f"cache{k}")
        if not cold:
            shutil.copytree(os.path.join(d, "timing-cache"), cache)
        sig = signal.SIGINT if k % 4 < 2 else signal.SIGTERM
        at = rng.uniform(0.05, 0.95) * durations[0 if cold else 1]
        p = start(k, cache)
        try:
            p.wait(timeout=at)
        except subprocess.TimeoutExpired:
            p.send_signal(sig)
        err = p.communicate(timeout=120)[1]
        c.cases += 1
        stopped += p.returncode == 128 + sig
        # a signal before main (the dynamic loader takes ~0.2 s over ~180 libraries) ends the
        # process by the signal's default action: fine if it had not written anything yet
        if p.returncode == -sig and not os.path.exists(os.path.join(d, f"t{k}")):
            before_main += 1
        elif p.returncode not in (0, 128 + sig):
            c.fail(f"{k}: {sig.name} at {at:.2f} s: exit {p.returncode}: {err[-300:]!r}")
        elif p.returncode != 0 and len(lines(err)) != 1:
            c.fail(f"{k}: {sig.name} at {at:.2f} s: {len(lines(err))} stderr lines")
        left = temporaries(d)
        if left:
            c.fail(f"{k}: {sig.name} at {at:.2f} s left {left[:3]}")
    c.notes.append(f"{n} SIGINTs and SIGTERMs at uniform times within a run ({durations[0]:.1f} s with a cold "
                   f"cache entry, {durations[1]:.1f} s warm): {stopped} stopped a run with one line, {before_main} came "
                   f"before main (the default action, nothing written)")
    return c


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aqueous", default=os.path.join(ROOT, "build", "apps", "aqueous", "aqueous"))
    ap.add_argument("--work", default="/tmp/aqueous-campaign")
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--terms", type=int, default=10)
    ap.add_argument("--flips", type=int, default=200)
    ap.add_argument("--fuzz", type=int, default=500)
    ap.add_argument("--pairs", type=int, default=20)
    ap.add_argument("--signals", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    aq = os.path.abspath(a.aqueous)
    rng = random.Random(a.seed)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    env = dict(os.environ, AQUEOUS_CACHE=os.path.join(a.work, "cache"))
    # the reference: an uninterrupted train (the first also builds the cache entry)
    rom = os.path.join(a.work, "reference", "rom.h5")
    run(aq, TRAIN + ["--out", os.path.join(a.work, "warm", "rom.h5")], env, timeout=1800)
    t0 = time.time()
    p = run(aq, TRAIN + ["--out", rom], env, timeout=1800)
    duration = time.time() - t0
    if p.returncode != 0:
        print(f"reference train failed: {p.stderr[-500:]!r}")
        return 1
    reference_sig = rom_signature(rom)
    print(f"reference train: {duration:.1f} s", flush=True)
    results = []
    for step in (lambda: bad_input(aq, a.work, env, rom, rng, a.fuzz),
                 lambda: corruption(aq, a.work, env, rom, rng, a.flips),
                 lambda: train_interrupted(aq, a.work, env, rng, a.kills, signal.SIGKILL, reference_sig, duration),
                 lambda: train_interrupted(aq, a.work, env, rng, a.terms, signal.SIGTERM, reference_sig, duration),
                 lambda: concurrency(aq, a.work, env, rom, a.pairs),
                 lambda: signals(aq, a.work, env, rng, a.signals)):
        c = step()
        s = c.summary()
        results.append(s)
        print(f"{s['campaign']:12s} {s['cases']:5d} cases, {s['failures']:3d} failed, {s['wall_s']:7.1f} s  "
              + "; ".join(s["notes"]), flush=True)
    with open(os.path.join(a.work, "campaign.json"), "w") as f:
        json.dump({"seed": a.seed, "reference_train_s": duration, "campaigns": results}, f, indent=2)
    total = sum(s["failures"] for s in results)
    print(f"campaign: {sum(s['cases'] for s in results)} cases, {total} failed; {os.path.join(a.work, 'campaign.json')}")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
