#!/usr/bin/python3
"""Draw the CSV/JSON files written by demix probes as PNG figures.

usage: demix_plot.py DIR [OUT]

DIR is a run folder (its probes/ and analysis/ folders are read) or a probes/
or analysis/ folder itself. Figures go to OUT (into OUT/probes and
OUT/analysis when both are read), by default beside the CSV files. A probe's
kind is recognised by the header of NAME.csv. Figures:

  vertical_radial  NAME.png: D_sv and D_sr over time, with the kinetics fit of NAME.json
  local_grid       NAME.png: share of cells at each level over time, per band;
                   NAME_cells.png: level maps at up to four instants
  sampling_index   NAME.png: SI over time; NAME_normalised.png: SI over normalised
                   time with the mean SI of NAME.json
  mixing           NAME.png: Lacey, Danckwerts and RSD over time, per bin size
  distribution     NAME.png: height and radius densities per species;
                   NAME_map.png: XY and YZ number maps at the last instant
  contacts         NAME.png: coordination, contact counts and mean forces by type;
                   NAME_rose.png: rose diagrams of the last instant
  force_chains     NAME.png: strong contacts over time
  trajectories     NAME.png: x-z paths and height over time per particle
  annuli           NAME.png: radial profiles and volume shares at the last instant
  radial_area      NAME.png: normalised radial area over time
  flowing_layer    NAME.png: flowing-layer speeds and their difference, NAME.json summary
  discharge        NAME.png: mass flow rate; fines fraction against discharged mass
  coarse_grain, and the files of demix solve and demix fit: see plot_continuum.py

A run's timeseries.csv is left to plot_heights.py; force-chain .vtp files are
for ParaView. A file that cannot be read is skipped with a warning. Exit
status 1 when DIR holds no probe files.
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

import plot_continuum  # noqa: E402  (continuum models and coarse-grained fields)

plt.rcParams.update({"figure.figsize": (7, 4.5), "font.size": 11, "legend.fontsize": 9,
                     "axes.grid": True, "grid.alpha": 0.3})

LEVELS = ["++", "+", "0", "-", "--"]
LEVEL_COLOURS = {"++": "#b2182b", "+": "#f4a582", "0": "#ffffff", "-": "#92c5de", "--": "#2166ac"}
EMPTY_COLOUR = "#dddddd"
BANDS = ["centre", "middle", "edge"]
TEXT_COLUMNS = {"species", "quantity", "file", "band", "level", "plane"}
PART_HEADERS = {
    "_cells": "time_s,iu,iv,u_m,v_m,band,count,mass_kg,ratio,level",
    "_normalised": "normalised_time,SI",
    "_map": "time_s,plane,species,a_m,b_m,count",
    "_rose": "time_s,angle_low_deg,angle_high_deg,share,mean_normal_force_N",
    "_mask": "u_m,v_m",
}


class Skip(Exception):
    """A file that gives no figure, with the reason."""


def csv_of(base, part=""):
    return base.parent / f"{base.name}{part}.csv"


def header(path):
    try:
        with open(path, newline="", errors="replace") as f:
            return f.readline().strip()
    except OSError:
        return ""


def table(path):
    """Columns of a CSV file by name: strings for the text columns, else floats."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0] if rows else []
    body = [r for r in rows[1:] if len(r) == len(head)]  # a row being written may be cut short
    if not body:
        raise Skip("no data rows yet")
    return {k: np.array([r[i] for r in body], dtype=str if k in TEXT_COLUMNS else float) for i, k in enumerate(head)}


def load_json(base):
    path = base.parent / f"{base.name}.json"
    if not path.exists():
        return {}
    try:
        return json.loads(path.read_text())
    except ValueError as e:
        print(f"warning: {path}: not valid JSON ({e}), ignored", file=sys.stderr)
        return {}


def last(c):
    """Rows of the last instant."""
    return c["time_s"] == c["time_s"].max()


