"""End to end: `demix design` and `demix campaign` (check, run, status,
analyze) from the command line, on a small bed that settles in a second.

Run by CTest as
    /usr/bin/python3 tests/campaign_cli_test.py <demix binary> <scratch dir>

- `demix design` writes the 37-run design of 15 factors and 2 fake factors,
  and a clear error for 21 factors (order 22 does not exist);
- a campaign of a 2-factor definitive screening design (5 rows) with two
  repetitions runs two at a time; a run's scenario file reruns alone to the
  same probe output;
- a finished campaign run again runs nothing;
- stopped while its runs are under way (SIGTERM to the runner, or SIGKILL:
  the runs are then told to stop by the kernel), a campaign continues where
  it stopped: the runs resume from their checkpoints (their logs say so) and
  their output equals that of their scenario files run alone;
- a run that fails (a time step far too long) is reported, the others
  finish, the exit status is 1 and results.csv marks it failed;
- `demix campaign analyze` writes the tables, alpha, JSON and figures.
"""

import csv
import filecmp
import os
import shutil
import signal
import subprocess
import sys
import time

RESULTS = {"passed": 0, "failed": 0}


def check(ok, what):
    RESULTS["passed" if ok else "failed"] += 1
    if not ok:
        print(f"FAIL: {what}", flush=True)
    return ok


BED = """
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
radius = 0.012
length = 0.1
[[wall]]
name = "floor"
species = "big"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[output]
frame_interval = 0
[checkpoint]
wall_interval = 0
[[stage]]
name = "pour"
end = { time = STAGE_TIME }
[[stage.insert]]
region = { cylinder = { base = [0.0, 0.0, 0.003], radius = 0.009, height = 0.06 } }
count = 80
[[stage.insert.component]]
species = "big"
diameter = 0.005
fraction = 0.5
[[stage.insert.component]]
species = "fine"
diameter = 0.003
fraction = 0.5
[[probe]]
name = "mix"
measure = "mixing"
species = ["fine"]
grid = "vertical"
bin_sizes = [0.004]
min_particles = 2
every = 0.05
"""

CAMPAIGN = """
[campaign]
name = "bed"
scenario = "bed.toml"
repetitions = 2
seed = 11

[[factor]]
name = "mu"
key = "contact.friction"
low = 0.2
high = 0.8

[[factor]]
name = "e"
key = "contact.restitution"
low = 0.2
high = 0.6

[[kpi]]
name = "RSD"
probe = "mix"
value = "rsd"
bin_size = 0.004
"""

FAILING = """
[campaign]
name = "fails"
scenario = "bed.toml"
repetitions = 1

[design]
type = "full_factorial"

[[factor]]
name = "dt"
key = "simulation.time_step"
low = 2e-5
high = 2e-3

[[factor]]
name = "mu"
key = "contact.friction"
low = 0.3
high = 0.5
"""


def run(*args, **kw):
    return subprocess.run(list(args), capture_output=True, text=True, **kw)


def results(folder):
    with open(os.path.join(folder, "results.csv")) as f:
        return list(csv.DictReader(f))


def wait_for(pred, timeout):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if pred():
            return True
        time.sleep(0.05)
    return False


LONG = """
[campaign]
name = "long"
scenario = "long.toml"

[design]
type = "full_factorial"

[[factor]]
name = "mu"
key = "contact.friction"
low = 0.3
high = 0.6
"""


def progressed(folder, name, t):
    """Whether run `name` of the long campaign has reached simulated time t."""
    ts = os.path.join(folder, "runs", "long", name, "timeseries.csv")
    try:
        with open(ts) as f:
            rows = f.read().strip().splitlines()
        return len(rows) > 1 and float(rows[-1].split(",")[1]) >= t
    except (OSError, ValueError, IndexError):
        return False


