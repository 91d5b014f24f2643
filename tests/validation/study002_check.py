#!/usr/bin/env python3
"""Validation run of study 002 (examples/study002_drum/quick.toml): in a
rotating drum, spheres of equal size and different density segregate
radially, the dense ones forming a core and the light ones a corona (the
paper's Fig. 1, after about two revolutions). Asserted over the last
revolution, with margins a broken engine would miss:
  - the light species' mean distance from the drum axis exceeds the dense
    species' (D_sr = 2 (r_l - r_d)/(r_l + r_d)) by at least 0.08 over the
    last revolution, while at the start of the rotation it is below 0.05
    (observed: about 0 at the start, samples of 0.10 to 0.14 in the last
    revolution; a bed that does not segregate stays within about 0.03 of 0);
  - the normalised radial area (dense particles inside the final core
    boundary over all particles) grows by at least 0.05 from the first sample
    to the mean of the last revolution (the final 0.5 s left out: samples
    next to the reference instant match its boundary by construction;
    observed 0.24 -> 0.335);
  - the run ends ok with no particle lost.

usage: study002_check.py <demix> <repo root> <scratch dir>"""
import csv
import os

from checks import entry, report, run_demix


def main(demix, root, out):
    scenario = os.path.join(root, "examples", "study002_drum", "quick.toml")
    summary = run_demix(demix, scenario, out)
    with open(os.path.join(out, "probes", "radial.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    dsr = [float(r["D_sr"]) for r in rows]
    start = [d for d, tt in zip(dsr, t) if tt <= t[0] + 0.3]
    end = [d for d, tt in zip(dsr, t) if tt >= t[-1] - 3.0]  # 20 rpm: 3 s per revolution
    d_start, d_end = sum(start) / len(start), sum(end) / len(end)
    with open(os.path.join(out, "probes", "core.csv"), newline="") as f:
        core = [(float(r["time_s"]), float(r["normalised_radial_area"])) for r in csv.DictReader(f)]
    t_last = core[-1][0]
    late = [a for tt, a in core if t_last - 3.0 <= tt <= t_last - 0.5]
    nra = [core[0][1], sum(late) / len(late)]
    checks = [
        (d_start < 0.05, f"D_sr at the start of the rotation {d_start:.3f} < 0.05 (mixed)"),
        (d_end >= 0.08, f"D_sr over the last revolution {d_end:.3f} >= 0.08 (light outside, dense core)"),
        (nra[-1] - nra[0] >= 0.05, f"normalised radial area {nra[0]:.3f} -> {nra[-1]:.3f} (last revolution) grows by >= 0.05"),
        (summary["status"] == "ok", f"run status {summary['status']}"),
        (summary.get("lost_particles", 0) == 0, f"lost particles: {summary.get('lost_particles')}"),
    ]
    return report("study002", checks)


if __name__ == "__main__":
    entry(main, __doc__)
