#!/usr/bin/env python3
"""Validation run of study 002 (examples/study002_drum/quick.toml): in a
rotating drum, spheres of equal size and different density segregate
radially, the dense ones forming a core and the light ones a corona (the
paper's Fig. 1, after about two revolutions). Asserted over the last
revolution, with margins a broken engine would miss:
  - the light species' mean distance from the drum axis exceeds the dense
    species' by at least 10 % (D_sr = 2 (r_l - r_d)/(r_l + r_d) >= 0.1),
    while at the start of the rotation it is below 0.05;
  - the normalised radial area (dense particles inside the final core
    boundary over all particles) grows by at least 0.05 from the first
    sample to the last;
  - the run ends ok with no particle lost.

One thread per run: `make validate` runs the studies side by side.

usage: study002_check.py <demix> <repo root> <scratch dir>"""
import csv
import json
import os
import subprocess
import sys


def main(demix, root, out):
    scenario = os.path.join(root, "examples", "study002_drum", "quick.toml")
    subprocess.run([demix, "run", scenario, "--out", out, "--quiet", "--threads", "1"], check=True)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "probes", "radial.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    dsr = [float(r["D_sr"]) for r in rows]
    start = [d for d, tt in zip(dsr, t) if tt <= t[0] + 0.3]
    end = [d for d, tt in zip(dsr, t) if tt >= t[-1] - 3.0]
    d_start, d_end = sum(start) / len(start), sum(end) / len(end)
    with open(os.path.join(out, "probes", "core.csv"), newline="") as f:
        nra = [float(r["normalised_radial_area"]) for r in csv.DictReader(f)]
    checks = [
        (d_start < 0.05, f"D_sr at the start of the rotation {d_start:.3f} < 0.05 (mixed)"),
        (d_end >= 0.1, f"D_sr over the last revolution {d_end:.3f} >= 0.1 (light outside, dense core)"),
        (nra[-1] - nra[0] >= 0.05, f"normalised radial area {nra[0]:.3f} -> {nra[-1]:.3f} grows by >= 0.05"),
        (summary["status"] == "ok", f"run status {summary['status']}"),
        (summary.get("lost_particles", 0) == 0, f"lost particles: {summary.get('lost_particles')}"),
    ]
    failed = 0
    for ok, msg in checks:
        print(("ok   " if ok else "FAIL ") + msg)
        failed += not ok
    print(f"study002: {len(checks) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:4]))
