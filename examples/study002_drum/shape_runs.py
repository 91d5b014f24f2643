#!/usr/bin/env python3
"""Study 002's shape segregation (its Figs. 6 and 7): the quick shape variants
(spheres with superquadrics of n = 4.55, 10.05 and 2.5 in the drum) run, and
what they show reduced to a few numbers per run:

  - D_sr of spheres against blocky particles about the drum axis
    (2 (r_sphere - r_blocky) / (r_sphere + r_blocky) of their mean distances),
    at the start of the rotation and over the last three revolutions;
  - the annuli (2 mm, the paper's) averaged over the last three revolutions:
    the blocky particles' share of the particle volume in the middle third of
    the bed's radial span (the kernel the bed turns about, where a drum's
    core gathers) and in the outer thirds (the corona, along the wall and the
    free surface);
  - the normalised radial area of the blocky core (its first sample and the
    mean of the last three revolutions, the final 0.5 s left out);
  - the flowing layer (the paper's Fig. 7): the share of samples in which the
    spheres are faster, their mean speed difference and its spread.

Writes shape_segregation.csv (a row per run), shape_segregation.json (the same
with the commit and the cost of each run) and shape_annuli.png (the blocky
share per annulus) in this folder; tests/validation/study002_shape_check.py
asserts the shape effect on them. Rerun when the physics changes:

    make study002-shape     (about 12 minutes on 2 cores; shape_segregation.json gives each run's cost)

--keep reuses the runs of WORK_DIR that finished ("ok"), so the runs can be
made apart and reduced together.

usage: shape_runs.py DEMIX WORK_DIR [--jobs N] [--only NAME ...] [--keep]"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
RUNS = {"n4.55": ("quick_shape_n4.55.toml", 4.55), "n10.05": ("quick_shape_n10.05.toml", 10.05),
        "n2.5": ("quick_shape_n2.5.toml", 2.5),
        "n10.05_equal_volume": ("quick_shape_n10.05_equal_volume.toml", 10.05)}
REV = 3.0  # s per revolution at 20 rpm
DRUM_R = 0.05


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run(demix, name, work, keep):
    scenario = os.path.join(HERE, RUNS[name][0])
    out = os.path.join(work, name)
    done = os.path.join(out, "summary.json")
    if keep and os.path.exists(done):
        with open(done) as f:
            s = json.load(f)
        if s["status"] == "ok":
            return s["totals"]["wall_seconds"]
    t0 = time.time()
    r = subprocess.run([demix, "run", scenario, "--out", out, "--threads", "1", "--quiet", "--overwrite"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{name}: demix failed: {r.stderr[-2000:]}")
    return time.time() - t0


def reduce(name, out, seconds):
    probes = os.path.join(out, "probes")
    radial = rows(os.path.join(probes, "radial.csv"))
    t = [float(r["time_s"]) for r in radial]
    dsr = [float(r["D_sr"]) for r in radial]
    t_end = t[-1]
    window = min(3 * REV, 0.5 * (t_end - t[0]))
    d_start = statistics.mean(d for d, tt in zip(dsr, t) if tt <= t[0] + 0.3)
    d_end = statistics.mean(d for d, tt in zip(dsr, t) if tt >= t_end - window)
    # Each probe's own clock (the annuli count from the stage's start).
    annuli = rows(os.path.join(probes, "annuli.csv"))
    a_end = max(float(r["time_s"]) for r in annuli)
    late_times = sorted({r["time_s"] for r in annuli if float(r["time_s"]) >= a_end - window - 1e-9})
    by_ring = {}
    for r in annuli:
        if r["time_s"] in late_times and float(r["volume_share_sphere"]) + float(r["volume_share_blocky"]) > 0:
            by_ring.setdefault(float(r["r_inner_m"]), []).append(float(r["volume_share_blocky"]))
    # The rings the bed holds in every late profile: from its inner edge
    # (the free surface's middle, near the axis) to the wall. The bed turns
    # about a kernel at mid-depth, where a drum's core gathers (the small or
    # dense species); its corona lies along the wall and the free surface. So
    # the middle third of the bed's radial span stands for the kernel, the
    # outer thirds for the corona.
    profile = [(r, statistics.mean(v)) for r, v in sorted(by_ring.items()) if len(v) == len(late_times)]
    inner_edge = profile[0][0]
    third = (DRUM_R - inner_edge) / 3
    core = statistics.mean(s for r, s in profile if inner_edge + third <= r < inner_edge + 2 * third)
    corona = statistics.mean(s for r, s in profile if not inner_edge + third <= r < inner_edge + 2 * third)
    mid = inner_edge + third
    area = [(float(r["time_s"]), float(r["normalised_radial_area"])) for r in rows(os.path.join(probes, "core.csv"))]
    c_end = area[-1][0]
    late_area = [a for tt, a in area if c_end - window <= tt <= c_end - 0.5]
    with open(os.path.join(probes, "layer.json")) as f:
        layer = json.load(f)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return {"run": name, "n": RUNS[name][1], "shape_ratio": RUNS[name][1] / 2,
            "revolutions": round((t_end - t[0]) / REV + 0.1 / REV, 2),
            "dsr_start": d_start, "dsr_end": d_end,
            "blocky_share_core": core, "blocky_share_corona": corona, "kernel_from_m": mid, "kernel_to_m": mid + third,
            "radial_area_start": area[0][1], "radial_area_end": statistics.mean(late_area),
            "spheres_faster_share": layer["share_first_faster"],
            "speed_difference_m_s": layer["mean_difference_m_s"], "speed_spread_m_s": layer["spread_m_s"],
            "status": summary["status"], "lost_particles": summary.get("lost_particles", 0),
            "particles": summary.get("particles", 0), "wall_seconds": seconds,
            "profile": profile}


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in results:
        xs = [(ring + 0.001) / DRUM_R for ring, _ in r["profile"]]
        label = f"spheres with n = {r['n']}, " + ("equal volume" if "equal_volume" in r["run"] else "equal half-axis")
        ax.plot(xs, [s for _, s in r["profile"]], marker="o", label=f"{label}, {r['revolutions']:g} revolutions")
    ax.axhline(0.5, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("annulus centre / drum radius")
    ax.set_ylabel("blocky share of the particle volume")
    ax.set_title("study 002, quick shape variants: the late annuli")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("demix")
    ap.add_argument("work")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", nargs="*", default=list(RUNS))
    ap.add_argument("--keep", action="store_true", help="reuse the runs of WORK_DIR that finished")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    with ThreadPoolExecutor(a.jobs) as pool:
        seconds = dict(zip(a.only, pool.map(lambda n: run(a.demix, n, a.work, a.keep), a.only)))
    results = [reduce(n, os.path.join(a.work, n), seconds[n]) for n in a.only]
    commit = subprocess.run(["git", "-C", HERE, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    keys = [k for k in results[0] if k != "profile"]
    with open(os.path.join(HERE, "shape_segregation.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in results:
            w.writerow(r)
    with open(os.path.join(HERE, "shape_segregation.json"), "w") as f:
        json.dump({"commit": commit, "runs": results}, f, indent=2)
    plot([r for r in results if r["n"] in (4.55, 10.05)], os.path.join(HERE, "shape_annuli.png"))
    for r in results:
        print(f"{r['run']:7} D_sr {r['dsr_start']:+.3f} -> {r['dsr_end']:+.3f}  blocky kernel {r['blocky_share_core']:.2f} "
              f"corona {r['blocky_share_corona']:.2f}  area {r['radial_area_start']:.3f} -> {r['radial_area_end']:.3f}  "
              f"spheres faster {r['spheres_faster_share']:.0%} by {1000 * r['speed_difference_m_s']:.1f} "
              f"+- {1000 * r['speed_spread_m_s']:.1f} mm/s  ({r['wall_seconds'] / 60:.0f} min)")


if __name__ == "__main__":
    main()
