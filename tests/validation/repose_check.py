#!/usr/bin/env python3
"""Angle of repose by particle shape: heaps poured onto a rough floor from the
same feed, of spheres, of three-sphere clumps and of superquadrics (n = 4.55
and 10.05, equal half-axes) of the same volume-equivalent diameter, density
and contact parameters (sliding friction 0.5, a little
rolling resistance, 0.1, so that the spheres' heap comes to rest).
Non-spherical grains resist rolling by their shape and stand steeper (Zhou,
Xu, Yu & Zulli 2001, Powder Technol. 125, give the trend for spheres: the
angle rises with rolling and sliding resistance; a clump's shape supplies the
rolling resistance a sphere lacks).

The angle is read from each heap's surface: the highest particle top in
annuli of one diameter about the heap's axis, and a least-squares line
through the annuli from 25 % to 75 % of the heap's radius (where the flank is
straight; the apex is rounded and the toe spreads). Asserted: each heap is a
heap (taller than 4 diameters), its flank fits a line (residual below 1.5
diameters), and the clump heap is at least 5 degrees steeper than the sphere
heap. The pour's feed region takes about 700 grains a second, below the
0.2 kg/s asked for (demix warns): the heaps hold about 800 grains.

With --superquadrics (CTest label `long`, `make validate-long`, about 17
minutes on two cores): heaps poured 3.7 times as long (4.1 s, about
2,900 grains of n = 4.55 and 2,100 of n = 10.05, whose larger bounding
spheres the feed region fits fewer of), of spheres and of both superquadrics,
each with seeds 4 and 5. Asserted on the means of the two seeds: both
superquadric heaps at least 3 degrees steeper than the sphere heap (flat
faces resist rolling; study 002 finds blocky particles slower in a drum's
flowing layer for the same reason), and the n = 10.05 heap steeper than the
n = 4.55 heap (blockier grains stand steeper: Podlozhnyuk, Pirker & Kloss
2017, Comp. Part. Mech. 4, and Wiacek, Molenda, Horabik & Ooi 2012, Powder
Technol. 217, find the angle of repose rising with blockiness). Measured
(2026-12-24, seeds 4 and 5): spheres 24.2 and 26.5, n = 4.55 34.8 and 34.5,
n = 10.05 38.5 and 35.3 degrees. The small heaps of the default check cannot resolve that
order (their flanks span 4 to 6 annuli: n = 4.55 22.1, n = 10.05 20.9
degrees), which is why the superquadric heaps are the larger ones; one seed
can put the two within a degree of each other (seed 5), two seeds give a
mean difference of 2.3 degrees.

usage: repose_check.py <demix> <repo root> <scratch dir> [--superquadrics]"""
import csv
import sys
import math
import os
import subprocess

from checks import entry, report

SCENARIO = """
[simulation]
name = "heap of {what}"
time_step = 2e-5
seed = 4

[[species]]
name = "grain"
density = 2500.0
youngs_modulus = 1e7
poisson_ratio = 0.25
{shape}
[[species]]
name = "floor"
youngs_modulus = 1e8
poisson_ratio = 0.25

[contact]
restitution = 0.3
friction = 0.5
rolling = "epsd"
rolling_friction = 0.1

[[wall]]
name = "floor"
species = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[output]
vtk = false

[[stage]]
name = "pour"
end = {{ time = 1.1 }}
[[stage.pour]]
region = {{ cylinder = {{ base = [0.0, 0.0, 0.08], radius = 0.008, height = 0.03 }} }}
mass_rate = 0.2
mass = 0.2
velocity = [0.0, 0.0, -0.5]
[[stage.pour.component]]
species = "grain"
diameter = 0.004

[[stage]]
name = "settle"
end = {{ time = 0.6 }}
"""

SQ = """[species.shape]
type = "superquadric"
half_axes = [1.0, 1.0, 1.0]
n = {n}
"""

CLUMP = """[species.shape]
type = "clump"
spheres = [[-1.1, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0], [0.55, 0.9526, 0.0, 1.0]]
"""