def pm(value, error):
    return f"{value:.3g} ± {error:.2g}"


def save(fig, out, stem):
    path = out / f"{stem}.png"
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    print(f"wrote {path}")


def plot_vertical_radial(base, out):
    c = table(csv_of(base))
    ok = (c["n_large"] > 0) & (c["n_small"] > 0)
    if not ok.any():
        raise Skip("no sample holds both species")
    t, fit = c["time_s"][ok], load_json(base)
    fig, ax = plt.subplots(figsize=(7, 6))
    for k, (key, label, marker) in enumerate([("D_sv", "vertical", "o"), ("D_sr", "radial", "s")]):
        f = fit.get(key, {})
        note = f"\n(no fit: {f['message']})" if not f.get("ok") and "message" in f else ""
        ax.plot(t, c[key][ok], marker, ms=4, mfc="none", color=f"C{k}", label=f"{label} $D_{{{key[2:]}}}${note}")
        if f.get("ok"):
            t0 = fit["t0_s"]
            tt = np.linspace(t0, t.max(), 300)
            ax.plot(tt, f["D_F"] + (f["D_I"] - f["D_F"]) * np.exp(-f["k_per_s"] * (tt - t0)), color=f"C{k}",
                    label=f"fit: $D_F$ = {pm(f['D_F'], f['se_D_F'])}, $D_I$ = {pm(f['D_I'], f['se_D_I'])}, "
                          f"k = {pm(f['k_per_s'], f['se_k_per_s'])} 1/s")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set(xlabel="time (s)", ylabel="segregation index (–)", title=f"{base.name}: segregation indices")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.15))
    save(fig, out, base.name)


def plot_local_grid(base, out):
    c = table(csv_of(base))
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.5), sharey=True)
    for ax, band in zip(axes, BANDS):
        for lv in LEVELS:
            ax.plot(c["time_s"], c[f"{band}_{lv}"], color="k" if lv == "0" else LEVEL_COLOURS[lv], label=lv)
        ax.set(title=f"{band} band", xlabel="time (s)")
    axes[0].set_ylabel("share of occupied cells (–)")
    axes[-1].legend(title="level", loc="upper left", bbox_to_anchor=(1.02, 1))
    fig.suptitle(f"{base.name}: local composition levels")
    save(fig, out, base.name)


def plot_local_grid_cells(base, out):
    c = table(csv_of(base, "_cells"))
    cell = float(np.median(c["u_m"] / (c["iu"] + 0.5))) * 1000
    u, v = c["u_m"] * 1000 - cell / 2, c["v_m"] * 1000 - cell / 2  # lower-left corners, mm
    times = np.unique(c["time_s"])
    picks = times[np.unique(np.linspace(0, len(times) - 1, min(4, len(times))).round().astype(int))]
    aspect = (v.max() - v.min() + cell) / (u.max() - u.min() + cell)
    fig, axes = plt.subplots(1, len(picks), figsize=(3.3 * len(picks) + 1.5, min(8, 3.3 * aspect + 1.5)),
                             squeeze=False, sharey=True)
    styles = [(lv, LEVEL_COLOURS[lv], None) for lv in LEVELS] + [("empty", EMPTY_COLOUR, "///")]
    for ax, tp in zip(axes[0], picks):
        for lv, colour, hatch in styles:
            sel = (c["time_s"] == tp) & (c["level"] == lv)
            squares = [Rectangle((a, b), cell, cell) for a, b in zip(u[sel], v[sel])]
            ax.add_collection(PatchCollection(squares, facecolor=colour, edgecolor="0.6", lw=0.3, hatch=hatch))
        ax.set(xlim=(u.min(), u.max() + cell), ylim=(v.min(), v.max() + cell), aspect="equal",
               title=f"t = {tp:.3g} s", xlabel="u (mm)")
        ax.grid(False)
    axes[0][0].set_ylabel("v (mm)")
    handles = [Patch(facecolor=col, edgecolor="0.6", hatch=h, label=lv) for lv, col, h in styles]
    axes[0][-1].legend(handles=handles, title="level", loc="upper left", bbox_to_anchor=(1.02, 1))
    fig.suptitle(f"{base.name}: local composition, cell {cell:.3g} mm")
    save(fig, out, f"{base.name}_cells")


