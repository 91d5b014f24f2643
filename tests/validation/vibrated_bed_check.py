#!/usr/bin/env python3
"""Validation run: the vibrated binary bed (examples/vibrated_bed) must show
the Brazil-nut effect that study 004 reports: large spheres rise, small ones
sink. Checks, on the time series of a full run:
  - the vertical index D_sv = 2 (h_l - h_s) / (h_l + h_s) averaged over the
    last 2 s of vibration exceeds its value averaged over the first 0.2 s of
    vibration by at least 0.3 (study 004 fig. 6 shows D_sv rising from near 0
    to about 0.5-0.7 at Gamma >= 3; a broken engine leaves it flat or mixes);
  - the segregation probe's kinetics fit (probes/segregation.json) succeeds,
    with D_F - D_I >= 0.3 and a rate k determined to better than a third;
  - no particle is lost and the run's summary says ok.

usage: vibrated_bed_check.py <demix> <repo root> <scratch dir>"""
import csv
import json
import os
import subprocess
import sys


def main(demix, root, out):
    scenario = os.path.join(root, "examples", "vibrated_bed", "vibrated_bed.toml")
    subprocess.run([demix, "run", scenario, "--out", out, "--quiet"], check=True)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "timeseries.csv"), newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] == "vibrate"]
    t = [float(r["time_s"]) for r in rows]
    hl = [float(r["mean_z_large_m"]) for r in rows]
    hs = [float(r["mean_z_small_m"]) for r in rows]
    dsv = [2 * (a - b) / (a + b) for a, b in zip(hl, hs)]
    t0, t1 = t[0], t[-1]
    start = [d for d, tt in zip(dsv, t) if tt < t0 + 0.2]
    end = [d for d, tt in zip(dsv, t) if tt > t1 - 2.0]
    d_start, d_end = sum(start) / len(start), sum(end) / len(end)
    with open(os.path.join(out, "probes", "segregation.json")) as f:
        fit = json.load(f)["D_sv"]
    checks = [
        (fit["ok"], f"the D_sv kinetics fit succeeded: {fit}"),
        (fit["D_F"] - fit["D_I"] >= 0.3, f"fitted D_F {fit['D_F']:.3f} - D_I {fit['D_I']:.3f} >= 0.3"),
        (fit["k_per_s"] > 0 and fit["se_k_per_s"] < fit["k_per_s"] / 3,
         f"fitted k = {fit['k_per_s']:.3g} +- {fit['se_k_per_s']:.2g} 1/s"),
        (summary["status"] == "ok", f"run status {summary['status']}"),
        (summary.get("lost_particles", 0) == 0, f"lost particles: {summary.get('lost_particles')}"),
        (d_end - d_start >= 0.3, f"D_sv rose from {d_start:.3f} to {d_end:.3f} (need a rise of at least 0.3)"),
    ]
    failed = 0
    for ok, msg in checks:
        print(("ok   " if ok else "FAIL ") + msg)
        failed += not ok
    print(f"vibrated_bed: {len(checks) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
