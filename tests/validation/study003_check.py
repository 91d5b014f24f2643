#!/usr/bin/env python3
"""Validation run of study 003 (examples/study003_hopper_chute_heap/quick.toml):
10 kg of pellets and sinter, mixed 50/50 by mass in the hopper, run through
the hopper, down the chute and into the bin, where they form a heap. The
paper (Fig. 14, and its conclusions) finds the segregation in the heap
"significantly higher" in the radial direction than in the vertical and
circumferential ones, and a mixed charge hardly segregated after the hopper
and the chute. Asserted on the quick run, with margins a broken engine would
miss (observed values from the runs of the README, one thread; seed 3 is the
file's, seeds 4 and 5 were run to see the spread):
  - heap, pellet mass fraction, grids centred on the heap's apex: the radial
    RSD (mean over 30, 50, 80 mm annuli; observed 0.26, 0.30, 0.34, mean
    0.30; seeds 4, 5: means 0.19, 0.23) is at least 1.3 times the vertical
    RSD (mean over 15, 20, 30 mm slices; observed 0.15, 0.08, 0.16, mean
    0.13; seeds 4, 5: 0.095, 0.14), observed ratios 2.3, 2.0, 1.7; and it
    exceeds the circumferential RSD (mean over 30, 45, 90 degree sectors;
    observed 0.16 for all three seeds), observed ratios 1.9, 1.25, 1.5. The
    circumferential RSD about the apex is raised by the pellet-rich core
    lying 6 cm upstream of it, hence the smaller margin. One heap is one
    realisation of a chaotic flow, and this ordering is the one check whose
    margin a realisation can undo: when the pair loop's order of additions
    changed in the last bits (commit 27769ef), seed 3 gave radial 0.150
    against circumferential 0.161, while seeds 4 and 5 gave 0.217 against
    0.162 and 0.239 against 0.158. The paper's finding is about the heap a
    charge forms, not one realisation, so this check takes the means over
    the heaps of seeds 3, 4 and 5 (run side by side);
  - the radial RSD is at least 0.12 at every annulus width (observed 0.26,
    seeds 4, 5: 0.18, 0.21): a random mixture gives about 0.04 with the 530
    to 1340 particles per annulus (sd of the fraction sqrt(p (1 - p) / n) =
    0.014 to 0.022 about p = 0.5), so the heap is segregated, not merely
    noisy;
  - KPI 1 (mean SI right after the hopper) and KPI 2 (at the chute's end),
    each over at least 10 samples of 0.2 s, lie between 0.02 and 0.2
    (observed 0.094 over 19 and 0.087 over 20; seeds 4, 5: 0.108, 0.078 and
    0.094, 0.088): a mixed charge leaves the hopper and the chute mixed up
    to sampling noise (about 170 particles in the hopper's sampling region,
    whose noise alone gives SI of about 0.07), while a probe that saw
    nothing, or a stream that separates, would leave the band;
  - the hopper empties at 1.5 to 4.5 kg/s between 10 % and 90 % of the
    charge discharged (Beverloo's range for a 0.1 m outlet and 10 to 16 mm
    spheres of bulk density about 1100 kg/m3; observed 2.76 kg/s for all three seeds);
  - the whole charge has reached the bin (at least 99.5 % of the inserted
    mass passed its rim; observed all of it), the heap is at rest (kinetic
    energy below 0.05 J, 0.1 m/s rms for 10 kg; observed 0.003 J), the run
    ends ok with no particle lost;
  - sinter's shape (the paper's section 4.3.1, Fig. 18): the stored result
    of `make study003-shape` (shape_effect.csv and .json beside quick.toml:
    the mixed quick case with sinter as three-sphere clumps and as spheres,
    seeds 3 to 7) gives Cohen's d of the heap's radial RSD (KPI 3) between
    clumps and spheres of at least 0.8 in size, with the clumps' heap less
    radially segregated (d < 0; observed SHAPE_D3). The stored sphere rows
    of seeds 3, 4 and 5 must equal this check's own runs of those seeds
    (to the 6 digits stored), so a stored result the current code no longer
    gives fails here and must be made again. The paper's d (0.48 for KPI 1,
    0.87 for KPI 3) is taken over its 37 screening runs, whose spread holds
    the parameters' variation; here the parameters are fixed and the spread
    is that of the fillings alone, so the d here are larger and only their
    sizes against 0.8 compare; KPI 1's d (observed SHAPE_D1) is reported, not
    asserted (examples/study003_hopper_chute_heap/README.md, "Sinter as
    clumps").

usage: study003_check.py <demix> <repo root> <scratch dir>"""
import csv
import json
import os
import subprocess
import sys

