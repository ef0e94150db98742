#!/usr/bin/python3
"""Water entry of a rigid cylinder (cases/water_entry, seed section 5.2): gathers the runs of the
fine, multi-resolution and coarse models made by `fsi run`, writes for each model
OUT/<model>/timeseries.csv (t since impact, depth, force_z) and OUT/<model>/summary.json
(wall_time_s, cpu_time_s, n_particles, depth_rmse_over_D against the BEM curve,
depth_rmse_vs_fine_over_D, depth_max_abs_vs_fine_over_D), OUT/summary.json (all models and
the fine/multi and fine/adaptive cost ratios), a PNG of depth/D against t sqrt(g/D) with the references, and
prints a Markdown table. Runs made with fluid_mps's output.analysis = "water_entry" also get the
depth measured from the free surface the body met (the fluid's water_entry_surface): its offset
from the case's surface_z, the RMSEs from it, and the body's speed there.

    scripts/water_entry_report.py out/water_entry [--png cases/water_entry/water_entry_depth.png]

OUT/<model> is the --out folder of `fsi run cases/water_entry/<model>.toml`; missing models are
left out. Errors are RMSEs over the common time range on 400 uniform points, in units of D,
the method structure_rigid's summary uses (structure_rigid/water_entry.cc).
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np

MODELS = ["fine", "multi", "adaptive", "coarse"]
LABELS = {"fine": "fine", "multi": "multi-resolution", "adaptive": "adaptive",
          "coarse": "coarse"}


def label(m, fluid):
    """The model's name and its particle spacings from the fluid's summary (mm)."""
    sp = fluid.get("spacings_m") or []
    mm = "/".join(f"{1000 * v:g}" for v in sp)
    return f"{LABELS[m]} ({mm} mm)" if mm else LABELS[m]
HERE = os.path.dirname(os.path.abspath(__file__))
REF_DIR = os.path.normpath(os.path.join(HERE, "..", "reference", "water_entry"))
REFS = [("BEM (Sun & Faltinsen 2006)", "sun2018_rho1000_BEM_SunFaltinsen.csv", 0),
        ("delta+SPH (Sun et al. 2018)", "sun2018_rho1000_deltaplusSPH_D_dx200.csv", 1)]


def fail(msg):
    sys.exit("water_entry_report: error: " + msg)


def read_ref(name, skip):
    path = os.path.join(REF_DIR, name)
    try:
        a = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)[skip:]
    except OSError as e:
        fail(f"{path}: {e}")
    a = a[np.argsort(a[:, 0], kind="stable")]
    keep = np.concatenate([[True], np.diff(a[:, 0]) > 0])
    return a[keep]


def read_run(folder):
    """(x = t sqrt(g/D), y = depth/D) after impact, the raw columns, and both summaries."""
    we = os.path.join(folder, "structure", "water_entry.csv")
    with open(we) as f:
        rows = list(csv.DictReader(f))
    cols = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    ok = np.isfinite(cols["t"]) & (cols["t"] >= 0)
    with open(os.path.join(folder, "fluid", "summary.json")) as f:
        fluid = json.load(f)
    with open(os.path.join(folder, "structure", "summary.json")) as f:
        structure = json.load(f)
    x, y = cols["t_sqrt_g_over_D"][ok], cols["depth_over_D"][ok]
    x, y = np.concatenate([[0.0], x]), np.concatenate([[0.0], y])  # depth 0 at impact
    keep = np.concatenate([[True], np.diff(x) > 0])
    return x[keep], y[keep], cols, fluid, structure


def local_curve(cols, fluid, structure):
    """The depth measured from the free surface the body met (fluid_mps output.analysis =
    "water_entry": water_entry_surface in the fluid's summary) instead of the case's nominal
    surface_z, and the time from the moment the lowest point reached it; None without it.
    A weakly compressible column settles below its filled level and a multi-resolution tank
    moves water between its levels (fluid_mps/include/mps/entry_surface_probe.hpp)."""
    ws, we = fluid.get("water_entry_surface"), structure.get("water_entry", {})
    if not ws or not ws.get("contacted") or "impact_time_s" not in we:
        return None
    offset = we["surface_z_m"] - ws["surface_z_m"]  # > 0: the water is lower than nominal
    D = we["diameter_m"]
    scale = we["t_sqrt_g_over_D_end"] / we["time_since_impact_s"]  # sqrt(g / D)
    ok = np.isfinite(cols["t"])
    t = cols["t"][ok] + we["impact_time_s"] - ws["contact_time_s"]
    d = cols["depth"][ok] - offset
    keep = t > 0
    x = np.concatenate([[0.0], t[keep] * scale])
    y = np.concatenate([[0.0], d[keep] / D])
    keep = np.concatenate([[True], np.diff(x) > 0])
    # The body's speed when it met that surface (the references enter at 2.955 m/s).
    v = float(np.interp(0.0, t, cols["vz"][ok])) if "vz" in cols else None
    return x[keep], y[keep], offset / D, v


def compare(a, b, samples=400):
    lo, hi = max(a[0][0], b[0][0]), min(a[0][-1], b[0][-1])
    if not hi > lo:
        return None
    x = np.linspace(lo, hi, samples)
    d = np.interp(x, a[0], a[1]) - np.interp(x, b[0], b[1])
    return {"rmse": float(np.sqrt(np.mean(d * d))), "max_abs": float(np.max(np.abs(d))),
            "range": [float(lo), float(hi)]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="folder holding fine/, multi/, adaptive/, coarse/ (fsi run --out "
                    "folders)")
    ap.add_argument("--png", help="PNG path (default OUT/water_entry_depth.png)")
    args = ap.parse_args()
    runs = {}
    for m in MODELS:
        d = os.path.join(args.out, m)
        if os.path.exists(os.path.join(d, "structure", "water_entry.csv")):
            try:
                runs[m] = read_run(d)
            except (OSError, KeyError, ValueError, IndexError) as e:
                fail(f"{d}: {e}")
    if not runs:
        fail(f"{args.out}: no fine/, multi/, adaptive/ or coarse/ run with structure/water_entry.csv")
    refs = [(n, read_ref(f, s)) for n, f, s in REFS]
    bem = (refs[0][1][:, 0], refs[0][1][:, 1])

    top = {"models": {}}
    local = {}
    for m, (x, y, cols, fluid, structure) in runs.items():
        s = {"model": m, "status": fluid.get("status"),
             "wall_time_s": fluid["wall_time_s"], "cpu_time_s": fluid.get("cpu_time_s"),
             "steps": fluid["steps"], "n_particles": fluid["n_particles"],
             "particles_per_level": fluid.get("particles_per_level"),
             "n_ghost_cells": fluid["n_ghost_cells"],
             "impact_velocity_m_s": structure["water_entry"].get("impact_velocity_m_s"),
             "t_sqrt_g_over_D_end": float(x[-1]), "final_depth_over_D": float(y[-1])}
        e = compare((x, y), bem)
        s["depth_rmse_over_D"] = e["rmse"] if e else None
        s["depth_max_abs_over_D"] = e["max_abs"] if e else None
        s["bem_range_t_sqrt_g_over_D"] = e["range"] if e else None
        for n, r in refs[1:]:
            e2 = compare((x, y), (r[:, 0], r[:, 1]))
            s["depth_rmse_over_D_" + n.split()[0]] = e2["rmse"] if e2 else None
        if m != "fine" and "fine" in runs:
            e = compare((x, y), runs["fine"][:2])
            s["depth_rmse_vs_fine_over_D"] = e["rmse"] if e else None
            s["depth_max_abs_vs_fine_over_D"] = e["max_abs"] if e else None
        lc = local_curve(cols, fluid, structure)
        if lc:
            local[m] = lc
            s["surface_offset_over_D"] = lc[2]
            e = compare(lc[:2], bem)
            s["depth_rmse_local_surface_over_D"] = e["rmse"] if e else None
            for n, r in refs[1:]:
                e2 = compare(lc[:2], (r[:, 0], r[:, 1]))
                s["depth_rmse_local_surface_over_D_" + n.split()[0]] = e2["rmse"] if e2 else None
            s["final_depth_local_surface_over_D"] = float(lc[1][-1])
            s["contact_velocity_m_s"] = lc[3]
        pen = fluid.get("penetration", {})
        s["max_particles_inside_cylinder"] = pen.get("max_particles_inside")
        top["models"][m] = s
        with open(os.path.join(args.out, m, "summary.json"), "w") as f:
            json.dump(s, f, indent=2)
        with open(os.path.join(args.out, m, "timeseries.csv"), "w") as f:
            f.write("t,depth,force_z\n")
            for t, d, fz in zip(cols["t"], cols["depth"], cols["force_z"]):
                if math.isfinite(t):
                    f.write(f"{t:.9g},{d:.9g},{fz:.9g}\n")
    # Against the fine model, each from the surface it met (the models' columns settle to
    # slightly different levels: their surface lattices differ).
    for m in runs:
        if m != "fine" and m in local and "fine" in local:
            e = compare(local[m][:2], local["fine"][:2])
            s = top["models"][m]
            s["depth_rmse_vs_fine_local_surface_over_D"] = e["rmse"] if e else None
            s["depth_max_abs_vs_fine_local_surface_over_D"] = e["max_abs"] if e else None
            with open(os.path.join(args.out, m, "summary.json"), "w") as f:
                json.dump(s, f, indent=2)
    for m in ("multi", "adaptive"):
        if "fine" in runs and m in runs:
            fm, mm = top["models"]["fine"], top["models"][m]
            top[f"fine_over_{m}_wall_time"] = fm["wall_time_s"] / mm["wall_time_s"]
            if fm["cpu_time_s"] and mm["cpu_time_s"]:
                top[f"fine_over_{m}_cpu_time"] = fm["cpu_time_s"] / mm["cpu_time_s"]
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(top, f, indent=2)

    # ---- the PNG ----
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 5))
    # The fine curve wide and pale beneath the dashed multi-resolution one (they overlap).
    styles = {"fine": ("tab:green", "-", 4.0, 0.5), "multi": ("tab:purple", "--", 1.6, 1.0),
              "adaptive": ("tab:orange", "-.", 1.6, 1.0), "coarse": ("tab:red", "-", 1.6, 1.0)}
    for m in MODELS:
        if m in runs:
            c, ls, lw, al = styles[m]
            name = label(m, runs[m][3])
            ax.plot(runs[m][0], runs[m][1], color=c, ls=ls, lw=lw, alpha=al, label=name)
            if m in local:
                ax.plot(local[m][0], local[m][1], color=c, ls=":", lw=1.6,
                        label=name + ", from the surface it met")
    ax.plot(refs[0][1][:, 0], refs[0][1][:, 1], "ks", ms=5, mfc="none", label=refs[0][0])
    ax.plot(refs[1][1][:, 0], refs[1][1][:, 1], "b^", ms=4, mfc="none", label=refs[1][0])
    floor = None
    for m in MODELS:
        if m in runs:
            w = runs[m][4]["water_entry"]
            floor = w["surface_z_m"] / w["diameter_m"]  # the tank floor is at z = 0
            break
    if floor:
        ax.axhline(floor, color="0.4", ls="--", lw=1)
        ax.text(1.98, floor + 0.04, f"tank floor ({floor:.2f} D below the surface)", fontsize=8,
                color="0.3", ha="right")
    ax.set_xlabel(r"$t\,\sqrt{g/D}$ (time since impact)")
    ax.set_ylabel("penetration depth / D")
    # cases/water_entry_2d is a plane scene (summary.json "dimension": 2), cases/water_entry a slab.
    plane = any(r[3].get("dimension") == 2 for r in runs.values())
    ax.set_title("Water entry of a cylinder, D = 0.11 m, V = 2.955 m/s ("
                 + ("2-D, per metre of depth" if plane else "3-D slab, 2-D refs") + ")")
    ax.set_xlim(0, 2.0)
    ax.set_ylim(0, 3.0)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=9)
    png = args.png or os.path.join(args.out, "water_entry_depth.png")
    fig.tight_layout()
    fig.savefig(png, dpi=120)

    # ---- the table ----
    def f(v, fmt):
        return "-" if v is None else fmt % v
    print("| model | particles | wall time (s) | CPU time (s) | depth RMSE vs BEM / D | "
          "max abs vs BEM / D | RMSE vs fine / D | max abs vs fine / D | surface offset / D | "
          "RMSE vs BEM from the surface met / D | RMSE vs fine from the surfaces met / D | "
          "speed there (m/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for m in MODELS:
        if m in top["models"]:
            s = top["models"][m]
            print(f"| {m} | {s['n_particles']:,} | {f(s['wall_time_s'], '%.0f')} | "
                  f"{f(s['cpu_time_s'], '%.0f')} | {f(s['depth_rmse_over_D'], '%.3f')} | "
                  f"{f(s['depth_max_abs_over_D'], '%.3f')} | "
                  f"{f(s.get('depth_rmse_vs_fine_over_D'), '%.3f')} | "
                  f"{f(s.get('depth_max_abs_vs_fine_over_D'), '%.3f')} | "
                  f"{f(s.get('surface_offset_over_D'), '%.3f')} | "
                  f"{f(s.get('depth_rmse_local_surface_over_D'), '%.3f')} | "
                  f"{f(s.get('depth_rmse_vs_fine_local_surface_over_D'), '%.3f')} | "
                  f"{f(s.get('contact_velocity_m_s'), '%.3f')} |")
    for k in ("fine_over_multi_wall_time", "fine_over_multi_cpu_time",
              "fine_over_adaptive_wall_time", "fine_over_adaptive_cpu_time"):
        if k in top:
            print(f"{k}: {top[k]:.2f}")
    print(f"PNG: {png}")


if __name__ == "__main__":
    main()
