#!/usr/bin/env python3
"""Validation run of study 004 (examples/study004_vibrated_bed/quick.toml):
the Brazil-nut effect grows with the vibration intensity, as the paper's
Fig. 8 shows (D_sv rises to about 0.5-0.6 at Gamma >= 3 within the first 200
cycles; "minimal" segregation at Gamma = 1).
The quick variant runs at Gamma = 3 as shipped and at Gamma = 1 (the same
file with gamma replaced). At Gamma = 1 the quick variant segregates more
than the paper saw (D_sv 0.12 -> 0.35 in 240 cycles), because its contacts
are 200 times softer (README.md of the study says why and shows a stiffer
run), so that is not asserted. Asserted, with margins a broken engine would
miss:
  - Gamma = 3: the kinetics fit of D_sv (probes/segregation.json) succeeds,
    D_F - D_I >= 0.3, and k is determined to better than a third;
  - D_sv over the last 2 s at Gamma = 3 exceeds that at Gamma = 1 by 0.25
    (observed 0.31: 0.66 against 0.35);
  - both runs end ok with no particle lost.

usage: study004_check.py <demix> <repo root> <scratch dir>"""
import csv
import json
import os

from checks import entry, report, run_demix


def run(demix, scenario_text, out):
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "scenario.toml")
    with open(path, "w") as f:
        f.write(scenario_text)
    summary = run_demix(demix, path, out)
    with open(os.path.join(out, "probes", "segregation.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    d = [float(r["D_sv"]) for r in rows]
    def mean_over(a, b):
        v = [x for x, tt in zip(d, t) if a <= tt <= b]
        return sum(v) / len(v)
    with open(os.path.join(out, "probes", "segregation.json")) as f:
        fit = json.load(f)["D_sv"]
    return summary, fit, mean_over(t[0], t[0] + 0.5), mean_over(t[-1] - 2.0, t[-1])


def main(demix, root, scratch):
    text = open(os.path.join(root, "examples", "study004_vibrated_bed", "quick.toml")).read()
    if text.count("gamma = 3.0") != 2:
        print("study004: quick.toml no longer has two 'gamma = 3.0' actions; update this check")
        return 1
    s3, fit3, start3, end3 = run(demix, text, os.path.join(scratch, "gamma3"))
    s1, _, start1, end1 = run(demix, text.replace("gamma = 3.0", "gamma = 1.0"), os.path.join(scratch, "gamma1"))
    checks = [
        (fit3["ok"], f"Gamma 3: the D_sv kinetics fit succeeded: {fit3}"),
        (fit3.get("D_F", 0) - fit3.get("D_I", 0) >= 0.3,
         f"Gamma 3: fitted D_F {fit3.get('D_F', 0):.3f} - D_I {fit3.get('D_I', 0):.3f} >= 0.3"),
        (fit3.get("k_per_s", 0) > 0 and fit3.get("se_k_per_s", 1) < fit3.get("k_per_s", 0) / 3,
         f"Gamma 3: fitted k = {fit3.get('k_per_s', 0):.3g} +- {fit3.get('se_k_per_s', 0):.2g} 1/s"),
        (end3 - end1 >= 0.25, f"final D_sv at Gamma 3 ({end3:.3f}, from {start3:.3f}) exceeds Gamma 1 "
                              f"({end1:.3f}, from {start1:.3f}) by >= 0.25"),
    ]
    for name, s in (("Gamma 3", s3), ("Gamma 1", s1)):
        checks.append((s["status"] == "ok", f"{name}: run status {s['status']}"))
        checks.append((s.get("lost_particles", 0) == 0, f"{name}: lost particles {s.get('lost_particles')}"))
    return report("study004", checks)


if __name__ == "__main__":
    entry(main, __doc__)
