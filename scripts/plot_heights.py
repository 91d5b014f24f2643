#!/usr/bin/env python3
"""Plot the mean height of each particle species over time from a demix
timeseries.csv, with the vertical segregation index of study 004,
D_sv = 2 (h_l - h_s) / (h_l + h_s), for the first two particle species.

usage: plot_heights.py timeseries.csv out.png"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def moving_average(t, y, window=0.2):
    """Centred moving average over `window` seconds: smooths the in-cycle
    oscillation of a vibrated bed so the drift shows."""
    out, lo, hi, acc = [], 0, 0, 0.0
    for i, ti in enumerate(t):
        while hi < len(t) and t[hi] <= ti + window / 2:
            acc += y[hi]
            hi += 1
        while t[lo] < ti - window / 2:
            acc -= y[lo]
            lo += 1
        out.append(acc / (hi - lo))
    return out


def main(src, dst):
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{src}: no rows")
    species = [k[len("mean_z_"):-len("_m")] for k in rows[0] if k.startswith("mean_z_")]
    species = [s for s in species if any(int(r[f"count_{s}"]) > 0 for r in rows)]
    # Rows before the first insertion hold no particles of these species.
    rows = [r for r in rows if all(int(r[f"count_{s}"]) > 0 for s in species)]
    if not rows:
        sys.exit(f"{src}: no rows with particles of every species")
    t = [float(r["time_s"]) for r in rows]
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    heights = {}
    for k, s in enumerate(species):
        heights[s] = [float(r[f"mean_z_{s}_m"]) * 1000 for r in rows]
        colour = f"C{k}"
        ax.plot(t, heights[s], color=colour, lw=0.5, alpha=0.45)
        ax.plot(t, moving_average(t, heights[s]), color=colour, lw=2, label=f"{s} (0.2 s mean)")
    # Shade the stages so the vibration start is visible.
    stages = []
    for r, tt in zip(rows, t):
        if not stages or stages[-1][0] != r["stage"]:
            stages.append([r["stage"], tt, tt])
        stages[-1][2] = tt
    for k, (name, a, b) in enumerate(stages):
        if k % 2:
            ax.axvspan(a, b, color="0.93", zorder=0)
            bx.axvspan(a, b, color="0.93", zorder=0)
        # Short stages are labelled higher up so their names do not collide.
        y = 1.01 if (b - a) > 0.08 * (t[-1] - t[0]) else 1.01 + 0.05 * (k % 2 + 1)
        ax.text((a + b) / 2, y, name, transform=ax.get_xaxis_transform(), ha="center", fontsize=8)
    ax.set_ylabel("mean height (mm)")
    ax.legend()
    if len(species) >= 2:
        hl, hs = heights[species[0]], heights[species[1]]
        dsv = [2 * (a - b) / (a + b) if a + b > 0 else 0 for a, b in zip(hl, hs)]
        bx.plot(t, dsv, color="k", lw=0.5, alpha=0.45)
        bx.plot(t, moving_average(t, dsv), color="k", lw=2)
        bx.set_ylabel(f"D_sv ({species[0]} vs {species[1]})")
    bx.set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(dst, dpi=120)
    print(f"plot written to {dst}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