def plot_series(base, out, column, ylabel, title):
    """One quantity of NAME.csv over time."""
    c = table(csv_of(base))
    fig, ax = plt.subplots()
    ax.plot(c["time_s"], c[column], "o-", ms=3)
    ax.set(xlabel="time (s)", ylabel=ylabel, title=f"{base.name}: {title}")
    save(fig, out, base.name)


def plot_sampling_index(base, out):
    plot_series(base, out, "SI", "segregation index SI (–)", "sampling-region index")


def plot_force_chains(base, out):
    plot_series(base, out, "strong_contacts", "strong contacts (–)", "strong force network")


def plot_radial_area(base, out):
    plot_series(base, out, "normalised_radial_area", "normalised radial area (–)", "radial area")


def plot_sampling_normalised(base, out):
    c, j = table(csv_of(base, "_normalised")), load_json(base)
    fig, ax = plt.subplots()
    ax.plot(c["normalised_time"], c["SI"], "o-", ms=3, color="k", label="SI")
    if "mean_SI" in j:
        ax.axhline(j["mean_SI"], color="r", ls="--", label=f"mean SI = {j['mean_SI']:.3g}")
        ax.legend()
    ax.set(xlabel="normalised time (–)", ylabel="segregation index SI (–)", xlim=(0, 1),
           title=f"{base.name}: SI while the region is full")
    save(fig, out, f"{base.name}_normalised")


def plot_mixing(base, out):
    c = table(csv_of(base))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.5))
    keys = [("lacey", "Lacey index M (–)"), ("danckwerts", "Danckwerts intensity (–)"), ("rsd", "RSD (–)")]
    for size in np.unique(c["bin_size"]):
        sel = (c["bin_size"] == size) & (c["bins_used"] > 0)
        for ax, (key, _) in zip(axes, keys):
            ax.plot(c["time_s"][sel], c[key][sel], "o-", ms=3, label=f"{size * 1000:g} mm")
    for ax, (_, label) in zip(axes, keys):
        ax.set(xlabel="time (s)", ylabel=label)
    axes[0].legend(title="bin size")
    fig.suptitle(f"{base.name}: mixing indices")
    save(fig, out, base.name)


def plot_distribution(base, out):
    c = table(csv_of(base))
    times = [t for t in np.unique(c["time_s"]) if c["density_per_m"][c["time_s"] == t].any()]
    if not times:
        raise Skip("every density is zero")
    if len(times) > 4:
        times = [times[0], times[-1]]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, q in zip(axes, ["height", "radius"]):
        for k, sp in enumerate(dict.fromkeys(c["species"])):
            for tt, ls in zip(times, ["-", "--", ":", "-."]):
                sel = (c["quantity"] == q) & (c["species"] == sp) & (c["time_s"] == tt)
                mid = (c["bin_low_m"][sel] + c["bin_high_m"][sel]) * 500
                ax.plot(mid, c["density_per_m"][sel], ls, color=f"C{k}", label=f"{sp}, t = {tt:.3g} s")
        ax.set(xlabel=f"{q} (mm)", ylabel="probability density (1/m)", title=f"{base.name}: {q}")
    axes[-1].legend()
    save(fig, out, base.name)


def grid_step(values):
    """Cell size of centres at (i + 0.5) * cell."""
    d = np.diff(np.unique(values))
    d = d[d > 1e-9]
    return d.min() if len(d) else 2 * np.abs(values).min()


