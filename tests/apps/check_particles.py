# Checks the outputs of `aqueous particles` in DIR: the CSV columns, released = in_fluid +
# on_walls + cleared at every output time, the HDF5 layout against the XDMF sidecar
# (tests/io/xdmf_check.py), the summary's keys; and, if ParaView's pvbatch is installed,
# that ParaView reads every particle at the last output time.
# Usage: /usr/bin/python3 check_particles.py DIR
import csv
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

d = sys.argv[1]
here = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(d, "particle_metrics.csv")) as f:
    rows = list(csv.reader(f))
header = rows[0]
assert header == "t_s,t_star,released,in_fluid,on_walls,cleared,q1,q2,q3,q4,cv".split(","), header
data = [[float(x) for x in r] for r in rows[1:]]
for r in data:
    released, in_fluid, on_walls, cleared = r[2:6]
    assert released == in_fluid + on_walls + cleared, r
assert all(b[2] >= a[2] and b[5] >= a[5] for a, b in zip(data, data[1:])), "released and cleared must not decrease"
summary = json.load(open(os.path.join(d, "particle_summary.json")))
for key in ["n_particles", "final", "wall_fractions", "residence_time_s", "cv_time_mean", "cv_time_mean_standard_error",
            "steps", "steps_per_particle", "particle_steps_per_s", "wall_s", "peak_rss_mb"]:
    assert key in summary, key
n = summary["n_particles"]
assert summary["stuck"] == 0, summary["stuck"]
with h5py.File(os.path.join(d, "particles.h5"), "r") as h5:
    assert h5.attrs["format"].decode() == "aqueous-particles"
    k = len(h5["times"])
    assert k == len(data), (k, len(data))
    last = h5["particles/status/%d" % (k - 1)][...]
    assert (last >= 1).sum() == data[-1][2], "released in the file and the table differ"
    assert h5["particles/positions/0"].shape == (n, 3)
    assert h5["trajectories/positions"].shape[1:] == (len(h5["trajectories/age_s"]), 3)
    # Figure 7 needs paths, not single points: most stored particles have a path of >= 2 samples.
    finite = np.isfinite(h5["trajectories/positions"][...][:, :, 0]).sum(axis=1)
    assert (finite >= 2).mean() > 0.5, "trajectories: most paths have fewer than 2 samples: %s" % finite[:20]
out = subprocess.run([sys.executable, os.path.join(here, "..", "io", "xdmf_check.py"), os.path.join(d, "particles.xdmf")],
                     capture_output=True, text=True)
assert out.returncode == 0, out.stdout + out.stderr
msg = "particles ok: %d outputs, %d particles, final %s" % (k, n, summary["final"])
pvbatch = shutil.which("pvbatch")
if pvbatch:
    script = os.path.join(d, "check_paraview.py")
    with open(script, "w") as f:
        f.write("from paraview.simple import *\n"
                "r = OpenDataFile(%r)\n"
                "r.UpdatePipeline(r.TimestepValues[-1])\n"
                "print('points', r.GetDataInformation().GetNumberOfPoints())\n" % os.path.join(d, "particles.xdmf"))
    pv = subprocess.run([pvbatch, script], capture_output=True, text=True, timeout=300)
    assert pv.returncode == 0, pv.stdout + pv.stderr
    points = [l for l in pv.stdout.splitlines() if l.startswith("points")]
    assert points and int(points[-1].split()[1]) == n, pv.stdout + pv.stderr
    msg += "; ParaView (pvbatch) reads %d points" % n
print(msg)
