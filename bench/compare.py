#!/usr/bin/env python3
"""Run demix's benchmark cases in demix, LIGGGHTS and LAMMPS one after another
on this machine, in one sitting, and print for each case the particle-steps
per second of every code, demix's ratio to LIGGGHTS on one core, demix's
2-thread speedup, and what each code simulated, to show they simulate the
same thing (bench/README.md describes the cases).

Cases (--case NAME, repeatable; all by default):
  dense_bed          20,000 spheres settling into an analytic box, then the dense
                     bed (../shared/bench; also LAMMPS)
  vibrated_cylinder  study 004's bed in a meshed container vibrated at Gamma 3,
                     and the same bed in the analytic cylinder (demix only: the
                     mesh's cost)
  drum               a flowing bed of 30,000 spheres in a meshed drum with lifters
  silo               a meshed conical silo discharging 12,000 spheres
  pour               4 kg/s poured into a meshed hopper, a batch every step

The device cases start from a state demix makes once with the case's
fill.toml (kept in out/bench_states/, remade when fill.toml is newer), run the
same STL meshes in LIGGGHTS (written by `demix export-stl`) and convert the
state to a LIGGGHTS data file.

With --rounds N every code runs N times, the codes taking turns (each case's
demix 1 thread, demix 2 threads, LIGGGHTS, ..., then the next case, then
again), and the tables show each code's median; the rounds' own ratios follow:
this machine's speed drifts within minutes, and turns spread the drift over
all codes alike.

usage: compare.py DEMIX_BINARY SHARED_BENCH_DIR WORK_DIR [--case NAME] [--quick] [--threads 1,2] [--rounds N]"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
STATES = os.path.join(ROOT, "out", "bench_states")
N_DENSE = 20000


def run_timed(cmd, cwd, log, cpu=None):
    """Run cmd under /usr/bin/time -v; return (wall seconds, peak RSS bytes).
    With a list `cpu`, appends the process's CPU seconds (user + system) to it."""
    t0 = time.time()
    with open(log, "w") as out:
        p = subprocess.run(["/usr/bin/time", "-v"] + cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT)
    wall = time.time() - t0
    text = open(log).read()
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed (exit {p.returncode}); see {log}")
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    if cpu is not None:
        cpu.append(sum(float(x) for x in re.findall(r"(?:User|System) time \(seconds\): ([0-9.]+)", text)))
    return wall, int(m.group(1)) * 1024 if m else 0


def bed_height(zr):
    """99th percentile of particle tops z + r: the bed surface without the odd
    particle that bounced off."""
    zr = sorted(zr)
    return zr[int(0.99 * (len(zr) - 1))] if zr else float("nan")