def plot_distribution_map(base, out):
    c = table(csv_of(base, "_map"))
    at = last(c)
    cell = grid_step(np.concatenate([c["a_m"][at], c["b_m"][at]]))
    planes, species = list(dict.fromkeys(c["plane"][at])), list(dict.fromkeys(c["species"][at]))
    fig, axes = plt.subplots(len(species), len(planes), figsize=(5 * len(planes), 4 * len(species)), squeeze=False)
    for row, sp in zip(axes, species):
        for ax, plane in zip(row, planes):
            sel = at & (c["species"] == sp) & (c["plane"] == plane)
            ia = np.round(c["a_m"][sel] / cell - 0.5).astype(int)
            ib = np.round(c["b_m"][sel] / cell - 0.5).astype(int)
            img = np.full((ib.max() - ib.min() + 1, ia.max() - ia.min() + 1), np.nan)
            img[ib - ib.min(), ia - ia.min()] = c["count"][sel]
            ea, eb = (np.arange(i.min(), i.max() + 2) * cell * 1000 for i in (ia, ib))
            ax.grid(False)
            mesh = ax.pcolormesh(ea, eb, np.ma.masked_invalid(img), cmap="viridis", vmin=0)
            fig.colorbar(mesh, ax=ax, label="particles per cell")
            ax.set(aspect="equal", xlabel=f"{plane[0]} (mm)", ylabel=f"{plane[1]} (mm)", title=f"{sp}, {plane}")
    fig.suptitle(f"{base.name}: number maps at t = {c['time_s'].max():.3g} s")
    save(fig, out, f"{base.name}_map")


def plot_contacts(base, out):
    c = table(csv_of(base))
    sel = c["particles"] > 0
    if not sel.any():
        raise Skip("no particles yet")
    t = c["time_s"][sel]
    types = [k[len("contacts_"):] for k in c if k.startswith("contacts_") and c[k][sel].any()]
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    axes[0].plot(t, c["coordination"][sel], "o-", ms=3, label="between particles")
    axes[0].plot(t, c["coordination_with_walls"][sel], "s--", ms=3, label="with walls")
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.02, 1))
    forces = []
    for k, ty in enumerate(types):
        style = dict(color=f"C{k % 10}", ls="-" if k < 10 else "--", marker="o", ms=3)
        n = c[f"contacts_{ty}"][sel]
        axes[1].plot(t, n, label=ty.replace("wall:", "wall "), **style)
        f = c[f"mean_normal_force_{ty}_N"][sel]
        forces.append(np.where((n > 0) & (f > 0), f, np.nan))
        axes[2].plot(t, forces[-1], **style)
    forces = np.concatenate([[], *forces])
    forces = forces[forces > 0]
    if forces.size and forces.max() > 100 * forces.min():
        axes[2].set_yscale("log")
    if types:
        axes[1].legend(title="contact type", loc="upper left", bbox_to_anchor=(1.02, 1))
    axes[0].set(ylabel="coordination number (–)", title=f"{base.name}: contact statistics")
    axes[1].set_ylabel("contacts (–)")
    axes[2].set(ylabel="mean normal force (N)", xlabel="time (s)")
    save(fig, out, base.name)


def plot_contacts_rose(base, out):
    c = table(csv_of(base, "_rose"))
    at = last(c)
    if not c["share"][at].any():
        raise Skip("no contacts at the last instant")
    lo, hi = np.radians(c["angle_low_deg"][at]), np.radians(c["angle_high_deg"][at])
    fig, axes = plt.subplots(1, 2, figsize=(11, 6), subplot_kw={"projection": "polar"})
    for ax, key, title, colour in [(axes[0], "share", "share of contacts (–)", "C0"),
                                   (axes[1], "mean_normal_force_N", "mean normal force (N)", "C3")]:
        ax.bar(lo, c[key][at], width=hi - lo, align="edge", color=colour, alpha=0.8, edgecolor="k", lw=0.4)
        ax.yaxis.set_major_locator(MaxNLocator(4, prune="lower"))
        ax.set_title(title, pad=20)
    fig.suptitle(f"{base.name}: contact directions at t = {c['time_s'].max():.3g} s (angle from the plane's u axis)")
    save(fig, out, f"{base.name}_rose")


