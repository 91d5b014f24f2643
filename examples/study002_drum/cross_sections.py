#!/usr/bin/env python3
"""Cross-sections of a drum run: the particles in a slab about the middle of
the drum's length, seen along its axis, at the start of the rotation, half
way and at the end, coloured by species (the figures of this folder's
README).

usage: cross_sections.py RUN_DIR OUT.png [--stage rotate] [--slab 0.01] [--axis y]

RUN_DIR is a finished run of one of this folder's scenarios. The frames are
read with VTK's Python modules (python3-vtk9 or python3-paraview, either
provides `vtk`); the species names come from the scenario file named in the
run's summary.json. The slab is `--slab` thick (m) about the middle of the
particles' extent along the axis."""
import argparse
import json
import os
import sys
import tomllib
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import vtk  # noqa: E402
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

COLOURS = ["orange", "navy", "seagreen", "crimson", "grey"]


def frames(run):
    """(time, path) of every particle frame, in time order."""
    root = ET.parse(os.path.join(run, "particles.pvd")).getroot()
    out = [(float(d.get("timestep")), os.path.join(run, d.get("file"))) for d in root.iter("DataSet")]
    return sorted(out)


def read(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    x = vtk_to_numpy(g.GetPoints().GetData()) if g.GetNumberOfPoints() else np.zeros((0, 3))
    pd = g.GetPointData()
    species = vtk_to_numpy(pd.GetArray("species")) if g.GetNumberOfPoints() else np.zeros(0)
    radius = vtk_to_numpy(pd.GetArray("radius")) if g.GetNumberOfPoints() else np.zeros(0)
    return x, species.astype(int), radius


def stage_start(run, stage):
    """Simulated time at which `stage` began, from the run's summary.json."""
    summary = json.load(open(os.path.join(run, "summary.json")))
    t = 0.0
    for s in summary["stages"]:
        if s["name"] == stage:
            return t, summary
        t += s["sim_time"]
    sys.exit(f"cross_sections.py: {run}/summary.json has no stage '{stage}'")


def species_names(summary, run):
    path = summary.get("scenario", "")
    if not os.path.isabs(path) and not os.path.exists(path):
        path = os.path.join(run, path)
    try:
        with open(path, "rb") as f:
            return [s["name"] for s in tomllib.load(f).get("species", [])]
    except OSError:
        return []


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("out")
    ap.add_argument("--stage", default="rotate", help="the rotating stage (default rotate)")
    ap.add_argument("--slab", type=float, default=0.01, help="slab thickness along the axis, m (default 0.01)")
    ap.add_argument("--axis", default="y", choices="xyz", help="the drum's axis (default y)")
    a = ap.parse_args()
    t0, summary = stage_start(a.run, a.stage)
    names = species_names(summary, a.run)
    rotating = [(t, p) for t, p in frames(a.run) if t >= t0 - 1e-9]
    if len(rotating) < 3:
        sys.exit(f"cross_sections.py: fewer than three frames from t = {t0} s in {a.run}")
    chosen = [rotating[0], rotating[len(rotating) // 2], rotating[-1]]
    ax_index = "xyz".index(a.axis)
    plane = [k for k in range(3) if k != ax_index]
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.2))
    lim = 0.0
    for ax, (t, path) in zip(axes, chosen):
        x, species, radius = read(path)
        along = x[:, ax_index]
        mid = 0.5 * (along.min() + along.max()) if len(along) else 0.0
        in_slab = np.abs(along - mid) < 0.5 * a.slab
        for k in sorted(set(species[in_slab])):
            sel = in_slab & (species == k)
            label = names[k] if k < len(names) else f"species {k}"
            # Marker area in points^2 about the sphere's size on a 12 inch figure of a 0.1 m drum.
            ax.scatter(x[sel, plane[0]], x[sel, plane[1]], s=(radius[sel] / 0.002) ** 2 * 14, color=COLOURS[k % 5],
                       label=label, linewidths=0)
        lim = max(lim, np.abs(x[:, plane]).max() if len(x) else 0.0)
        ax.set_title(f"t = {t:.2f} s ({max(0.0, t - t0):.2f} s rotating)")
        ax.set_aspect("equal")
        ax.set_xlabel(f"{'xyz'[plane[0]]} (m)")
    for ax in axes:
        ax.set_xlim(-1.05 * lim, 1.05 * lim)
        ax.set_ylim(-1.05 * lim, 1.05 * lim)
    axes[0].set_ylabel(f"{'xyz'[plane[1]]} (m)")
    axes[-1].legend(loc="upper right", fontsize=8, markerscale=1.5)
    fig.suptitle(f"{os.path.basename(os.path.normpath(a.run))}: slab of {a.slab * 1000:.0f} mm about the middle "
                 f"of the drum, along its axis")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