from checks import entry, mean as average, report, run_demix

# The KPIs as the stored shape effect defines them (examples/study003_hopper_chute_heap/shape_effect.py).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples",
                                "study003_hopper_chute_heap"))
from shape_effect import kpis as live_kpis  # noqa: E402


def last_rows(path):
    """The rows of the last sample of a `mixing` probe, by bin size."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    t_last = rows[-1]["time_s"]
    return {float(r["bin_size"]): r for r in rows if r["time_s"] == t_last}, float(t_last)


def heap_grids(out):
    """The heap's RSD per bin size at the last sample, per grid, and the times."""
    grids, t_heap = {}, {}
    for g in ("radial", "vertical", "circumferential"):
        rows, t_heap[g] = last_rows(os.path.join(out, "probes", f"heap_{g}.csv"))
        grids[g] = [float(r["rsd"]) for r in rows.values()]
    return grids, t_heap


def shape_checks(root, runs):
    """Sinter's shape: the stored result of make study003-shape, against this check's own sphere runs."""
    folder = os.path.join(root, "examples", "study003_hopper_chute_heap")
    try:
        with open(os.path.join(folder, "shape_effect.json")) as f:
            stored = json.load(f)
        with open(os.path.join(folder, "shape_effect.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        return [(False, f"the stored shape effect: {e} (make study003-shape makes it)")]
    checks = []
    for seed, out in runs:
        row = next((r for r in rows if r["shape"] == "spheres" and int(r["seed"]) == seed), None)
        live = live_kpis(out)
        same = row is not None and all(abs(float(row[k]) - live[k]) <= 1e-5 * abs(live[k]) for k in live)
        checks.append((same, f"stored sphere row of seed {seed} equals this run "
                             f"(KPI 3 stored {row['kpi3_rsd_radial'] if row else 'none'}, live {live['kpi3_rsd_radial']:.6g}); "
                             "if not, the physics changed: make study003-shape"))
    k3, k1 = stored["kpis"]["kpi3_rsd_radial"], stored["kpis"]["kpi1_si_hopper"]
    n = {sh: sum(1 for r in rows if r["shape"] == sh) for sh in ("clumps", "spheres")}
    checks.append((min(n.values()) >= 3, f"the shape effect over {n['clumps']} clump and {n['spheres']} sphere fillings (>= 3 each)"))
    checks.append((k3["cohen_d"] <= -0.8,
                   f"heap radial RSD, clumps {k3['clumps_mean']:.3f} +- {k3['clumps_sd']:.3f} against spheres "
                   f"{k3['spheres_mean']:.3f} +- {k3['spheres_sd']:.3f}: Cohen's d {k3['cohen_d']:+.2f} <= -0.8 (large)"))
    print(f"study003: KPI 1 (SI after the hopper), clumps {k1['clumps_mean']:.3f} +- {k1['clumps_sd']:.3f} against spheres "
          f"{k1['spheres_mean']:.3f} +- {k1['spheres_sd']:.3f}: Cohen's d {k1['cohen_d']:+.2f} (reported, not asserted)")
    return checks


def main(demix, root, out):
    scenario = os.path.join(root, "examples", "study003_hopper_chute_heap", "quick.toml")
    # The other two seeds, side by side with the file's own (seed 3).
    with open(scenario) as f:
        text = f.read()
    assert "\nseed = 3\n" in text, "quick.toml's seed line changed; update this check"
    others = []
    for seed in (4, 5):
        path = out + f"_seed{seed}.toml"
        with open(path, "w") as f:
            f.write(text.replace("\nseed = 3\n", f"\nseed = {seed}\n"))
        others.append((seed, out + f"_seed{seed}", subprocess.Popen(
            [demix, "run", path, "--out", out + f"_seed{seed}", "--quiet", "--threads", "1", "--overwrite"])))
    summary = run_demix(demix, scenario, out)
    for seed, _, proc in others:
        if proc.wait() != 0:
            raise SystemExit(f"study003: the run of seed {seed} failed")
    probes = os.path.join(out, "probes")
    grids, t_heap = heap_grids(out)
    mean = {g: average(v) for g, v in grids.items()}
    seeds = [(3, mean)] + [(seed, {g: average(v) for g, v in heap_grids(o)[0].items()}) for seed, o, _ in others]
    over = {g: average([m[g] for _, m in seeds]) for g in ("radial", "circumferential")}
    per_seed = "; ".join(f"seed {s}: {m['radial']:.3f} against {m['circumferential']:.3f}" for s, m in seeds)
    with open(os.path.join(probes, "si_hopper.json")) as f:
        kpi1 = json.load(f)
    with open(os.path.join(probes, "si_chute.json")) as f:
        kpi2 = json.load(f)
    with open(os.path.join(probes, "hopper_outflow.csv"), newline="") as f:
        hopper = [(float(r["time_s"]), float(r["discharged_mass_kg"])) for r in csv.DictReader(f)]
    with open(os.path.join(probes, "bin_inflow.csv"), newline="") as f:
        into_bin = [float(r["discharged_mass_kg"]) for r in csv.DictReader(f)]
    with open(os.path.join(out, "timeseries.csv"), newline="") as f:
        last = list(csv.DictReader(f))[-1]
    charge = hopper[-1][1]
    t10 = next(t for t, m in hopper if m >= 0.1 * charge)
    t90 = next(t for t, m in hopper if m >= 0.9 * charge)
    rate = 0.8 * charge / (t90 - t10) if t90 > t10 else float("inf")
    end_time = summary["totals"]["sim_time"]
    fmt = lambda v: ", ".join(f"{x:.3f}" for x in v)
    checks = [
        (all(abs(t - end_time) < 1e-6 for t in t_heap.values()), f"heap grids sampled at the end ({t_heap['radial']:.2f} s of {end_time:.2f} s)"),
        (mean["radial"] >= 1.3 * mean["vertical"],
         f"radial RSD {fmt(grids['radial'])} (mean {mean['radial']:.3f}) >= 1.3 x vertical RSD {fmt(grids['vertical'])} (mean {mean['vertical']:.3f})"),
        (over["radial"] > over["circumferential"],
         f"radial RSD {over['radial']:.3f} > circumferential RSD {over['circumferential']:.3f}, means over seeds 3, 4, 5 ({per_seed})"),
        (min(grids["radial"]) >= 0.12, f"radial RSD {min(grids['radial']):.3f} >= 0.12 at every annulus width (random mixture: about 0.04)"),
        (kpi1["samples"] >= 10 and 0.02 <= kpi1["mean_SI"] <= 0.2,
         f"KPI 1 (SI after the hopper) {kpi1['mean_SI']:.3f} over {kpi1['samples']} samples in [0.02, 0.2]"),
        (kpi2["samples"] >= 10 and 0.02 <= kpi2["mean_SI"] <= 0.2,
         f"KPI 2 (SI after the chute) {kpi2['mean_SI']:.3f} over {kpi2['samples']} samples in [0.02, 0.2]"),
        (1.5 <= rate <= 4.5, f"hopper discharge rate {rate:.2f} kg/s (10 % to 90 % of {charge:.2f} kg) in [1.5, 4.5] kg/s"),
        (charge > 9.9 and into_bin[-1] >= 0.995 * charge, f"mass into the bin {into_bin[-1]:.3f} kg of {charge:.3f} kg charged"),
        (float(last["kinetic_energy_J"]) < 0.05, f"heap at rest: kinetic energy {float(last['kinetic_energy_J']):.4f} J < 0.05 J"),
        (summary["status"] == "ok", f"run status {summary['status']}"),
        (summary.get("lost_particles", 0) == 0, f"lost particles: {summary.get('lost_particles')}"),
    ]
    checks += shape_checks(root, [(3, out)] + [(seed, o) for seed, o, _ in others])
    return report("study003", checks)


if __name__ == "__main__":
    entry(main, __doc__)
