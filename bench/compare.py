#!/usr/bin/env python3
"""Run the dense-bed benchmark in demix, LIGGGHTS and LAMMPS one after another on
this machine and print, per code and stage, particle-steps per second, the
ratio to LIGGGHTS on one core, and peak memory per particle; then the settled
bed height and the final translational kinetic energy of each code, to show
they simulate the same thing.

With --rounds N every code runs N times, the codes taking turns (demix 1
thread, demix 2 threads, LIGGGHTS, LAMMPS, then again), and the table shows
each code's median with the lowest and highest rate of its rounds, and
demix's ratio to LIGGGHTS round by round: this machine's speed drifts within
minutes, and turns spread the drift over all codes alike.

usage: compare.py DEMIX_BINARY SHARED_BENCH_DIR WORK_DIR [--quick] [--threads 1,2] [--rounds N]"""
import argparse
import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

N = 20000


def run_timed(cmd, cwd, log):
    """Run cmd under /usr/bin/time -v; return (wall seconds, peak RSS bytes)."""
    t0 = time.time()
    with open(log, "w") as out:
        p = subprocess.run(["/usr/bin/time", "-v"] + cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT)
    wall = time.time() - t0
    text = open(log).read()
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed (exit {p.returncode}); see {log}")
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    return wall, int(m.group(1)) * 1024 if m else 0


def bed_height(zr):
    """99th percentile of particle tops z + r: the bed surface without the odd
    particle that bounced off."""
    zr = sorted(zr)
    return zr[int(0.99 * (len(zr) - 1))]


def run_demix(demix, bench, work, settle, steps, threads):
    d = os.path.join(work, f"demix_t{threads}")
    os.makedirs(d, exist_ok=True)
    src = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "dense_bed.toml")).read()
    src = src.replace('"../../shared/bench/bed.csv"', json.dumps(os.path.join(bench, "bed.csv")))
    src = src.replace("steps = 40000", f"steps = {settle}").replace("steps = 10000", f"steps = {steps}")
    scen = os.path.join(d, "dense_bed.toml")
    open(scen, "w").write(src)
    _, rss = run_timed([demix, "run", scen, "--out", os.path.join(d, "out"), "--quiet", "--threads", str(threads)],
                       d, os.path.join(d, "log.txt"))
    summary = json.load(open(os.path.join(d, "out", "summary.json")))
    rates = {s["name"]: s["particle_steps_per_second"] for s in summary["stages"]}
    zr, ke = [], 0.0
    with open(os.path.join(d, "out", "final_state.csv")) as f:
        for r in csv.DictReader(f):
            rad, rho = float(r["radius"]), float(r["density"])
            m = rho * 4 / 3 * 3.141592653589793 * rad ** 3
            ke += 0.5 * m * (float(r["vx"]) ** 2 + float(r["vy"]) ** 2 + float(r["vz"]) ** 2)
            zr.append(float(r["z"]) + rad)
    return {"settle": rates["settle"], "dense": rates["dense"], "rss": rss, "height": bed_height(zr), "ke": ke}


