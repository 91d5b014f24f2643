#!/usr/bin/env python3
"""Validation of study 002's shape segregation (its Figs. 6 and 7), on the
stored results of `make study002-shape` (examples/study002_drum/
shape_segregation.json, written by shape_runs.py: the runs take about 12
minutes on 2 cores, so this check reads them and does not rerun them).

The paper mixes spheres with blocky superquadrics "of the same a value" and
finds a core of blocky particles inside a corona of spheres, the spheres
faster down the flowing layer (60 % of the time at shape ratio 1.25, 95 % at
4.95). At equal half-axis a blocky particle is bigger than the sphere by
volume (volume-equivalent diameter 1.17 times for n = 4.55, 1.22 times for
n = 10.05), and in the quick drum that size difference wins: the blocky
particles ride the top of the flowing layer and go to the corona, as large
spheres do (quick_size2.toml). With equal volumes (the control run) the
shape acts alone and goes the paper's way. Asserted, with margins a broken
engine would miss (observed values of the stored runs in parentheses):
  - equal half-axis, n = 4.55 and 10.05, 9 revolutions: D_sr of spheres
    against blocky particles over the last three revolutions at most -0.03
    (-0.064, -0.077; a mixed bed gives about 0, the start -0.001 and +0.006)
    and their share of the annuli's volume lower in the kernel (the middle
    third of the bed's radial span) than in the corona (0.41 against 0.50,
    0.40 against 0.49): the blocky particles in the corona; the spheres faster in the flowing
    layer in at most 20 % of the samples (6 %, 4 %);
  - equal volume, n = 10.05, 3 revolutions: the spheres faster in at least
    55 % of the samples (70 %) and in at least 0.3 more of them than at equal
    half-axis; D_sr over the second half of the rotation at least +0.005
    (+0.025, from +0.002): the blocky particles drift to the core, slowly, as the paper
    says shape segregation does;
  - equal half-axis, n = 2.5 (shape ratio 1.25, 3 revolutions): the spheres
    faster more often than at n = 10.05, where the blocky particles are
    bigger (the speeds follow size first, then shape);
  - every run ended ok with no particle lost.

usage: study002_shape_check.py <demix> <repo root> <scratch dir>"""
import json
import os

from checks import entry, report


def main(demix, root, out):
    path = os.path.join(root, "examples", "study002_drum", "shape_segregation.json")
    with open(path) as f:
        stored = json.load(f)
    runs = {r["run"]: r for r in stored["runs"]}
    missing = [n for n in ("n4.55", "n10.05", "n2.5", "n10.05_equal_volume") if n not in runs]
    if missing:
        return report("study002 shape", [(False, f"{path} lacks the runs {missing}: make study002-shape")])
    a, b, low, ev = runs["n4.55"], runs["n10.05"], runs["n2.5"], runs["n10.05_equal_volume"]
    checks = []
    for r in (a, b):
        checks += [
            (r["dsr_end"] <= -0.03, f"{r['run']}, equal half-axis: D_sr over the last revolutions {r['dsr_end']:+.3f} <= -0.03 (blocky in the corona, by size)"),
            (r["blocky_share_core"] < r["blocky_share_corona"],
             f"{r['run']}: blocky share of the kernel {r['blocky_share_core']:.2f} < of the corona {r['blocky_share_corona']:.2f}"),
            (r["spheres_faster_share"] <= 0.2, f"{r['run']}: spheres faster in {r['spheres_faster_share']:.0%} of the samples <= 20 %"),
        ]
    checks += [
        (ev["spheres_faster_share"] >= 0.55, f"equal volume: spheres faster in {ev['spheres_faster_share']:.0%} of the samples >= 55 %"),
        (ev["spheres_faster_share"] - b["spheres_faster_share"] >= 0.3,
         f"equal volume against equal half-axis (n = 10.05): {ev['spheres_faster_share']:.0%} - {b['spheres_faster_share']:.0%} >= 30 %"),
        (ev["dsr_end"] >= 0.005, f"equal volume: D_sr over the second half of the rotation {ev['dsr_end']:+.3f} >= +0.005 (blocky towards the core)"),
        (low["spheres_faster_share"] > b["spheres_faster_share"],
         f"n = 2.5 spheres faster in {low['spheres_faster_share']:.0%} > n = 10.05's {b['spheres_faster_share']:.0%}"),
    ]
    for r in stored["runs"]:
        checks.append((r["status"] == "ok" and r["lost_particles"] == 0,
                       f"{r['run']}: status {r['status']}, lost particles {r['lost_particles']}"))
    return report("study002 shape", checks)


if __name__ == "__main__":
    entry(main, __doc__)
