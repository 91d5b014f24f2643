#!/usr/bin/env python3
"""The effect of sinter's shape (study 003, section 4.3.1 and Fig. 18): the
mixed quick case run with sinter as three-sphere clumps (quick_clumps.toml)
and as volume-equivalent spheres (quick.toml), for several random fillings
(seeds), and Cohen's d between the two sets for each KPI, by
`demix compare cohen` (d = (mean clumps - mean spheres) / s, with s the
pooled standard deviation sqrt((s1^2 + s2^2) / 2), the paper's eqs. 7 and 8).

Writes shape_effect.csv (a row per shape and seed: KPI 1, SI after the
hopper; KPI 2, after the chute; KPI 3, the heap's radial RSD, mean over the
30, 50 and 80 mm annuli; the vertical RSD; the hopper's discharge rate) and
shape_effect.json (the means, spreads and d of each KPI, and the commit the
runs were made with) in this folder; tests/validation/study003_check.py
asserts the shape effect on them. Rerun it when the physics changes:

    make study003-shape            (about 40 minutes on 2 cores)
    python3 examples/study003_hopper_chute_heap/shape_effect.py build/demix out/shape_effect --seeds 3 4 5 6 7

--keep reuses a run of WORK_DIR that finished ("ok") from the same scenario
text, so more seeds can be added to an earlier set.

usage: shape_effect.py DEMIX WORK_DIR [--seeds S ...] [--jobs N] [--keep]"""
import argparse
import csv
import json
import os
import re
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
KPIS = ("kpi1_si_hopper", "kpi2_si_chute", "kpi3_rsd_radial", "rsd_vertical", "discharge_rate_kg_s")


def last_rsd(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    t = rows[-1]["time_s"]
    return statistics.mean(float(r["rsd"]) for r in rows if r["time_s"] == t)


def kpis(out):
    probes = os.path.join(out, "probes")
    with open(os.path.join(probes, "si_hopper.json")) as f:
        k1 = json.load(f)["mean_SI"]
    with open(os.path.join(probes, "si_chute.json")) as f:
        k2 = json.load(f)["mean_SI"]
    with open(os.path.join(probes, "hopper_outflow.csv"), newline="") as f:
        hopper = [(float(r["time_s"]), float(r["discharged_mass_kg"])) for r in csv.DictReader(f)]
    charge = hopper[-1][1]
    t10 = next(t for t, m in hopper if m >= 0.1 * charge)
    t90 = next(t for t, m in hopper if m >= 0.9 * charge)
    return {"kpi1_si_hopper": k1, "kpi2_si_chute": k2,
            "kpi3_rsd_radial": last_rsd(os.path.join(probes, "heap_radial.csv")),
            "rsd_vertical": last_rsd(os.path.join(probes, "heap_vertical.csv")),
            "discharge_rate_kg_s": 0.8 * charge / (t90 - t10)}


def finished(out, path, text):
    """A run in out that ended "ok" from exactly this scenario text."""
    try:
        with open(path) as f:
            same = f.read() == text
        with open(os.path.join(out, "summary.json")) as f:
            return same and json.load(f).get("status") == "ok"
    except (OSError, ValueError):
        return False


def one_run(demix, work, shape, seed, keep=False):
    src = os.path.join(HERE, "quick_clumps.toml" if shape == "clumps" else "quick.toml")
    text = open(src).read()
    assert "\nseed = 3\n" in text, f"{src}: the seed line changed; update shape_effect.py"
    path = os.path.join(work, f"{shape}_seed{seed}.toml")
    text = text.replace("\nseed = 3\n", f"\nseed = {seed}\n")
    out = os.path.join(work, f"{shape}_seed{seed}")
    if keep and finished(out, path, text):
        return shape, seed, kpis(out)
    with open(path, "w") as f:
        f.write(text)
    r = subprocess.run([demix, "run", path, "--out", out, "--quiet", "--threads", "1", "--overwrite"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{shape} seed {seed} failed: {r.stderr}")
    return shape, seed, kpis(out)


def cohen(demix, a, b):
    r = subprocess.run([demix, "compare", "cohen", "--a", *map(str, a), "--b", *map(str, b)], capture_output=True, text=True)
    m = re.search(r"d = (-?[0-9.]+(?:e-?[0-9]+)?)", r.stdout)
    if r.returncode != 0 or not m:
        sys.exit(f"demix compare cohen failed: {r.stdout}{r.stderr}")
    return float(m.group(1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("demix")
    ap.add_argument("work")
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4, 5, 6, 7])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    jobs = [(shape, seed) for seed in a.seeds for shape in ("clumps", "spheres")]
    with ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(lambda j: one_run(a.demix, a.work, *j, keep=a.keep), jobs))
    with open(os.path.join(HERE, "shape_effect.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["shape", "seed", *KPIS])
        for shape, seed, k in sorted(results):
            w.writerow([shape, seed, *(f"{k[c]:.6g}" for c in KPIS)])
    commit = subprocess.run(["git", "-C", HERE, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    summary = {"commit": commit, "seeds": a.seeds, "kpis": {}}
    for c in KPIS:
        cl = [k[c] for s, _, k in results if s == "clumps"]
        sp = [k[c] for s, _, k in results if s == "spheres"]
        d = cohen(a.demix, cl, sp)
        summary["kpis"][c] = {"clumps_mean": statistics.mean(cl), "clumps_sd": statistics.stdev(cl),
                              "spheres_mean": statistics.mean(sp), "spheres_sd": statistics.stdev(sp), "cohen_d": d}
        print(f"{c:22} clumps {statistics.mean(cl):.4f} +- {statistics.stdev(cl):.4f}   spheres "
              f"{statistics.mean(sp):.4f} +- {statistics.stdev(sp):.4f}   d = {d:+.2f}")
    with open(os.path.join(HERE, "shape_effect.json"), "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
