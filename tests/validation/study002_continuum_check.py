#!/usr/bin/env python3
"""Validation of study 002's continuum model (examples/study002_drum/README.md,
"Continuum model"): fit Fan et al.'s shear-driven segregation, carried by
the DEM's coarse-grained mean flow, to the DEM's annuli averaged over the
last revolution (examples/study002_drum/dem/, from the DEM runs of
quick_size2.toml and upscaled_ternary.toml), as the paper's Fig. 5 does
with Gray & Ancey's model. The DEM results are reused (the runs take 8 and
43 minutes here); the check runs the two fits. Asserted:
  binary (3 and 6 mm, fit_size2.toml, one parameter S):
  - the fit converges, with RMS residual <= 0.06 and R^2 >= 0.9 on the 17
    annuli from 12 to 46 mm (observed 0.047 and 0.95; a model without
    segregation, the mixed 0.5 everywhere, leaves RMS 0.21);
  - S is determined: its standard error is below a third of it
    (observed 0.83 +- 0.12 mm);
  - in the core, 20 to 36 mm from the axis, the model's share of 3 mm
    spheres is within 0.05 of the DEM's (observed 0.73 against 0.75);
  ternary (2, 4 and 6 mm, fit_ternary.toml, three pair coefficients):
  - the fit converges with RMS <= 0.09 over the 48 points (observed 0.071);
  - in the core (24 to 34 mm) the shares are ordered 2 > 4 > 6 mm in both
    the DEM and the model, and each model share is within 0.06 of the DEM's;
  both: each species' volume is conserved to 1e-12 and the projected DEM
  flow keeps a divergence below 1e-10 of its largest face flux.

usage: study002_continuum_check.py <demix> <repo root> <scratch dir>"""
import csv
import json
import math
import os
import subprocess

from checks import entry, mean, report


def fit(demix, fit_file, out):
    subprocess.run([demix, "fit", fit_file, "--out", out, "--threads", "1"], check=True)
    with open(os.path.join(out, "fit.json")) as f:
        j = json.load(f)
    with open(os.path.join(out, "points.csv"), newline="") as f:
        points = [r for r in csv.DictReader(f) if r["set"] == "fit"]
    with open(os.path.join(out, "fit", "summary.json")) as f:
        summary = json.load(f)
    return j, points, summary


def core(points, species, lo, hi, column):
    return mean([float(p[column]) for p in points if p["species"] == species and lo <= float(p["x"]) <= hi])


def common(name, summary):
    balance = max(abs(b) for b in summary["volume_balance_relative"])
    return [
        (balance <= 1e-12, f"{name}: species volumes conserved to {balance:.1e} (<= 1e-12)"),
        (summary["flow_divergence_left"] <= 1e-10,
         f"{name}: projected DEM flow's divergence {summary['flow_divergence_left']:.1e} of its largest flux (<= 1e-10)"),
    ]


def main(demix, root, out):
    drum = os.path.join(root, "examples", "study002_drum")
    j, pts, summary = fit(demix, os.path.join(drum, "fit_size2.toml"), os.path.join(out, "size2"))
    g = j["goodness"]
    s = j["parameters"][0]
    baseline = math.sqrt(mean([(float(p["data"]) - 0.5) ** 2 for p in pts]))
    dem_core, model_core = core(pts, "small", 0.020, 0.036, "data"), core(pts, "small", 0.020, 0.036, "model")
    checks = [
        (j["converged"], "binary: the fit converged"),
        (g["rms"] <= 0.06, f"binary: RMS residual {g['rms']:.3f} <= 0.06 (mixed bed: {baseline:.3f})"),
        (g["r_squared"] >= 0.9, f"binary: R^2 {g['r_squared']:.3f} >= 0.9"),
        (s["standard_error"] < s["value"] / 3,
         f"binary: S = {1e3 * s['value']:.3f} +- {1e3 * s['standard_error']:.3f} mm, error below a third"),
        (abs(model_core - dem_core) <= 0.05,
         f"binary: 3 mm share at 20-36 mm, model {model_core:.3f} against DEM {dem_core:.3f} (within 0.05)"),
    ] + common("binary", summary)
    j, pts, summary = fit(demix, os.path.join(drum, "fit_ternary.toml"), os.path.join(out, "ternary"))
    g = j["goodness"]
    shares = {w: [core(pts, sp, 0.024, 0.034, w) for sp in ("d2", "d4", "d6")] for w in ("data", "model")}
    checks += [
        (j["converged"], "ternary: the fit converged"),
        (g["rms"] <= 0.09, f"ternary: RMS residual {g['rms']:.3f} <= 0.09 over {g['points']} points"),
    ]
    for w, v in shares.items():
        checks.append((v[0] > v[1] > v[2], f"ternary: {'DEM' if w == 'data' else 'model'} core (24-34 mm) shares "
                       f"2 mm {v[0]:.3f} > 4 mm {v[1]:.3f} > 6 mm {v[2]:.3f}"))
    for k, sp in enumerate(("2 mm", "4 mm", "6 mm")):
        d = abs(shares["model"][k] - shares["data"][k])
        checks.append((d <= 0.06, f"ternary: {sp} core share, model within {d:.3f} of the DEM (<= 0.06)"))
    checks += common("ternary", summary)
    return report("study002_continuum", checks)


if __name__ == "__main__":
    entry(main, __doc__)
