#!/usr/bin/env python3
"""A superquadric contact's cost against a sphere contact's, in one sitting.

Restarts both settled beds of run.sh from their final states (run run.sh
first) for a few hundred steps each, one thread, the runs taking turns:
spheres, superquadrics, spheres, superquadrics, ..., spheres. Each
superquadric run is set against the sphere runs just before and after it,
so that the ratio is of runs minutes apart: the full-length runs of run.sh
take about five minutes between the two beds, and this machine's speed
moves by a fifth within minutes (bench/superquadrics/README.md).

Per contact: the dense stage's wall time per step over the mean number of
particle contacts (timeseries.csv, every 50 steps), everything in the step
included, as the README's figures.

    python3 bench/superquadrics/per_contact.py [--rounds 3] [--sq-steps 400] [--sphere-steps 4000] [--demix PATH]

--demix: another build's demix (default build/demix), to set two builds
side by side in one sitting.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, "out", "bench_superquadrics")
BEDS = ("superquadrics", "spheres")
TIME_STEP = 1e-5  # both beds' (superquadrics.toml, spheres.toml)


def restart_scenario(bed, steps):
    """The bed's scenario up to its [output], restarted from its final state."""
    source = os.path.join(ROOT, "bench", "superquadrics", bed + ".toml")
    state = os.path.join(OUT, bed, "final_state.csv")
    if not os.path.exists(state):
        sys.exit(f"per_contact.py: {state} is missing: run bash bench/superquadrics/run.sh first")
    text = open(source).read()
    head = text[: text.index("[output]")]
    return (head + "[output]\nframe_interval = 0.0\nvtk = false\n"
            f"timeseries_interval = {50 * TIME_STEP!r}\n\n"
            f'[initial]\ncsv = "{state}"\nspecies = {{ 1 = "grain" }}\n\n'
            f'[[stage]]\nname = "dense"\nend = {{ steps = {steps} }}\n')


DEMIX = os.path.join(ROOT, "build", "demix")


def run(bed, scenario, tag):
    out = os.path.join(OUT, "per_contact", tag)
    done = subprocess.run([DEMIX, "run", scenario, "--out", out, "--threads", "1",
                           "--quiet", "--overwrite"], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"per_contact.py: the {bed} run failed:\n{done.stderr}")
    summary = json.load(open(os.path.join(out, "summary.json")))
    stage = summary["stages"][-1]
    rows = list(csv.DictReader(open(os.path.join(out, "timeseries.csv"))))[1:]  # step 0 is the loaded state
    contacts = statistics.mean(float(r["particle_contacts"]) for r in rows)
    step = stage["wall_seconds"] / stage["steps"]
    return {"bed": bed, "step_ms": 1e3 * step, "contacts": contacts, "ns_per_contact": 1e9 * step / contacts}


def main():
    global DEMIX
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--sq-steps", type=int, default=400)
    ap.add_argument("--sphere-steps", type=int, default=4000)
    ap.add_argument("--demix", default=DEMIX, help="the demix binary (default build/demix)")
    a = ap.parse_args()
    DEMIX = os.path.abspath(a.demix)
    os.makedirs(os.path.join(OUT, "per_contact"), exist_ok=True)
    scenario = {}
    for bed, steps in (("superquadrics", a.sq_steps), ("spheres", a.sphere_steps)):
        scenario[bed] = os.path.join(OUT, "per_contact", bed + ".toml")
        with open(scenario[bed], "w") as f:
            f.write(restart_scenario(bed, steps))
    runs = [run("spheres", scenario["spheres"], "spheres_0")]
    for r in range(1, a.rounds + 1):
        runs.append(run("superquadrics", scenario["superquadrics"], f"superquadrics_{r}"))
        runs.append(run("spheres", scenario["spheres"], f"spheres_{r}"))
    ratios = []
    for k in range(1, len(runs), 2):
        sq, before, after = runs[k], runs[k - 1], runs[k + 1]
        lo = sq["ns_per_contact"] / max(before["ns_per_contact"], after["ns_per_contact"])
        hi = sq["ns_per_contact"] / min(before["ns_per_contact"], after["ns_per_contact"])
        ratios.append((lo, hi))
        print(f"round {k // 2 + 1}: superquadric {sq['ns_per_contact']:.1f} ns per contact ({sq['contacts']:.0f} "
              f"contacts, {sq['step_ms']:.2f} ms a step); spheres before and after {before['ns_per_contact']:.1f} "
              f"and {after['ns_per_contact']:.1f} ns ({after['contacts']:.0f} contacts): {lo:.1f} to {hi:.1f} times")
    print(f"a superquadric contact costs {min(r[0] for r in ratios):.1f} to {max(r[1] for r in ratios):.1f} times "
          "a sphere contact (target: at most 10)")
    with open(os.path.join(OUT, "per_contact", "per_contact.json"), "w") as f:
        json.dump({"runs": runs, "ratios": ratios}, f, indent=1)


if __name__ == "__main__":
    main()