def read_state_csv(path):
    """Particles of a demix final_state.csv as dicts of floats."""
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def read_dump(path):
    """Particles of a LAMMPS/LIGGGHTS custom dump (the last snapshot)."""
    lines = open(path).read().splitlines()
    start = max(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    cols = lines[start - 1].split()[2:]
    return [{c: float(x) for c, x in zip(cols, l.split())} for l in lines[start:] if l.strip()]


def rounds_label(rounds):
    return f"{rounds} round{'s' if rounds > 1 else ''}{', medians' if rounds > 1 else ''}"


def state_measures(parts):
    """What the final states are compared by: count, mass, number means of the
    centres, and the bed's top."""
    n = len(parts)
    mass = sum(p["density"] * 4 / 3 * math.pi * p["radius"] ** 3 for p in parts) if parts and "density" in parts[0] \
        else float("nan")
    mean = lambda k: sum(p[k] for p in parts) / n if n else float("nan")
    return {"n": n, "mass": mass, "x": mean("x"), "z": mean("z"), "top": bed_height([p["z"] + p["radius"] for p in parts])}


# ----------------------------------------------------------------- dense bed

def dense_demix(demix, bench, work, settle, steps, threads):
    d = os.path.join(work, "dense_bed", f"demix_t{threads}")
    os.makedirs(d, exist_ok=True)
    src = open(os.path.join(HERE, "dense_bed.toml")).read()
    src = src.replace('"../../shared/bench/bed.csv"', json.dumps(os.path.join(bench, "bed.csv")))
    src = src.replace("steps = 40000", f"steps = {settle}").replace("steps = 10000", f"steps = {steps}")
    scen = os.path.join(d, "dense_bed.toml")
    open(scen, "w").write(src)
    # --overwrite: a round, or a sitting, after another in the same folder.
    _, rss = run_timed([demix, "run", scen, "--out", os.path.join(d, "out"), "--quiet", "--overwrite", "--threads",
                        str(threads)], d, os.path.join(d, "log.txt"))
    summary = json.load(open(os.path.join(d, "out", "summary.json")))
    rates = {s["name"]: s["particle_steps_per_second"] for s in summary["stages"]}
    zr, ke = [], 0.0
    for r in read_state_csv(os.path.join(d, "out", "final_state.csv")):
        m = r["density"] * 4 / 3 * math.pi * r["radius"] ** 3
        ke += 0.5 * m * (r["vx"] ** 2 + r["vy"] ** 2 + r["vz"] ** 2)
        zr.append(r["z"] + r["radius"])
    return {"settle": rates["settle"], "dense": rates["dense"], "rss": rss, "height": bed_height(zr), "ke": ke}


def dense_peer(name, exe, infile, bench, work, settle, steps):
    d = os.path.join(work, "dense_bed", name)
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
    dump = os.path.join(d, "final.dump")
    zr = [p["z"] + p["radius"] for p in read_dump(dump)] if os.path.exists(dump) else []
    return {"settle": N_DENSE * settle / loops[0], "dense": N_DENSE * steps / loops[1], "rss": rss,
            "height": bed_height(zr) if zr else float("nan"), "ke": float(kes[-1]) if kes else float("nan")}


def dense_codes(a, settle, steps):
    codes = [(f"demix ({t} thread{'s' if t > 1 else ''})",
              lambda t=t: dense_demix(a.demix, a.bench, a.work, settle, steps, t)) for t in a.thread_list]
    for name, exe, infile in [("LIGGGHTS 3.8 (1 core)", "liggghts", "liggghts_bed.in"),
                              ("LAMMPS (1 core)", "lmp", "lammps_bed.in")]:
        if not shutil.which(exe):
            print(f"{exe} not found: skipped (install the Debian package)")
            continue
        codes.append((name, lambda n=name, e=exe, f=infile: dense_peer(n.split()[0].lower(), e, f, a.bench, a.work,
                                                                       settle, steps)))
    return codes


def dense_report(runs, rounds, settle, steps):
    # Each code's median rate per stage; memory, bed height and energy are the
    # same in every round (deterministic runs), so the first round's are shown.
    results = [(name, {**r[0], "settle": statistics.median(x["settle"] for x in r),
                       "dense": statistics.median(x["dense"] for x in r),
                       "spread": {s: (min(x[s] for x in r), max(x[s] for x in r)) for s in ("settle", "dense")}})
               for name, r in runs.items()]
    ref = next((r for n, r in results if n.startswith("LIGGGHTS")), None)
    print(f"\ndense-bed benchmark, {N_DENSE} particles, {settle} settle + {steps} dense steps "
          f"({rounds_label(rounds)})")
    hdr = f"{'code':<24} {'settle p-steps/s':>17} {'x LIGGGHTS':>10} {'dense p-steps/s':>16} {'x LIGGGHTS':>10} " \
          f"{'peak B/particle':>15} {'bed height mm':>13} {'final KE J':>11}"
    print(hdr)
    print("-" * len(hdr))
    for name, r in results:
        rs = f"{r['settle'] / ref['settle']:.2f}" if ref else "-"
        rd = f"{r['dense'] / ref['dense']:.2f}" if ref else "-"
        print(f"{name:<24} {r['settle']:>17.3g} {rs:>10} {r['dense']:>16.3g} {rd:>10} {r['rss'] / N_DENSE:>15.0f} "
              f"{1000 * r['height']:>13.2f} {r['ke']:>11.3g}")
    one = next((r for n, r in results if n == "demix (1 thread)"), None)
    two = next((r for n, r in results if n == "demix (2 threads)"), None)
    if one and two:
        print(f"\ndemix, 2 threads against 1, dense stage: {two['dense'] / one['dense']:.2f}x")
    core = second_core_line(runs)
    if core:
        print(core)
    if rounds > 1:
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


# ------------------------------------------------------------- device cases

class Device:
    """A device case: bench/<name>/bench.toml (demix), liggghts.in (LIGGGHTS),
    fill.toml (the initial state) unless it starts empty."""

    def __init__(self, name, steps, quick_steps, dt, thermo, analytic=False):
        self.name, self.steps, self.quick_steps, self.dt, self.thermo = name, steps, quick_steps, dt, thermo
        self.analytic = analytic
        self.dir = os.path.join(HERE, name)
        self.fill = os.path.join(self.dir, "fill.toml")
        self.has_fill = os.path.exists(self.fill)

    def state_csv(self):
        return os.path.join(STATES, f"{self.name}.csv")


DEVICES = [Device("vibrated_cylinder", 12500, 2500, 2e-5, 250, analytic=True),
           Device("drum", 20000, 4000, 1e-5, 500),
           Device("silo", 20000, 4000, 1e-5, 500),
           Device("pour", 20000, 4000, 1e-5, 500)]
CASES = ["dense_bed"] + [d.name for d in DEVICES]


def domain_of(toml_text):
    m = re.search(r"domain = \{ min = \[([^\]]*)\], max = \[([^\]]*)\] \}", toml_text)
    lo = [float(x) for x in m.group(1).split(",")]
    hi = [float(x) for x in m.group(2).split(",")]
    return lo, hi


def write_data(parts, lo, hi, types, path):
    """A LIGGGHTS data file (atom_style granular) of the demix state, in the
    box of demix's domain; velocities when the state has them."""
    with open(path, "w") as f:
        f.write(f"demix state\n\n{len(parts)} atoms\n{types} atom types\n\n")
        for k, ax in enumerate("xyz"):
            f.write(f"{lo[k]!r} {hi[k]!r} {ax}lo {ax}hi\n")
        f.write("\nAtoms\n\n")
        for p in parts:
            f.write(f"{int(p['id'])} {int(p['type'])} {2 * p['radius']!r} {p['density']!r} {p['x']!r} {p['y']!r} "
                    f"{p['z']!r}\n")
        if parts and "vx" in parts[0]:
            f.write("\nVelocities\n\n")
            for p in parts:
                f.write(f"{int(p['id'])} {p['vx']!r} {p['vy']!r} {p['vz']!r} 0 0 0\n")


def prepare_device(dev, demix, work, steps):
    """Make the initial state once (kept across sittings), then this sitting's
    scenario files, STL meshes and LIGGGHTS data file."""
    d = os.path.join(work, dev.name)
    os.makedirs(d, exist_ok=True)
    if dev.has_fill:
        state = dev.state_csv()
        if not os.path.exists(state) or os.path.getmtime(state) < os.path.getmtime(dev.fill):
            os.makedirs(STATES, exist_ok=True)
            fill_out = os.path.join(d, "fill")
            print(f"{dev.name}: making the initial state with {os.path.relpath(dev.fill, ROOT)} (2 threads) ...",
                  flush=True)
            t0 = time.time()
            run_timed([demix, "run", dev.fill, "--out", fill_out, "--quiet", "--overwrite", "--threads", "2"], d,
                      os.path.join(d, "fill_log.txt"))
            shutil.copyfile(os.path.join(fill_out, "final_state.csv"), state + ".tmp")
            os.replace(state + ".tmp", state)
            print(f"{dev.name}: initial state in {os.path.relpath(state, ROOT)} ({time.time() - t0:.0f} s)")
    scenarios = {}
    for variant in ["bench"] + (["bench_analytic"] if dev.analytic else []):
        text = open(os.path.join(dev.dir, f"{variant}.toml")).read()
        text = text.replace(f'"../../out/bench_states/{dev.name}.csv"', json.dumps(dev.state_csv()))
        text = re.sub(r"end = \{ steps = \d+ \}", f"end = {{ steps = {steps} }}", text)
        path = os.path.join(d, f"{variant}.toml")
        open(path, "w").write(text)
        scenarios[variant] = path
    stl = os.path.join(d, "stl")
    subprocess.run([demix, "export-stl", scenarios["bench"], "--out", stl], check=True, stdout=subprocess.DEVNULL)
    data = None
    if dev.has_fill:
        lo, hi = domain_of(open(scenarios["bench"]).read())
        data = os.path.join(d, "state.data")
        write_data(read_state_csv(dev.state_csv()), lo, hi, 3, data)
    return {"scenarios": scenarios, "stl": stl, "data": data, "dir": d}


def demix_series(out):
    """(time, particles, number mean z, mass) from a demix timeseries.csv."""
    rows = []
    with open(os.path.join(out, "timeseries.csv")) as f:
        for r in csv.DictReader(f):
            species = [k[len("count_"):] for k in r if k.startswith("count_")]
            n = sum(float(r[f"count_{s}"]) for s in species)
            z = sum(float(r[f"count_{s}"]) * float(r[f"mean_z_{s}_m"]) for s in species) / n if n else float("nan")
            rows.append((float(r["time_s"]), int(float(r["particles"])), z))
    return rows


def run_device_demix(dev, prep, demix, threads, variant="bench"):
    d = os.path.join(prep["dir"], f"demix_{variant}_t{threads}")
    os.makedirs(d, exist_ok=True)
    out = os.path.join(d, "out")
    cpu = []
    _, rss = run_timed([demix, "run", prep["scenarios"][variant], "--out", out, "--quiet", "--overwrite", "--threads",
                        str(threads)], d, os.path.join(d, "log.txt"), cpu)
    summary = json.load(open(os.path.join(out, "summary.json")))
    stage = summary["stages"][-1]
    psteps = stage["particle_steps_per_second"] * stage["wall_seconds"]
    return {"rate": stage["particle_steps_per_second"], "seconds": stage["wall_seconds"], "rss": rss,
            "cpu_rate": psteps / cpu[0] if cpu[0] > 0 else float("nan"),
            "series": demix_series(out), "final": state_measures(read_state_csv(os.path.join(out, "final_state.csv")))}


def run_device_liggghts(dev, prep, steps):
    d = os.path.join(prep["dir"], "liggghts")
    os.makedirs(d, exist_ok=True)
    log = os.path.join(d, "log.txt")
    args = ["liggghts", "-var", "STL", prep["stl"], "-var", "STEPS", str(steps), "-var", "THERMO", str(dev.thermo)]
    if prep["data"]:
        args += ["-var", "DATA", prep["data"]]
    cpu = []
    _, rss = run_timed(args + ["-in", os.path.join(dev.dir, "liggghts.in"), "-log", "none"], d, log, cpu)
    text = open(log).read()
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on", text)
    if not loop:
        sys.exit(f"LIGGGHTS: no 'Loop time' line in {log}")
    # Thermo rows: step atoms ke <x> <y> <z>.
    rows = [l.split() for l in text.splitlines()]
    rows = [r for r in rows if len(r) == 6 and r[0].isdigit() and r[1].isdigit()]
    series = [(int(r[0]) * dev.dt, int(r[1]), float(r[5])) for r in rows]
    # Particle-steps: the atom count between thermo rows, trapezoidal.
    psteps = sum(0.5 * (a[1] + b[1]) * (int(rb[0]) - int(ra[0]))
                 for a, b, ra, rb in zip(series, series[1:], rows, rows[1:]))
    seconds = float(loop.group(1))
    parts = read_dump(os.path.join(d, "final.dump"))
    for p in parts:
        p["density"] = 2000.0 if dev.name == "vibrated_cylinder" else 2500.0
    return {"rate": psteps / seconds, "seconds": seconds, "rss": rss, "series": series,
            "cpu_rate": psteps / cpu[0] if cpu[0] > 0 else float("nan"),
            "final": state_measures(parts)}


def device_codes(a, dev, prep, steps):
    codes = [(f"demix ({t} thread{'s' if t > 1 else ''})", lambda t=t: run_device_demix(dev, prep, a.demix, t))
             for t in a.thread_list]
    if dev.analytic:
        codes.append(("demix analytic (1 thread)", lambda: run_device_demix(dev, prep, a.demix, 1, "bench_analytic")))
    if shutil.which("liggghts"):
        codes.append(("LIGGGHTS 3.8 (1 core)", lambda: run_device_liggghts(dev, prep, steps)))
    else:
        print("liggghts not found: skipped (install the Debian package)")
    return codes


def at_time(series, t):
    """The series row nearest to time t."""
    return min(series, key=lambda r: abs(r[0] - t))


def device_report(dev, runs, steps, rounds):
    med = {name: statistics.median(x["rate"] for x in r) for name, r in runs.items()}
    cpu = {name: statistics.median(x["cpu_rate"] for x in r) for name, r in runs.items()}
    ref = med.get("LIGGGHTS 3.8 (1 core)")
    cref = cpu.get("LIGGGHTS 3.8 (1 core)")
    first = {name: r[0] for name, r in runs.items()}
    n0 = first[next(iter(first))]["series"][0][1]
    print(f"\n{dev.name}: {steps} steps of {dev.dt:g} s, {n0} particles at the start "
          f"({rounds_label(rounds)})")
    # Rates by the wall time of the stepping loop (the figure that counts),
    # and by the CPU seconds of the whole process (set-up included): on a
    # machine shared with other work the second is the steadier for one core.
    hdr = f"{'code':<26} {'p-steps/s':>10} {'x LIGGGHTS':>10} {'seconds':>8} {'p-steps/CPU s':>13} " \
          f"{'x LIGGGHTS':>10} {'peak MB':>8}"
    print(hdr)
    print("-" * len(hdr))
    for name, r in runs.items():
        ratio = f"{med[name] / ref:.2f}" if ref else "-"
        cratio = f"{cpu[name] / cref:.2f}" if cref else "-"
        print(f"{name:<26} {med[name]:>10.3g} {ratio:>10} {statistics.median(x['seconds'] for x in r):>8.1f} "
              f"{cpu[name]:>13.3g} {cratio:>10} {r[0]['rss'] / 2 ** 20:>8.0f}")
    one, two = med.get("demix (1 thread)"), med.get("demix (2 threads)")
    if one and two:
        print(f"demix, 2 threads against 1: {two / one:.2f}x")
    core = second_core_line(runs)
    if core:
        print(core)
    ana = med.get("demix analytic (1 thread)")
    if one and ana:
        print(f"meshed container against the analytic cylinder and floor, demix 1 thread: the meshed run takes "
              f"{ana / one:.2f} times the analytic run's time")
    if rounds > 1 and ref:
        peer = runs["LIGGGHTS 3.8 (1 core)"]
        for name, r in runs.items():
            if name.startswith("demix"):
                print(f"  rounds' ratios to LIGGGHTS, {name}: "
                      + ", ".join(f"{x['rate'] / y['rate']:.2f}" for x, y in zip(r, peer)))
    # What each code simulated (deterministic runs: the first round's).
    end = steps * dev.dt
    times = [end * f for f in (0.25, 0.5, 0.75, 1.0)]
    print(f"what each code simulated: particles and mean height of the centres (mm) at "
          + ", ".join(f"{t:.3g}" for t in times) + " s; time-mean height; final state")
    for name, r in first.items():
        s = r["series"]
        cells = "  ".join(f"{at_time(s, t)[1]:>6d} {1000 * at_time(s, t)[2]:6.2f}" for t in times)
        zbar = statistics.fmean(x[2] for x in s if x[1] > 0) if any(x[1] > 0 for x in s) else float("nan")
        f = r["final"]
        print(f"  {name:<26} {cells}   mean z {1000 * zbar:6.2f}   final: mass {1000 * f['mass']:7.1f} g, "
              f"mean x {1000 * f['x']:6.2f}, mean z {1000 * f['z']:6.2f}, top {1000 * f['top']:6.2f} mm")


def second_core(demix):
    """What a second core adds right now (bench/core_check.cpp): (arithmetic
    on two threads against one, about 2.0 on two whole cores; the time to read
    data the other core wrote over data this core wrote), or None when the
    check is missing or fails (the sitting goes on without it)."""
    check = os.path.join(os.path.dirname(demix), "bench", "demix_core_check")
    try:
        out = subprocess.run([check], check=True, capture_output=True, text=True).stdout.split()
        return (float(out[0]), float(out[1]))
    except (OSError, subprocess.CalledProcessError, IndexError, ValueError):
        return None


def second_core_line(runs):
    """The core check before and after each multi-thread run, or None."""
    checks = [(name, x["core"]) for name, r in runs.items() for x in r if x.get("core")]
    if not checks:
        return None
    return ("second core (bench/core_check.cpp) before / after each multi-thread run: arithmetic " +
            ", ".join(f"{b[0]:.2f} / {e[0]:.2f}" for _, (b, e) in checks) +
            " (2.0: a whole core); reading what the other core wrote takes " +
            ", ".join(f"{b[1]:.2f} / {e[1]:.2f}" for _, (b, e) in checks) + " times as long as one's own")


# --------------------------------------------------------------------- main

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("demix")
    ap.add_argument("bench")
    ap.add_argument("work")
    ap.add_argument("--case", action="append", choices=CASES, help="run this case (repeatable; default: all)")
    ap.add_argument("--quick", action="store_true",
                    help="short runs: dense bed 4000 + 1000 steps, device cases a fifth of their steps")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--rounds", type=int, default=1, help="runs per code, taking turns; medians are shown")
    a = ap.parse_args()
    a.demix, a.bench, a.work = (os.path.abspath(x) for x in (a.demix, a.bench, a.work))
    a.thread_list = [int(x) for x in a.threads.split(",")]
    cases = a.case or CASES
    os.makedirs(a.work, exist_ok=True)
    settle, dense_steps = (4000, 1000) if a.quick else (40000, 10000)
    # Every case's codes, prepared before the first timed run.
    plan = []
    if "dense_bed" in cases:
        plan.append(("dense_bed", None, None, dense_codes(a, settle, dense_steps)))
    for dev in DEVICES:
        if dev.name in cases:
            steps = dev.quick_steps if a.quick else dev.steps
            prep = prepare_device(dev, a.demix, a.work, steps)
            plan.append((dev.name, dev, steps, device_codes(a, dev, prep, steps)))
    runs = {case: {name: [] for name, _ in codes} for case, _, _, codes in plan}
    started = time.time()
    for k in range(a.rounds):
        for case, _, _, codes in plan:
            for name, run in codes:
                print(f"round {k + 1}/{a.rounds}: {case}: running {name} ...", flush=True)
                several = "threads)" in name
                before = second_core(a.demix) if several else None
                runs[case][name].append(run())
                after = second_core(a.demix) if several else None
                if before and after:
                    runs[case][name][-1]["core"] = (before, after)
    minutes = (time.time() - started) / 60
    print(f"\none sitting on this machine: {len(plan)} case{'s' if len(plan) > 1 else ''}, {a.rounds} "
          f"round{'s' if a.rounds > 1 else ''}, {minutes:.0f} min")
    for case, dev, steps, _ in plan:
        if dev is None:
            dense_report(runs[case], a.rounds, settle, dense_steps)
        else:
            device_report(dev, runs[case], steps, a.rounds)


if __name__ == "__main__":
    main()