def run_peer(name, exe, infile, bench, work, settle, steps):
    d = os.path.join(work, name)
    os.makedirs(d, exist_ok=True)
    # The peers' input files, plus a dump of the final state for the bed height.
    text = open(os.path.join(bench, infile)).read()
    text += "\nwrite_dump all custom final.dump id type radius x y z\n"
    inp = os.path.join(d, infile)
    open(inp, "w").write(text)
    log = os.path.join(d, "log.txt")
    _, rss = run_timed([exe, "-var", "DATA", os.path.join(bench, "bed.data"), "-var", "SETTLE", str(settle),
                        "-var", "STEPS", str(steps), "-in", inp, "-log", "none"], d, log)
    out = open(log).read()
    loops = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+) on", out)]
    if len(loops) < 2:
        sys.exit(f"{name}: could not find two 'Loop time' lines in {log}")
    kes = re.findall(r"^\s*\d+\s+\d+\s+([0-9.eE+-]+)\s*$", out, re.M)
    zr = []
    dump = os.path.join(d, "final.dump")
    if os.path.exists(dump):
        lines = open(dump).read().splitlines()
        start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
        cols = lines[start - 1].split()[2:]
        for l in lines[start:]:
            v = dict(zip(cols, l.split()))
            zr.append(float(v["z"]) + float(v["radius"]))
    return {"settle": N * settle / loops[0], "dense": N * steps / loops[1], "rss": rss,
            "height": bed_height(zr) if zr else float("nan"), "ke": float(kes[-1]) if kes else float("nan")}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("demix")
    ap.add_argument("bench")
    ap.add_argument("work")
    ap.add_argument("--quick", action="store_true", help="4000 + 1000 steps instead of 40000 + 10000")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--rounds", type=int, default=1, help="runs per code, taking turns; medians are shown")
    a = ap.parse_args()
    a.demix, a.bench, a.work = (os.path.abspath(x) for x in (a.demix, a.bench, a.work))
    settle, steps = (4000, 1000) if a.quick else (40000, 10000)
    os.makedirs(a.work, exist_ok=True)
    codes = [(f"demix ({t} thread{'s' if t > 1 else ''})", lambda t=t: run_demix(a.demix, a.bench, a.work, settle, steps, t))
             for t in [int(x) for x in a.threads.split(",")]]
    for name, exe, infile in [("LIGGGHTS 3.8 (1 core)", "liggghts", "liggghts_bed.in"),
                              ("LAMMPS (1 core)", "lmp", "lammps_bed.in")]:
        if not shutil.which(exe):
            print(f"{exe} not found: skipped (install the Debian package)")
            continue
        codes.append((name, lambda n=name, e=exe, f=infile: run_peer(n.split()[0].lower(), e, f, a.bench, a.work,
                                                                     settle, steps)))
    runs = {name: [] for name, _ in codes}
    started = time.time()
    for k in range(a.rounds):
        for name, run in codes:
            print(f"round {k + 1}/{a.rounds}: running {name} ...", flush=True)
            runs[name].append(run())
    minutes = (time.time() - started) / 60
    # Each code's median rate per stage; memory, bed height and energy are the
    # same in every round (deterministic runs), so the first round's are shown.
    results = [(name, {**r[0], "settle": statistics.median(x["settle"] for x in r),
                       "dense": statistics.median(x["dense"] for x in r),
                       "spread": {s: (min(x[s] for x in r), max(x[s] for x in r)) for s in ("settle", "dense")}})
               for name, r in runs.items()]
    ref = next((r for n, r in results if n.startswith("LIGGGHTS")), None)
    print()
    print(f"dense-bed benchmark, {N} particles, {settle} settle + {steps} dense steps, one sitting on this machine "
          f"({a.rounds} round{'s' if a.rounds > 1 else ''}, {minutes:.0f} min{', medians' if a.rounds > 1 else ''})")
    hdr = f"{'code':<24} {'settle p-steps/s':>17} {'x LIGGGHTS':>10} {'dense p-steps/s':>16} {'x LIGGGHTS':>10} " \
          f"{'peak B/particle':>15} {'bed height mm':>13} {'final KE J':>11}"
    print(hdr)
    print("-" * len(hdr))
    for name, r in results:
        rs = f"{r['settle'] / ref['settle']:.2f}" if ref else "-"
        rd = f"{r['dense'] / ref['dense']:.2f}" if ref else "-"
        print(f"{name:<24} {r['settle']:>17.3g} {rs:>10} {r['dense']:>16.3g} {rd:>10} {r['rss'] / N:>15.0f} "
              f"{1000 * r['height']:>13.2f} {r['ke']:>11.3g}")
    one = next((r for n, r in results if n == "demix (1 thread)"), None)
    two = next((r for n, r in results if n == "demix (2 threads)"), None)
    if one and two:
        print(f"\ndemix, 2 threads against 1, dense stage: {two['dense'] / one['dense']:.2f}x")
    if a.rounds > 1:
        print("\nlowest and highest rate of the rounds, particle-steps/s:")
        for name, r in results:
            (s0, s1), (d0, d1) = r["spread"]["settle"], r["spread"]["dense"]
            print(f"  {name:<24} settle {s0:.3g} to {s1:.3g}, dense {d0:.3g} to {d1:.3g}")
        # The codes of one round ran minutes apart, so a round's ratio is the
        # least touched by the machine's drift.
        peer = runs.get("LIGGGHTS 3.8 (1 core)")
        if peer:
            print("\neach round's ratio to LIGGGHTS's run of the same round, settle / dense:")
            for name, r in runs.items():
                if name.startswith("demix"):
                    pairs = ", ".join(f"{x['settle'] / y['settle']:.2f} / {x['dense'] / y['dense']:.2f}"
                                      for x, y in zip(r, peer))
                    print(f"  {name:<24} {pairs}")


if __name__ == "__main__":
    main()
