#!/usr/bin/python3
"""Figures of the continuum models and coarse-grained fields (docs/continuum.md).

demix_plot.py calls the functions in KINDS for the files it finds by their
header; run alone it draws one figure from several fit folders:

  plot_continuum.py compare OUT.png FIT_DIR [FIT_DIR ...]
      a panel per data set of each fit (the fit, then its predictions):
      the data as markers, the model as lines, the fitted values in the title

Figures by file:
  coarse_grain probe NAME.csv   NAME.png: solid fraction, first species' share,
                                speed with flow arrows and shear rate, last window
  demix fit points.csv          points.png: data against model, one panel per set
  demix solve fields.csv        fields.png: solid fraction and each species' share, last instant
  demix solve discharge.csv     discharge.png: each species' share of the stream
  demix solve annuli.csv        annuli.png: each species' share by annulus, last instant
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MARKERS = ["o", "s", "^", "D", "v", "P"]
TEXT = {"set", "observable", "species"}


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], [r for r in rows[1:] if len(r) == len(rows[0])]
    if not body:
        raise ValueError(f"{path}: no data rows")
    return {k: np.array([r[i] for r in body], dtype=str if k in TEXT else float) for i, k in enumerate(head)}


def save(fig, out, stem):
    path = Path(out) / f"{stem}.png"
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    print(f"wrote {path}")


def grid_image(ax, x, z, v, title, cmap="viridis", vmin=None, vmax=None):
    xs, zs = np.unique(x), np.unique(z)
    img = np.full((len(zs), len(xs)), np.nan)
    ix, iz = np.searchsorted(xs, x), np.searchsorted(zs, z)
    img[iz, ix] = v
    dx = xs[1] - xs[0] if len(xs) > 1 else 1.0
    dz = zs[1] - zs[0] if len(zs) > 1 else 1.0
    extent = [(xs[0] - dx / 2) * 1e3, (xs[-1] + dx / 2) * 1e3, (zs[0] - dz / 2) * 1e3, (zs[-1] + dz / 2) * 1e3]
    im = ax.imshow(img, origin="lower", extent=extent, cmap=cmap, vmin=vmin, vmax=vmax, aspect="equal")
    ax.set_title(title, fontsize=10)
    plt.colorbar(im, ax=ax, shrink=0.8)
    return xs, zs, img


def plot_coarse_grain(base, out):
    c = read(f"{base}.csv")
    last = c["time_start_s"] == c["time_start_s"].max()
    rings = "r_m" in c
    x = c["r_m" if rings else "u_m"][last]
    # The two resolved axes of a Cartesian grid: those with more than one value.
    if rings:
        z = c["z_m"][last]
        vel = (c["velocity_r_m_s"][last], c["velocity_z_m_s"][last])
        labels = ("r (mm)", "z (mm)")
    else:
        axes = [a for a in ("u", "v", "w") if len(np.unique(c[f"{a}_m"][last])) > 1] or ["u", "w"]
        a0, a1 = (axes + ["w"])[:2] if len(axes) > 1 else ("u", axes[0])
        x, z = c[f"{a0}_m"][last], c[f"{a1}_m"][last]
        vel = (c[f"velocity_{a0}_m_s"][last], c[f"velocity_{a1}_m_s"][last])
        labels = (f"{a0} (mm)", f"{a1} (mm)")
    phi = c["solid_fraction"][last]
    species = [k[len("fraction_"):] for k in c if k.startswith("fraction_")]
    fig, axs = plt.subplots(2, 2, figsize=(11, 9))
    grid_image(axs[0, 0], x, z, phi, "solid fraction")
    if species:
        grid_image(axs[0, 1], x, z, np.where(phi > 0.05, c[f"fraction_{species[0]}"][last], np.nan),
                   f"share of {species[0]}", cmap="coolwarm", vmin=0, vmax=1)
    speed = np.hypot(*vel)
    grid_image(axs[1, 0], x, z, np.where(phi > 0.05, speed, np.nan), "speed (m/s)", cmap="magma")
    moving = (phi > 0.05) & np.isfinite(speed)
    # Arrows on every second cell along each axis.
    xs, zs = np.unique(x), np.unique(z)
    every = moving & (np.searchsorted(xs, x) % 2 == 0) & (np.searchsorted(zs, z) % 2 == 0)
    axs[1, 0].quiver(x[every] * 1e3, z[every] * 1e3, vel[0][every], vel[1][every], color="w", width=0.004)
    grid_image(axs[1, 1], x, z, np.where(phi > 0.05, c["shear_rate_1_s"][last], np.nan), "shear rate (1/s)",
               cmap="magma")
    for ax in axs.flat:
        ax.set(xlabel=labels[0], ylabel=labels[1])
    t0, t1 = c["time_start_s"][last][0], c["time_end_s"][last][0]
    fig.suptitle(f"{Path(base).name}: coarse-grained fields, {t0:.3g} to {t1:.3g} s ({int(c['samples'][last][0])} samples)")
    save(fig, out, Path(base).name)


SYMBOLS = {"velocity": "u", "shear_coefficient": "S", "diffusion": "D", "diffusion_shear": "k",
           "nedderman_tuzun_B": "B"}


def parameter_text(p):
    """'S[large/small] = 0.83 ± 0.12 mm': lengths in mm, velocities in mm/s."""
    name = SYMBOLS.get(p["name"], p["name"]) + p["label"][len(p["name"]):]
    unit, factor = {"m": ("mm", 1e3), "m/s": ("mm/s", 1e3), "m^2/s": ("mm²/s", 1e6)}.get(p["unit"], ("", 1.0))
    return f"{name} = {p['value'] * factor:.3g} ± {p['standard_error'] * factor:.2g} {unit}".rstrip()


def fit_title(fit_json):
    j = json.loads(Path(fit_json).read_text())
    parts = [parameter_text(p) for p in j.get("parameters", [])]
    lines = ["; ".join(parts[k:k + 2]) for k in range(0, len(parts), 2)]
    return "\n".join(lines), j.get("goodness", {}), j


def draw_sets(axes, points_csv, fit_json, label_prefix=""):
    """One panel per set (the fit, then its predictions)."""
    c = read(points_csv)
    params, g, j = fit_title(fit_json)
    sets = list(dict.fromkeys(c["set"]))
    predictions = {p["name"]: p for p in j.get("predictions", [])}
    for ax, s in zip(axes, sets):
        sel = c["set"] == s
        kind = c["observable"][sel][0]
        scale, xlabel = (1e3, "distance from the drum axis (mm)") if kind == "annuli" else (
            (1.0, "discharged mass (kg)") if kind == "discharge" else (1e3, "height (mm)"))
        for k, sp in enumerate(dict.fromkeys(c["species"][sel])):
            m = sel & (c["species"] == sp)
            x = c["x"][m] * scale
            colour = f"C{k}"
            ax.errorbar(x, c["data"][m], yerr=c["data_spread"][m] if c["data_spread"][m].any() else None,
                        fmt=MARKERS[k % len(MARKERS)], ms=5, mfc="none", color=colour, capsize=2, elinewidth=0.6,
                        label=f"{sp}: DEM")
            ax.plot(x, c["model"][m], "-", color=colour, lw=1.8, label=f"{sp}: continuum")
        if s == "fit":
            title = f"{label_prefix}fit: RMS {g.get('rms', 0):.3f}, R² {g.get('r_squared', 0):.2f}\n{params}"
        else:
            p = predictions.get(s, {})
            title = f"{label_prefix}prediction '{s}': RMS {p.get('rms', 0):.3f}"
        ax.set_title(title, fontsize=9)
        ax.set(xlabel=xlabel, ylabel="share of the solid volume (–)" if kind != "discharge" else "share of the stream's mass (–)")
        ax.legend(fontsize=8)
    return len(sets)


def plot_fit_points(base, out):
    base = Path(base)
    fit_json = base.parent / "fit.json"
    if not fit_json.exists():
        raise ValueError("no fit.json beside points.csv")
    sets = list(dict.fromkeys(read(f"{base}.csv")["set"]))
    fig, axes = plt.subplots(1, len(sets), figsize=(6.5 * len(sets), 5), squeeze=False)
    draw_sets(axes[0], f"{base}.csv", fit_json)
    save(fig, out, base.name)


def plot_model_fields(base, out):
    c = read(f"{base}.csv")
    last = c["time_s"] == c["time_s"].max()
    x = c["r_m" if "r_m" in c else "x_m"][last]
    z = c["z_m"][last]
    species = [k[len("fraction_"):] for k in c if k.startswith("fraction_")]
    fig, axes = plt.subplots(1, 1 + len(species), figsize=(5 * (1 + len(species)), 4.8), squeeze=False)
    phi = c["solid_fraction"][last]
    grid_image(axes[0][0], x, z, phi, "solid fraction")
    for k, sp in enumerate(species):
        grid_image(axes[0][k + 1], x, z, np.where(phi > 1e-3, c[f"fraction_{sp}"][last], np.nan), f"share of {sp}",
                   cmap="coolwarm", vmin=0, vmax=1)
    for ax in axes[0]:
        ax.set(xlabel="r (mm)" if "r_m" in c else "x (mm)", ylabel="z (mm)")
    fig.suptitle(f"continuum model at t = {c['time_s'].max():.3g} s")
    save(fig, out, Path(base).name)


def plot_model_discharge(base, out):
    c = read(f"{base}.csv")
    mass = c.get("discharged_mass_kg", c["discharged_volume_m3"])
    fig, ax = plt.subplots()
    for k, key in enumerate(k for k in c if k.endswith("_cumulative")):
        ax.plot(mass, c[key], "-", color=f"C{k}", label=key[len("fraction_"):-len("_cumulative")])
    ax.set(xlabel="discharged mass (kg)" if "discharged_mass_kg" in c else "discharged volume (m³)",
           ylabel="share of the discharged stream, cumulative (–)", title="continuum model: discharged stream")
    ax.legend()
    save(fig, out, Path(base).name)


def plot_model_annuli(base, out):
    c = read(f"{base}.csv")
    last = c["time_s"] == c["time_s"].max()
    mid = (c["r_inner_m"][last] + c["r_outer_m"][last]) * 500
    fig, ax = plt.subplots()
    for k, key in enumerate(k for k in c if k.startswith("share_")):
        ax.plot(mid, c[key][last], "-", marker=MARKERS[k % len(MARKERS)], ms=4, color=f"C{k}", label=key[6:])
    ax.set(xlabel="annulus mid radius (mm)", ylabel="share of the solid volume (–)",
           title=f"continuum model: annuli at t = {c['time_s'].max():.3g} s")
    ax.legend()
    save(fig, out, Path(base).name)


# How the header of a file begins, and its figures (file part, function): demix_plot.py's KINDS.
KINDS = [
    ("time_start_s,time_end_s,samples,", [("", plot_coarse_grain)]),
    ("set,observable,species,x,data,", [("", plot_fit_points)]),
    ("time_s,i,k,", [("", plot_model_fields)]),
    ("time_s,discharged_volume_m3", [("", plot_model_discharge)]),
    ("time_s,r_inner_m,r_outer_m,share_", [("", plot_model_annuli)]),
]


def compare(out_png, fit_dirs, titles=None):
    panels = [len(dict.fromkeys(read(Path(d) / "points.csv")["set"])) for d in fit_dirs]
    fig, axes = plt.subplots(1, sum(panels), figsize=(6.5 * sum(panels), 5.2), squeeze=False)
    at = 0
    for k, d in enumerate(fit_dirs):
        prefix = f"{titles[k]}: " if titles else ""
        at += draw_sets(axes[0][at:at + panels[k]], Path(d) / "points.csv", Path(d) / "fit.json", prefix)
    fig.tight_layout()
    fig.savefig(out_png, dpi=130)
    plt.close(fig)
    print(f"wrote {out_png}")


def main(argv):
    if len(argv) < 4 or argv[1] != "compare":
        print(__doc__, file=sys.stderr)
        return 2
    dirs, titles = [], []
    for a in argv[3:]:
        d, _, t = a.partition("=")
        dirs.append(d)
        titles.append(t or Path(d).name)
    compare(argv[2], dirs, titles)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