def plot_trajectories(base, out):
    c = table(csv_of(base))
    ids = np.unique(c["id"])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, pid in enumerate(ids):
        sel = c["id"] == pid
        colour, x, z = f"C{k % 10}", c["x_m"][sel] * 1000, c["z_m"][sel] * 1000
        ax.plot(x, z, color=colour, lw=1, label=f"{pid:.0f} ({c['species'][sel][0]})")
        ax.plot(x[:1], z[:1], "o", color=colour, ms=4)
        bx.plot(c["time_s"][sel], z, color=colour, lw=1)
    ax.set(xlabel="x (mm)", ylabel="z (mm)", aspect="equal", title=f"{base.name}: paths (dot = start)")
    ax.set_adjustable("datalim")
    bx.set(xlabel="time (s)", ylabel="z (mm)", title=f"{base.name}: height")
    if len(ids) <= 12:
        ax.legend(title="id (species)", fontsize=8)
    save(fig, out, base.name)


def plot_annuli(base, out):
    c = table(csv_of(base))
    at = last(c)
    mid = (c["r_inner_m"][at] + c["r_outer_m"][at]) * 500
    species = [k[len("profile_"):] for k in c if k.startswith("profile_")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, sp in enumerate(species):
        axes[0].plot(mid, c[f"profile_{sp}"][at], "o-", ms=4, color=f"C{k}", label=sp)
        axes[1].plot(mid, c[f"volume_share_{sp}"][at], "o-", ms=4, color=f"C{k}", label=sp)
    axes[0].set(xlabel="annulus mid radius (mm)", ylabel="share of the species' volume (–)",
                title=f"{base.name}: radial profiles")
    axes[1].set(xlabel="annulus mid radius (mm)", ylabel="volume share in the annulus (–)",
                title=f"t = {c['time_s'].max():.3g} s")
    axes[0].legend()
    save(fig, out, base.name)


def plot_flowing_layer(base, out):
    c, j = table(csv_of(base)), load_json(base)
    names = [k[len("layer_count_"):] for k in c if k.startswith("layer_count_")]
    t = c["time_s"]
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for k, sp in enumerate(names):
        ax.plot(t, np.where(c[f"layer_count_{sp}"] > 0, c[f"mean_speed_{sp}_m_s"], np.nan), "o-", ms=3,
                color=f"C{k}", label=sp)
    both = np.all([c[f"layer_count_{sp}"] > 0 for sp in names], axis=0)
    bx.plot(t[both], c["difference_m_s"][both], "o-", ms=3, color="k")
    bx.axhline(0, color="0.5", lw=0.8)
    ax.legend()
    title = f"{base.name}: flowing layer"
    if "share_first_faster" in j:
        title += (f"\n{names[0]} faster in {100 * j['share_first_faster']:.0f}% of {j['samples_with_both']} samples;"
                  f" mean difference {pm(j['mean_difference_m_s'], j['spread_m_s'])} m/s")
    ax.set_title(title, fontsize=10)
    ax.set_ylabel("mean speed (m/s)")
    bx.set(xlabel="time (s)", ylabel=f"{names[0]} − {names[1]} (m/s)")
    save(fig, out, base.name)


def plot_discharge(base, out):
    c = table(csv_of(base))
    m = c["discharged_mass_kg"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    ax.plot(c["time_s"][1:], c["mass_flow_kg_s"][1:], "o-", ms=3)  # the first sample has no interval
    ax.set(xlabel="time (s)", ylabel="mass flow rate (kg/s)", title=f"{base.name}: discharge rate")
    flowed = np.diff(m, prepend=0.0) > 0
    bx.plot(m[m > 0], c["fines_fraction_cumulative"][m > 0], "-", color="k", label="cumulative")
    bx.plot(m[flowed], c["fines_fraction_interval"][flowed], "o", ms=3, color="C1", label="per interval")
    bx.set(xlabel="discharged mass (kg)", ylabel="fines mass fraction (–)", title=f"{base.name}: fines")
    bx.legend()
    save(fig, out, base.name)


def plot_region_count(base, out):
    c = table(csv_of(base))
    species = [k[len("count_"):] for k in c if k.startswith("count_")]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, name in enumerate(species):
        ax.plot(c["time_s"], c[f"count_{name}"], "o-", ms=3, color=f"C{k}", label=name)
        bx.plot(c["time_s"], c[f"mass_{name}_kg"], "o-", ms=3, color=f"C{k}", label=name)
    ax.set(xlabel="time (s)", ylabel="particles in the region", title=f"{base.name}: count")
    bx.set(xlabel="time (s)", ylabel="mass in the region (kg)", title=f"{base.name}: mass")
    ax.legend()
    save(fig, out, base.name)


# How the header of a probe's NAME.csv begins, and the probe's figures (file part, function).
KINDS = [
    ("time_s,h_large_m,h_small_m,", [("", plot_vertical_radial)]),
    ("time_s,reference_fraction,centre_", [("", plot_local_grid), ("_cells", plot_local_grid_cells)]),
    ("time_s,mass_kg,fraction,SI", [("", plot_sampling_index), ("_normalised", plot_sampling_normalised)]),
    ("time_s,bin_size,bins_used,", [("", plot_mixing)]),
    ("time_s,species,quantity,bin_low_m,", [("", plot_distribution), ("_map", plot_distribution_map)]),
    ("time_s,particles,pair_contacts,", [("", plot_contacts), ("_rose", plot_contacts_rose)]),
    ("time_s,file,contacts,strong_contacts,", [("", plot_force_chains)]),
    ("time_s,id,species,x_m,", [("", plot_trajectories)]),
    ("time_s,annulus,r_inner_m,r_outer_m,", [("", plot_annuli)]),
    ("time_s,normalised_radial_area", [("", plot_radial_area)]),
    ("time_s,layer_count_", [("", plot_flowing_layer)]),
    ("time_s,discharged_mass_kg,mass_flow_kg_s,", [("", plot_discharge)]),
    ("time_s,count,mass_kg", [("", plot_region_count)]),
] + plot_continuum.KINDS


def plot_folder(src, dst):
    """Draws the figures of the probes in src into dst; returns how many probe files it found."""
    found = 0
    for path in sorted(src.glob("*.csv")):
        if path.name == "timeseries.csv":
            continue
        head = header(path)
        figures = next((f for start, f in KINDS if head.startswith(start)), None)
        if figures is None:
            if head not in PART_HEADERS.values():
                print(f"warning: {path}: not a demix probe file, skipped", file=sys.stderr)
            continue
        found += 1
        dst.mkdir(parents=True, exist_ok=True)
        base = path.with_name(path.name[:-len(".csv")])
        for part, draw in figures:
            part_path = csv_of(base, part)
            if part and not (part_path.exists() and header(part_path) == PART_HEADERS[part]):
                continue
            try:
                draw(base, dst)
            except Exception as e:  # one bad file must not stop the others
                plt.close("all")
                reason = str(e) if isinstance(e, Skip) else f"{type(e).__name__}: {e}"
                print(f"warning: {part_path}: {reason}; no figure", file=sys.stderr)
    return found


def main(argv):
    if len(argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    d = Path(argv[1])
    sources = [d / s for s in ("probes", "analysis") if (d / s).is_dir()] or [d]
    out = Path(argv[2]) if len(argv) == 3 else None
    found = 0
    for src in sources:
        dst = src if out is None else out / src.name if len(sources) > 1 else out
        found += plot_folder(src, dst)
    if not found:
        print(f"demix_plot: no probe files (NAME.csv written by a demix probe) in {', '.join(map(str, sources))}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
