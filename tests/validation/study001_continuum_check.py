#!/usr/bin/env python3
"""Validation of study 001's continuum model (examples/study001_silo/README.md,
"Continuum model"): the paper's eqs. 1 to 4 on rings about the silo axis,
with Nedderman & Tuzun's kinematic flow held at the DEM's mass rate, fitted
to the fines' share of each tenth of the stream discharged onto the belt
(quick.toml's DEM run), then predicting the free discharge without the
belt (quick_no_belt.toml) from the same charge. The DEM results are reused
(examples/study001_silo/dem/: the settled charge coarse-grained on the
model's grid and both runs' discharged streams); the check runs the fit.
Counting noise: a tenth holds about 0.1 kg, some 530 fine and 80 coarse
spheres, so its fines share scatters by x0 (1 - x0) sqrt(1/N_f + 1/N_c) =
0.019 around a smooth curve. Asserted:
  - the fit converges, with RMS residual <= 0.025 over the ten tenths
    (observed 0.015; the charge's fraction 0.2 everywhere leaves 0.080).
    With six degrees of freedom a right model's RMS is 0.019 sqrt(chi2_6
    / 10): about 0.015, above 0.025 with probability 0.008. The bound
    is below what the DEM charge carried by the flow alone gives: the
    same fit without percolation and sieving (D and B fitted) leaves
    0.029, so a segregation term that does nothing fails the check;
  - the prediction without the belt differs from its DEM run by RMS <= 0.03
    (observed 0.016), and its first-minus-last-quarter difference of the
    fines share is within 0.05 of the DEM's (observed 0.182 against 0.188);
  - every species' volume is conserved to 1e-12 (in the silo plus out),
    and every partial fraction stays in [0, 1].
The prediction's bounds alone would pass the model without segregation
(RMS 0.024, quarters 0.146): a right model exceeds RMS 0.03 with
probability 0.005 (chi2 with 10 degrees of freedom), and 0.05 is about 3 sigma
of the difference of two quarters (0.017, a quarter holding some 1300
fine and 190 coarse spheres); tighter bounds would fail a right model too
often once the DEM data are regenerated. The fit's bound is the
one that tells segregation from none.
Reported, not asserted: the prediction of the flat-bottomed silo
(quick_flat.toml, fit_silo.toml's second prediction), RMS 0.079 against
0.083 for the uniform 0.2. The DEM's flat silo empties by funnel flow over
a dead zone, and drains its fines-rich core first; Nedderman & Tuzun's
kinematic field has no dead zone and moves the whole charge, so the model
misses that (README.md, "Continuum model"). A bound there would assert
what the model cannot do.

usage: study001_continuum_check.py <demix> <repo root> <scratch dir>"""
import csv
import json
import math
import os
import subprocess

from checks import entry, mean, report


def quarter_difference(rows, column):
    v = [float(r[column]) for r in rows]
    n = len(v) // 4 or 1
    return mean(v[:n]) - mean(v[-n:])


def main(demix, root, out):
    silo = os.path.join(root, "examples", "study001_silo")
    subprocess.run([demix, "fit", os.path.join(silo, "fit_silo.toml"), "--out", out, "--threads", "1"], check=True)
    with open(os.path.join(out, "fit.json")) as f:
        j = json.load(f)
    with open(os.path.join(out, "points.csv"), newline="") as f:
        points = list(csv.DictReader(f))
    fit_pts = [p for p in points if p["set"] == "fit"]
    pred_pts = [p for p in points if p["set"] == "no_belt"]
    pred = next(p for p in j["predictions"] if p["name"] == "no_belt")
    flat = next(p for p in j["predictions"] if p["name"] == "flat")
    flat_pts = [p for p in points if p["set"] == "flat"]
    flat_uniform = math.sqrt(mean([(float(p["data"]) - 0.2) ** 2 for p in flat_pts]))
    baseline = math.sqrt(mean([(float(p["data"]) - 0.2) ** 2 for p in fit_pts]))
    dq_dem, dq_model = quarter_difference(pred_pts, "data"), quarter_difference(pred_pts, "model")
    checks = [
        (j["converged"], "the fit converged"),
        (j["goodness"]["rms"] <= 0.025,
         f"fit: RMS residual {j['goodness']['rms']:.4f} over the ten tenths <= 0.025 (uniform 0.2: {baseline:.3f})"),
        (pred["rms"] <= 0.03, f"prediction without the belt: RMS difference {pred['rms']:.4f} <= 0.03"),
        (abs(dq_model - dq_dem) <= 0.05,
         f"prediction without the belt: first minus last quarter {dq_model:.3f} against the DEM's {dq_dem:.3f} (within 0.05)"),
    ]
    for run in ("fit", "predict_no_belt"):
        with open(os.path.join(out, run, "summary.json")) as f:
            s = json.load(f)
        balance = max(abs(b) for b in s["volume_balance_relative"])
        checks.append((balance <= 1e-12, f"{run}: species volumes conserved to {balance:.1e} (<= 1e-12)"))
        checks.append((s["smallest_partial_fraction"] >= 0 and s["largest_fraction"] <= 1 + 1e-12,
                       f"{run}: fractions within [0, 1] (smallest partial {s['smallest_partial_fraction']:.2e}, "
                       f"largest share {s['largest_fraction']:.6f})"))
    for p in j["parameters"]:
        print(f"  {p['label']} = {p['value']:.4g} +- {p['standard_error']:.2g} {p['unit']}")
    print(f"  {j['solves']} solves in {j['fit_wall_seconds']:.2f} s")
    print(f"  not asserted: flat-bottomed silo predicted with RMS {flat['rms']:.3f} (uniform 0.2: {flat_uniform:.3f})")
    return report("study001_continuum", checks)


if __name__ == "__main__":
    entry(main, __doc__)