def interrupted_campaign(demix, work, camp, sig_runner):
    """Start the two-run campaign, stop its runner with `sig_runner` while
    both runs are under way, continue it; return the folder."""
    folder = os.path.join(work, f"stopped_{int(sig_runner)}")
    p = subprocess.Popen([demix, "campaign", "run", camp, "--out", folder, "--jobs", "2"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ok = wait_for(lambda: progressed(folder, "r01_1", 0.1) and progressed(folder, "r02_1", 0.1), 120)
    check(ok, "both runs under way before the stop")
    p.send_signal(sig_runner)
    out, err = p.communicate(timeout=120)
    if sig_runner == signal.SIGTERM:
        check(p.returncode == 130, f"a stopped campaign exits 130: {p.returncode} {err[-500:]}")
        check("continue with the same command" in err, f"says how to continue: {err[-300:]}")
    # A killed runner's runs are told to stop too, and write their checkpoints.
    cps = [os.path.join(folder, "runs", "long", n, "checkpoint.bin") for n in ("r01_1", "r02_1")]
    check(wait_for(lambda: all(os.path.exists(c) for c in cps), 60),
          f"after signal {int(sig_runner)} to the runner both runs left a checkpoint")
    time.sleep(0.5)
    r = run(demix, "campaign", "run", camp, "--out", folder, "--jobs", "2")
    check(r.returncode == 0, f"the continued campaign finishes: {r.stderr[-800:]}")
    resumed = sum("resumed from" in open(os.path.join(folder, "runs", "long", n + ".log")).read()
                  for n in ("r01_1", "r02_1"))
    check(resumed == 2, f"both runs resumed from their checkpoints ({resumed} logs say so)")
    return folder


def main(demix, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    # Designs.
    r = run(demix, "design", "--factors", "15", "--fake-factors", "2")
    lines = r.stdout.strip().splitlines()
    check(r.returncode == 0 and len(lines) == 38 and lines[0].endswith("x15,fake1,fake2"),
          f"15 factors and 2 fake factors: 37 runs ({len(lines)} lines) {r.stderr}")
    check("order 18 (Paley, q = 17)" in r.stderr, f"names its construction: {r.stderr}")
    r = run(demix, "design", "--factors", "21")
    check(r.returncode == 2 and "order 22" in r.stderr and "fake_factors = 2" in r.stderr,
          f"21 factors: a clear error ({r.returncode}) {r.stderr}")
    r = run(demix, "design", "--factors", "3", "--kind", "full_factorial", "--levels", "3")
    check(r.returncode == 0 and len(r.stdout.strip().splitlines()) == 28, "3^3 full factorial")

    with open(os.path.join(work, "bed.toml"), "w") as f:
        f.write(BED.replace("STAGE_TIME", "0.25"))
    camp = os.path.join(work, "bed_campaign.toml")
    with open(camp, "w") as f:
        f.write(CAMPAIGN)
    r = run(demix, "campaign", "check", camp)
    check(r.returncode == 0 and "10 runs" in r.stderr, f"campaign check: {r.stderr}")
    with open(os.path.join(work, "bad.toml"), "w") as f:
        f.write(CAMPAIGN.replace("high = 0.6", "high = 1.6"))
    r = run(demix, "campaign", "check", os.path.join(work, "bad.toml"))
    check(r.returncode == 2 and "bad.toml:" in r.stderr and "factor[1].high" in r.stderr and "1.6" in r.stderr,
          f"a value the scenario rejects names the campaign's line and key: {r.stderr}")

    # The reference: the whole campaign without a stop.
    ref = os.path.join(work, "ref")
    r = run(demix, "campaign", "run", camp, "--out", ref, "--jobs", "2")
    check(r.returncode == 0, f"campaign run: {r.stderr[-800:]}")
    rows = results(ref)
    check(len(rows) == 10 and all(x["status"] == "done" and x["RSD"] for x in rows),
          f"10 runs done with their KPI: {[(x['run'], x['status'], x['RSD']) for x in rows]}")
    seeds = {x["seed"] for x in rows}
    check(len(seeds) == 10, "every run its own seed")
    # A run's scenario reruns alone to the same probe output.
    alone = os.path.join(work, "alone")
    r = run(demix, "run", os.path.join(ref, "runs", "bed", "r03_2.toml"), "--out", alone, "--quiet")
    check(r.returncode == 0 and filecmp.cmp(os.path.join(alone, "probes", "mix.csv"),
                                            os.path.join(ref, "runs", "bed", "r03_2", "probes", "mix.csv"),
                                            shallow=False), f"a run's file reruns alone, same output {r.stderr[-300:]}")
    r = run(demix, "campaign", "run", camp, "--out", ref)
    check(r.returncode == 0 and "10 done" in r.stderr and "starting" not in r.stderr,
          f"a finished campaign runs nothing again: {r.stderr[-300:]}")

    # Stopped at any moment, continued: the same results as runs never
    # stopped (each run's file rerun alone).
    # Long enough that neither run can finish between the first reaching
    # 0.1 s and the stop: at 0.6 s a run ran its last 0.5 s in about 0.2 s of
    # wall time, and on a loaded machine, where the other run started late,
    # one finished before the signal (and so left no checkpoint).
    with open(os.path.join(work, "long.toml"), "w") as f:
        f.write(BED.replace("STAGE_TIME", "3.0"))
    long_camp = os.path.join(work, "long_campaign.toml")
    with open(long_camp, "w") as f:
        f.write(LONG)
    for sig in (signal.SIGTERM, signal.SIGKILL):
        folder = interrupted_campaign(demix, work, long_camp, sig)
        if sig == signal.SIGTERM:
            for n in ("r01_1", "r02_1"):
                alone = os.path.join(work, "alone_" + n)
                run(demix, "run", os.path.join(folder, "runs", "long", n + ".toml"), "--out", alone, "--quiet")
        same = all(filecmp.cmp(os.path.join(work, "alone_" + n, "probes", "mix.csv"),
                               os.path.join(folder, "runs", "long", n, "probes", "mix.csv"), shallow=False)
                   for n in ("r01_1", "r02_1"))
        check(same, f"after a stop by signal {int(sig)}, each run's probe output equals that of its file run alone")

    # A failing run is reported; the others finish.
    fail = os.path.join(work, "fails.toml")
    with open(fail, "w") as f:
        f.write(FAILING)
    ffolder = os.path.join(work, "failing")
    r = run(demix, "campaign", "run", fail, "--out", ffolder, "--jobs", "2")
    frows = results(ffolder)
    bad = [x for x in frows if x["status"] == "failed"]
    good = [x for x in frows if x["status"] == "done"]
    check(r.returncode == 1 and len(bad) == 2 and len(good) == 2,
          f"two runs fail (the long step), two finish, exit 1: {r.returncode} {[(x['run'], x['status']) for x in frows]}")
    check(all(float(x["dt"]) > 1e-4 for x in bad), "the failed ones are the long step's")
    check("failed bed/r0" in r.stderr and ".log" in r.stderr, f"the failure is reported with its log: {r.stderr[-600:]}")
    r = run(demix, "campaign", "status", ffolder)
    check(r.returncode == 1 and "2 done" in r.stderr and "2 failed" in r.stderr, f"status: {r.stderr}")

    # Analysis.
    r = run(demix, "campaign", "analyze", ref)
    adir = os.path.join(ref, "analysis")
    for name in ("table_RSD.csv", "alpha.csv", "analysis.json", "effects_RSD_bed.csv", "anova_RSD_bed.csv",
                 "correlation.csv", "cohen.csv"):
        check(os.path.exists(os.path.join(adir, name)), f"analysis writes {name}")
    check(r.returncode == 0, f"analyze exits 0: {r.stderr[-500:]}")
    for name in ("pareto_RSD_bed.png", "main_effects_RSD_bed.png", "alpha.png"):
        check(os.path.exists(os.path.join(adir, name)), f"analysis draws {name}")
    with open(os.path.join(adir, "table_RSD.csv")) as f:
        table = list(csv.reader(f))
    check(table[0] == ["factor", "bed"] and [t[0] for t in table[1:]] == ["mu", "e"], f"table form: {table}")
    r = run(demix, "campaign", "analyze", os.path.join(work, "nothing"))
    check(r.returncode == 2 and "manifest" in r.stderr, f"analyze of a non-campaign folder: {r.stderr}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1], sys.argv[2])
    print(f"{RESULTS['passed']} passed, {RESULTS['failed']} failed")
    sys.exit(1 if RESULTS["failed"] else 0)
