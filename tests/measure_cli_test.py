"""End to end: `demix analyze`, `demix plot` and `demix compare` from the
command line, as a user runs them.

Run by CTest as
    /usr/bin/python3 tests/measure_cli_test.py <demix binary> <scratch dir>

A small bed with probes is run; `demix analyze` with a scenario that adds a
probe the run never had answers the new question from the frames, the files
of the probes the run had are identical to the run's own; `demix plot` draws
a PNG for every probe CSV; `demix compare` gives the hand-computed R, d and
alpha; bad input is an error naming the file and the problem, and a failed
analysis leaves the earlier one in place.
"""

import filecmp
import os
import re
import shutil
import subprocess
import sys

RESULTS = {"passed": 0, "failed": 0}


def check(ok, what):
    RESULTS["passed" if ok else "failed"] += 1
    if not ok:
        print(f"FAIL: {what}", flush=True)
    return ok


SCENARIO = """
[simulation]
time_step = 2e-5
seed = 5
[[species]]
name = "big"
density = 2500.0
youngs_modulus = 1e7
poisson_ratio = 0.25
[[species]]
name = "fine"
density = 2500.0
youngs_modulus = 1e7
poisson_ratio = 0.25
[contact]
restitution = 0.3
friction = 0.5
[[wall]]
name = "tube"
species = "big"
type = "cylinder"
base = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
radius = 0.01
length = 0.1
[[wall]]
name = "floor"
species = "big"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[output]
frame_interval = 0.02
contacts = true
[[stage]]
name = "pour"
end = { time = 0.16 }
[[stage.insert]]
region = { cylinder = { base = [0.0, 0.0, 0.003], radius = 0.0075, height = 0.05 } }
count = 60
[[stage.insert.component]]
species = "big"
diameter = 0.005
fraction = 0.5
[[stage.insert.component]]
species = "fine"
diameter = 0.003
fraction = 0.5
[[probe]]
name = "dsv"
measure = "vertical_radial"
species = ["big", "fine"]
every = 0.02
[[probe]]
name = "net"
measure = "contacts"
every = 0.02
"""

NEW_PROBE = """
[[probe]]
name = "lacey"
measure = "mixing"
species = ["fine"]
grid = "vertical"
bin_sizes = [0.005, 0.01]
every = 0.02
"""


def run(*args):
    return subprocess.run(list(args), capture_output=True, text=True)


def main(demix, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    scen = os.path.join(work, "bed.toml")
    with open(scen, "w") as f:
        f.write(SCENARIO)
    out = os.path.join(work, "run")
    r = run(demix, "run", scen, "--out", out, "--quiet")
    if not check(r.returncode == 0, f"demix run exits 0: {r.stderr}"):
        return
    probes = os.path.join(out, "probes")

    # A new question of the old run: a scenario with one more probe.
    asked = os.path.join(work, "asked.toml")
    with open(asked, "w") as f:
        f.write(SCENARIO + NEW_PROBE)
    r = run(demix, "analyze", asked, out)
    check(r.returncode == 0, f"demix analyze exits 0: {r.stderr}")
    check("9 frames analysed" in r.stderr, f"analyze reports the frames: {r.stderr}")
    analysis = os.path.join(out, "analysis")
    for name in sorted(os.listdir(probes)):
        check(filecmp.cmp(os.path.join(probes, name), os.path.join(analysis, name), shallow=False),
              f"analysis/{name} is identical to the run's probes/{name}")
    lacey = os.path.join(analysis, "lacey.csv")
    if check(os.path.exists(lacey), "the new probe was answered from the frames"):
        rows = open(lacey).read().splitlines()
        check(rows[0].startswith("time_s,bin_size,bins_used"), f"lacey.csv header: {rows[0]}")
        check(len(rows) == 1 + 9 * 2, f"a row per frame and bin size ({len(rows) - 1})")

    # A failed analysis (here a broken frame) leaves the earlier one in place.
    frames = os.path.join(out, "frames")
    victim = sorted(f for f in os.listdir(frames) if f.startswith("particles_"))[3]
    saved = open(os.path.join(frames, victim), "rb").read()
    with open(os.path.join(frames, victim), "wb") as f:
        f.write(saved[: len(saved) // 2])
    r = run(demix, "analyze", asked, out)
    check(r.returncode == 2, f"a truncated frame is an input error (exit {r.returncode})")
    check(victim in r.stderr and "not closed" in r.stderr, f"the error names the frame and the problem: {r.stderr}")
    check(os.path.exists(lacey), "the earlier analysis is still there")
    with open(os.path.join(frames, victim), "wb") as f:
        f.write(saved)

    # Plots: a PNG per probe CSV of the run.
    r = run(demix, "plot", out)
    check(r.returncode == 0, f"demix plot exits 0: {r.stderr}")
    for name in ["dsv.png", "net.png", "net_rose.png"]:
        check(os.path.getsize(os.path.join(probes, name)) > 10000, f"probes/{name} is a real figure")
    check(os.path.exists(os.path.join(analysis, "lacey.png")), "the analysis folder is plotted too")
    r = run(demix, "plot", os.path.join(work, "nothing_here"))
    check(r.returncode != 0, "plotting a folder without probe files fails")

    # Comparisons (study 003) against hand-computed values.
    a = os.path.join(work, "a.csv")
    b = os.path.join(work, "b.csv")
    with open(a, "w") as f:
        f.write("time_s,SI\n0,1\n1,2\n2,3\n")
    with open(b, "w") as f:
        f.write("time_s,SI\n10,1\n15,3\n20,2\n")
    r = run(demix, "compare", "correlation", a, b, "--points", "3")
    check(r.returncode == 0 and re.search(r"R = 0\.50000", r.stdout), f"Pearson R = 0.5: {r.stdout}{r.stderr}")
    r = run(demix, "compare", "cohen", "--a", "1", "2", "3", "4", "5", "--b", "3", "4", "5", "6", "7")
    check(r.returncode == 0 and "d = -1.264911" in r.stdout, f"Cohen's d = -2/sqrt(2.5): {r.stdout}{r.stderr}")
    table = os.path.join(work, "runs.csv")
    with open(table, "w") as f:
        f.write("run,mean_SI\n1,0.5\n1,1.0\n1,1.5\n2,1.5\n2,2.0\n2,2.5\n3,2.5\n3,3.0\n3,3.5\n")
    r = run(demix, "compare", "alpha", table)
    check(r.returncode == 0 and "alpha = 2.000000 over 3 runs" in r.stdout, f"alpha = 2: {r.stdout}{r.stderr}")
    with open(b, "w") as f:
        f.write("time_s,SI\n10,1\n15,oops\n")
    r = run(demix, "compare", "correlation", a, b)
    check(r.returncode == 2 and "b.csv:3" in r.stderr and "'oops' is not a number" in r.stderr,
          f"a bad value is named with file:line: {r.stderr}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: measure_cli_test.py <demix binary> <scratch dir>")
        sys.exit(2)
    main(sys.argv[1], sys.argv[2])
    print(f"measure_cli_test: {RESULTS['passed']} passed, {RESULTS['failed']} failed")
    sys.exit(1 if RESULTS["failed"] else 0)