def heap_angle(final_state, d):
    """The flank's angle (degrees), the heap's height and the fit residual (m)."""
    with open(final_state, newline="") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    cx = sum(r["x"] for r in rows) / len(rows)
    cy = sum(r["y"] for r in rows) / len(rows)
    top = {}
    for r in rows:
        k = int(math.hypot(r["x"] - cx, r["y"] - cy) / d)
        top[k] = max(top.get(k, 0.0), r["z"] + r["radius"])
    height = max(top.values())
    # The heap's radius: the outermost annulus still above one diameter.
    edge = max(k for k, h in top.items() if h > d)
    pts = [((k + 0.5) * d, top[k]) for k in sorted(top) if 0.25 * edge <= k <= 0.75 * edge]
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    slope = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    resid = math.sqrt(sum((p[1] - my - slope * (p[0] - mx)) ** 2 for p in pts) / n)
    return math.degrees(math.atan(-slope)), height, resid, n


SUPERQUADRICS = "--superquadrics" in sys.argv
if SUPERQUADRICS:
    sys.argv.remove("--superquadrics")


def run_heaps(demix, out, kinds, checks):
    """Runs the (name, scenario text) heaps two at a time on two cores."""
    for k in range(0, len(kinds), 2):
        pair = []
        for what, text in kinds[k:k + 2]:
            path = f"{out}_{what}.toml"
            with open(path, "w") as f:
                f.write(text)
            pair.append((what, subprocess.Popen([demix, "run", path, "--out", f"{out}_{what}", "--quiet", "--threads",
                                                 "1", "--overwrite"])))
        for what, p in pair:
            checks.append((p.wait() == 0, f"the {what} heap ran"))


def measure(out, kinds, d, checks):
    results = {}
    for what, _ in kinds:
        results[what] = heap_angle(os.path.join(f"{out}_{what}", "final_state.csv"), d)
        angle, height, resid, n = results[what]
        print(f"{what}: angle {angle:.1f} deg, height {height * 1000:.1f} mm, flank residual {resid * 1000:.2f} mm over {n} annuli")
        checks.append((height > 4 * d, f"the {what} heap is {height / d:.1f} diameters high (> 4)"))
        checks.append((resid < 1.5 * d and n >= 4, f"the {what} flank is straight: residual {resid / d:.2f} d over {n} annuli"))
    return results


# The larger heaps of --superquadrics: a pour 3.7 times as long (the feed
# region's rate, not the mass, sets the heap's size).
def large(text, seed):
    for old, new in (("end = { time = 1.1 }", "end = { time = 4.1 }"), ("mass = 0.2\n", "mass = 0.8\n"),
                     ("seed = 4", f"seed = {seed}")):
        assert text.count(old) == 1, f"the heap scenario has no single '{old}' to change"
        text = text.replace(old, new)
    return text


def main(demix, root, out):
    d = 0.004
    checks = []
    if not SUPERQUADRICS:
        kinds = [(what, SCENARIO.format(what=what, shape=shape)) for what, shape in (("spheres", ""), ("clumps", CLUMP))]
        run_heaps(demix, out, kinds, checks)
        results = measure(out, kinds, d, checks)
        a_s, a_c = results["spheres"][0], results["clumps"][0]
        checks.append((a_c >= a_s + 5, f"clumps stand steeper: {a_c:.1f} deg against {a_s:.1f} deg for spheres (>= 5 deg more)"))
        return report("repose", checks)
    shapes = (("spheres", ""), ("n4.55", SQ.format(n=4.55)), ("n10.05", SQ.format(n=10.05)))
    kinds = []
    for seed in (4, 5):
        for what, shape in shapes:
            kinds.append((f"{what}_seed{seed}", large(SCENARIO.format(what=what, shape=shape), seed)))
    # The two superquadric heaps of a seed side by side (the longest runs), the spheres together.
    order = [k for k in kinds if not k[0].startswith("spheres")] + [k for k in kinds if k[0].startswith("spheres")]
    run_heaps(demix, out, order, checks)
    results = measure(out, kinds, d, checks)
    mean = {what: sum(results[f"{what}_seed{seed}"][0] for seed in (4, 5)) / 2 for what, _ in shapes}
    a_s, a_4, a_10 = mean["spheres"], mean["n4.55"], mean["n10.05"]
    checks.append((a_4 >= a_s + 3, f"superquadrics n = 4.55 stand steeper than spheres: {a_4:.1f} deg against {a_s:.1f} (>= 3 deg more, means of two seeds)"))
    checks.append((a_10 >= a_s + 3, f"superquadrics n = 10.05 stand steeper than spheres: {a_10:.1f} deg against {a_s:.1f} (>= 3 deg more)"))
    checks.append((a_10 > a_4, f"n = 10.05 stands steeper than n = 4.55: {a_10:.1f} deg against {a_4:.1f} (means of two seeds)"))
    return report("repose", checks)


if __name__ == "__main__":
    entry(main, __doc__)
