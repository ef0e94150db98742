#!/usr/bin/python3
"""Scene tool of cases/dam_break_elastic (seed section 5.3): after `fsi run`, gathers what the
fluid and the structure wrote into the figures of the scene.

    scripts/dam_break_elastic_report.py OUT [--single OUT_SINGLE] [--run LABEL=DIR ...]
                                           [--no-snapshots]

OUT is an `fsi run` output folder (OUT/fluid, OUT/structure). Writes into OUT:
  timeseries.csv   t, tip_dx (x-displacement of the plate's top-left edge at mid-depth, the
                   structure's watch point "tip"), tip_dz, and the total fluid force on the plate
                   (the fluid's force_structure_*, at the structure's rows)
  summary.json     wall_time_s, n_particles, tip_dx_peak_m, tip_dx_peak_time_s, RMSE of tip_dx
                   against Meduri et al. (2018) and Ryzhakov et al. (2010) over 0-1 s (within
                   the simulated range), against the single-resolution run (--single) and the
                   speed-up, the published band, the fluid's penetration count
  tip_dx.png       tip_dx(t) against the references (and --single / --run curves)
  snapshots.png    particles at mid-depth coloured by pressure with the deformed plate, at
                   t = 0.12, 0.36, 0.60, 0.84 s (seed Fig. 16), where frames exist
(`fsi run` itself writes OUT/scene.xdmf, the particles and the plate for ParaView:
docs/output.md.) A run that stopped early (status != "ok", or stopped by a signal) is reported as far as it got:
summary.json says "complete": false and the time reached.

The references are 2D simulations (PFEM-FEM, FEM-ALE); this scene is 3D with the plate
spanning the tank's depth, so a 3D run differs from them by its free-slip front/back walls only
in so far as the flow is not uniform across the depth.
"""
import argparse
import json
import math
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.normpath(os.path.join(HERE, "..", "reference", "dam_break_elastic",
                                          "meduri2018_ryzhakov2010_2D.tsv"))
# Published peaks of this benchmark (reference/SOURCES.md).
BAND_PEAK_M = (0.041, 0.049)
BAND_TIME_S = (0.23, 0.255)
SNAPSHOT_TIMES = (0.12, 0.36, 0.60, 0.84)
L = 0.146


def read_csv(path):
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return None
    with open(path) as f:
        header = f.readline().strip().split(",")
    if os.path.getsize(path) <= len(",".join(header)) + 1:
        return {h: np.zeros(0) for h in header}
    d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: d[:, k] for k, h in enumerate(header)}


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_reference(path=REFERENCE):
    rows = []
    with open(path) as f:
        f.readline()  # header: x, Meduri et al., Ryzhakov et al.
        for line in f:
            p = line.split()
            if len(p) >= 3:
                rows.append([float(v) for v in p[:3]])
    r = np.array(sorted(rows))
    return {"t": r[:, 0], "meduri": r[:, 1], "ryzhakov": r[:, 2]}


class Run:
    """One `fsi run` folder: the structure's tip history, the fluid's force and figures."""

    def __init__(self, out):
        self.out = out
        self.st = read_csv(os.path.join(out, "structure", "timeseries.csv"))
        self.fl = read_csv(os.path.join(out, "fluid", "timeseries.csv"))
        self.fs = read_json(os.path.join(out, "fluid", "summary.json")) or {}
        self.ss = read_json(os.path.join(out, "structure", "summary.json")) or {}
        # OUT/summary.json is the launcher's (program "fsi": exit codes, end-to-end wall time)
        # until this tool rewrites it with the scene's figures, keeping the launcher's inside.
        top = read_json(os.path.join(out, "summary.json")) or {}
        self.launcher = top if top.get("program") == "fsi" else top.get("launcher", {})
        if self.st is None or "tip_ux" not in self.st:
            sys.exit(f"dam_break_elastic_report: {out}/structure/timeseries.csv has no tip_ux "
                     "column (is it an fsi run of cases/dam_break_elastic?)")
        self.t = self.st["t"]
        self.dx = self.st["tip_ux"]
        self.dz = self.st["tip_uz"]

    def wall_time(self):
        """End to end (fsi run: both processes, start-up included), else the fluid's."""
        return self.launcher.get("wall_time_s", self.fs.get("wall_time_s"))

    def cpu_time(self):
        """The fluid process's CPU seconds: the cost that other jobs on a shared machine do not
        inflate (the structure's process is a small part: see structure/summary.json)."""
        return self.fs.get("cpu_time_s")

    def complete(self):
        return self.fs.get("status") == "ok"

    def peak(self):
        if len(self.t) == 0:
            return float("nan"), float("nan")
        k = int(np.argmax(self.dx))
        return float(self.dx[k]), float(self.t[k])

    def force(self):
        """The fluid's total force on the plate at the structure's times."""
        if self.fl is None or "force_structure_x" not in self.fl or len(self.fl["t"]) == 0:
            return None
        return [np.interp(self.t, self.fl["t"], self.fl["force_structure_" + a]) for a in "xyz"]


def rmse(t, y, tr, yr, t_max=1.0):
    """RMSE of y(t) against (tr, yr) at the reference times inside the simulated range."""
    if len(t) < 2:
        return float("nan"), 0, [0.0, 0.0]
    m = (tr >= t[0]) & (tr <= min(t[-1], t_max))
    if not m.any():
        return float("nan"), 0, [0.0, 0.0]
    e = np.interp(tr[m], t, y) - yr[m]
    return float(np.sqrt(np.mean(e * e))), int(m.sum()), [float(tr[m][0]), float(tr[m][-1])]


# The phases of the scene for the comparison between runs: the impact and the first peak, the slow
# return, the swing back after the wave reflected from the right wall returns.
PHASES_S = ((0.0, 0.3), (0.3, 0.6), (0.6, 1.0))


def rmse_between(a, b, t_max=1.0, t_min=None):
    """RMSE between two runs' tip_dx over their common range (at the rows of run a), from t_min
    (inclusive) to t_max (exclusive when t_min is given, so that phases do not share a row)."""
    hi = min(a.t[-1], b.t[-1], t_max)
    m = a.t <= hi if t_min is None else (a.t >= t_min) & (a.t < hi)
    if m.sum() < 2:
        return float("nan"), [0.0, 0.0]
    e = a.dx[m] - np.interp(a.t[m], b.t, b.dx)
    return float(np.sqrt(np.mean(e * e))), [float(a.t[m][0]), float(hi)]


def write_timeseries(run):
    f = run.force()
    cols = ["t", "tip_dx", "tip_dz"] + (["force_x", "force_y", "force_z"] if f else [])
    data = [run.t, run.dx, run.dz] + (f if f else [])
    with open(os.path.join(run.out, "timeseries.csv"), "w") as o:
        o.write(",".join(cols) + "\n")
        for k in range(len(run.t)):
            o.write(",".join(f"{d[k]:.9g}" for d in data) + "\n")


def summarise(run, ref, single, extra):
    peak, peak_t = run.peak()
    s = {
        "scene": "dam_break_elastic",
        "run": os.path.abspath(run.out),
        "case": run.fs.get("case"),
        "status_fluid": run.fs.get("status"),
        "status_structure": "ok" if run.ss else "no summary (stopped early)",
        "complete": run.complete(),
        "t_end_s": float(run.t[-1]) if len(run.t) else 0.0,
        "wall_time_s": run.wall_time(),
        "fluid_wall_time_s": run.fs.get("wall_time_s"),
        "fluid_cpu_time_s": run.cpu_time(),
        "structure_wall_per_exchange_ms": run.ss.get("structure_wall_per_exchange_ms"),
        "steps": run.fs.get("steps"),
        "wall_time_per_step_s": run.fs.get("wall_time_per_step_s"),
        "threads": run.fs.get("threads"),
        "n_particles": run.fs.get("n_particles"),
        "particles_per_level": run.fs.get("particles_per_level"),
        "spacings_m": run.fs.get("spacings_m"),
        "n_ghost_cells": run.fs.get("n_ghost_cells"),
        "structure_cells": run.ss.get("cells"),
        "tip_dx_peak_m": peak,
        "tip_dx_peak_time_s": peak_t,
        "published_band": {"peak_m": list(BAND_PEAK_M), "time_s": list(BAND_TIME_S)},
        "peak_in_band": bool(BAND_PEAK_M[0] <= peak <= BAND_PEAK_M[1]),
        "peak_time_in_band": bool(BAND_TIME_S[0] <= peak_t <= BAND_TIME_S[1]),
        "reference_file": os.path.abspath(REFERENCE),
        "reference_note": "Meduri et al. 2018 (PFEM-FEM) and Ryzhakov et al. 2010, both 2D; "
                          "RMSE at the reference's times inside 0-1 s and the simulated range",
    }
    for name, key in (("meduri", "tip_dx_rmse_vs_reference_m"),
                      ("ryzhakov", "tip_dx_rmse_vs_ryzhakov_m")):
        e, n, rng = rmse(run.t, run.dx, ref["t"], ref[name])
        s[key] = e
        s[key[:-2] + "_points"] = n
        s[key[:-2] + "_time_range_s"] = rng
    f = run.force()
    if f:
        s["fluid_force_x_peak_N"] = float(np.max(f[0])) if len(f[0]) else float("nan")
    pen = run.fs.get("penetration")
    if pen:
        s["penetration"] = pen
    if single is not None:
        e, rng = rmse_between(run, single)
        s["single_run"] = os.path.abspath(single.out)
        s["tip_dx_rmse_vs_single_m"] = e
        s["tip_dx_rmse_vs_single_time_range_s"] = rng
        s["tip_dx_rmse_vs_single_by_phase_m"] = {
            f"{lo:g}-{hi:g} s": rmse_between(run, single, hi, lo)[0]
            for lo, hi in PHASES_S if len(run.t) and min(run.t[-1], single.t[-1]) > lo}
        sp, spt = single.peak()
        s["single_tip_dx_peak_m"] = sp
        s["single_tip_dx_peak_time_s"] = spt
        s["single_n_particles"] = single.fs.get("n_particles")
        s["single_wall_time_s"] = single.wall_time()
        s["single_fluid_cpu_time_s"] = single.cpu_time()
        s["single_complete"] = single.complete()
        s["single_t_end_s"] = float(single.t[-1]) if len(single.t) else 0.0
        # Speed-up per simulated second (the runs may have reached different times).
        if len(run.t) and len(single.t) and run.t[-1] > 0 and single.t[-1] > 0:
            s["particle_ratio_single_over_multi"] = (
                single.fs.get("n_particles", 0) / max(1, run.fs.get("n_particles", 1)))
            for key, a, b in (("speed_up_vs_single", run.wall_time(), single.wall_time()),
                              ("speed_up_vs_single_cpu", run.cpu_time(), single.cpu_time())):
                if a and b:
                    s[key] = (b / single.t[-1]) / (a / run.t[-1])
    if extra:
        s["other_runs"] = {}
        for label, r in extra:
            p, pt = r.peak()
            e, n, _ = rmse(r.t, r.dx, ref["t"], ref["meduri"])
            s["other_runs"][label] = {"run": os.path.abspath(r.out), "tip_dx_peak_m": p,
                                      "tip_dx_peak_time_s": pt, "tip_dx_rmse_vs_reference_m": e,
                                      "wall_time_s": r.wall_time(),
                                      "fluid_cpu_time_s": r.cpu_time(), "t_end_s": float(r.t[-1]),
                                      "n_particles": r.fs.get("n_particles")}
    s["launcher"] = run.launcher
    with open(os.path.join(run.out, "summary.json"), "w") as o:
        json.dump(s, o, indent=2)
        o.write("\n")
    return s


def plot_tip(run, ref, single, extra, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.add_patch(plt.Rectangle((BAND_TIME_S[0], BAND_PEAK_M[0]), BAND_TIME_S[1] - BAND_TIME_S[0],
                               BAND_PEAK_M[1] - BAND_PEAK_M[0], color="0.85",
                               label="published peaks"))
    ax.plot(ref["t"], ref["meduri"], "k--", lw=1.2, label="Meduri et al. 2018 (2D PFEM-FEM)")
    ax.plot(ref["t"], ref["ryzhakov"], "k:", lw=1.2, label="Ryzhakov et al. 2010 (2D)")
    n = run.fs.get("n_particles")
    # A run with refinement zones (issue 22) is the adaptive model; its count is the end's.
    levels = run.fs.get("particles_per_level") or []
    model = ("adaptive" if run.fs.get("refinement_splits") is not None else
             "multi-resolution" if len(levels) > 1 else "single-resolution")
    ax.plot(run.t, run.dx, "C0", lw=1.6, label=f"{model} ({n} particles)")
    if single is not None:
        ax.plot(single.t, single.dx, "C3", lw=1.2,
                label=f"single-resolution ({single.fs.get('n_particles')} particles)")
    for k, (label, r) in enumerate(extra):
        ax.plot(r.t, r.dx, f"C{k + 1}", lw=1.0, alpha=0.8,
                label=f"{label} ({r.fs.get('n_particles')} particles)")
    ax.set_xlim(0, 1.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip x-displacement [m]")
    ax.set_title("Dam break with an elastic obstacle: top-left edge of the plate")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


# ---- frames: XDMF time -> HDF5 file ----
def frame_files(xdmf, dataset):
    """[(time, h5 path)] of an XDMF temporal collection written by our programs."""
    if not os.path.exists(xdmf):
        return []
    text = open(xdmf).read()
    out = []
    for g in re.split(r"<Grid Name=\"[^\"]*\" GridType=\"Uniform\">", text)[1:]:
        tm = re.search(r"<Time Value=\"([^\"]+)\"", g)
        fm = re.search(r"([\w./-]+\.h5):/" + dataset, g)
        if tm and fm:
            out.append((float(tm.group(1)), os.path.join(os.path.dirname(xdmf), fm.group(1))))
    return out


def nearest(frames, t):
    if not frames:
        return None
    k = int(np.argmin([abs(f[0] - t) for f in frames]))
    return frames[k]


def plate_faces(h5file, y_mid):
    """x-z outlines of the deformed plate's cells nearest to mid-depth."""
    import h5py
    with h5py.File(h5file, "r") as h:
        x = h["position"][:]  # deformed (docs/output.md)
        x0 = x - h["displacement"][:]
        cells = h["hexahedra"][:].astype(int)
    cy = x0[cells].mean(axis=1)[:, 1]
    ymid = cy[np.argmin(np.abs(cy - y_mid))]
    polys = []
    for c in cells[np.abs(cy - ymid) < 1e-9]:
        p = x[c][:, [0, 2]]
        ctr = p.mean(axis=0)
        ang = np.arctan2(p[:, 1] - ctr[1], p[:, 0] - ctr[0])
        polys.append(p[np.argsort(ang)])
    return polys


def plot_snapshots(run, path):
    import h5py
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    pf = frame_files(os.path.join(run.out, "fluid", "particles.xdmf"), "position")
    sf = frame_files(os.path.join(run.out, "structure", "structure.xdmf"), "position")
    times = [t for t in SNAPSHOT_TIMES if pf and abs(nearest(pf, t)[0] - t) < 0.011]
    if not times:
        return False
    fig, axs = plt.subplots(2, 2, figsize=(12, 6.2))
    vmax = 2.0 * 1000 * 9.8 * L  # Pa: twice the column's initial base pressure
    for ax, t in zip(axs.flat, SNAPSHOT_TIMES):
        ax.set_xlim(0, 4 * L)
        ax.set_ylim(0, 2.05 * L)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        if t not in times:
            ax.set_title(f"t = {t:.2f} s: not reached")
            continue
        tf, f = nearest(pf, t)
        with h5py.File(f, "r") as h:
            x = h["position"][:]
            p = h["pressure"][:]
            l = h["spacing"][:]
        # A slab of a quarter of the tank's depth about mid-depth (the flow is nearly 2D); a
        # slice scene thinner than that is drawn whole.
        ylo, yhi = np.percentile(x[:, 1], [0.5, 99.5])
        ymid = 0.5 * (ylo + yhi)
        m = (np.abs(x[:, 1] - ymid) < 0.125 * L) if yhi - ylo > 0.25 * L else np.ones(len(x), bool)
        sc = ax.scatter(x[m, 0], x[m, 2], c=p[m], s=(l[m] / l.min()) ** 2 * 1.5, cmap="jet",
                        vmin=0, vmax=vmax, linewidths=0)
        s = nearest(sf, t)
        if s and abs(s[0] - tf) < 1e-6 + 0.5 * abs(tf - t) + 1e-3:
            ax.add_collection(PolyCollection(plate_faces(s[1], ymid), facecolor="0.3",
                                             edgecolor="k", linewidths=0.2))
        ax.set_title(f"t = {tf:.3f} s")
    fig.colorbar(sc, ax=axs, shrink=0.6, label="pressure [Pa]")
    fig.suptitle("Particles at mid-depth (|y - y_mid| < L/8, or the whole slice), marker size ~ "
                 f"spacing, and the plate; {run.fs.get('n_particles')} particles")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", help="fsi run output folder of cases/dam_break_elastic")
    ap.add_argument("--single", help="the single-resolution run to compare with")
    ap.add_argument("--run", action="append", default=[], metavar="LABEL=DIR",
                    help="another run drawn on the plot and listed in summary.json")
    ap.add_argument("--no-snapshots", action="store_true", help="skip snapshots.png")
    a = ap.parse_args()
    run = Run(a.out)
    single = Run(a.single) if a.single else None
    extra = []
    for r in a.run:
        label, _, d = r.partition("=")
        if not d:
            sys.exit(f"dam_break_elastic_report: --run {r}: expected LABEL=DIR")
        extra.append((label, Run(d)))
    ref = read_reference()
    write_timeseries(run)
    s = summarise(run, ref, single, extra)
    plot_tip(run, ref, single, extra, os.path.join(a.out, "tip_dx.png"))
    if not a.no_snapshots:
        try:
            import h5py  # noqa: F401
        except ImportError:
            print("dam_break_elastic_report: python3-h5py is missing: no snapshots")
        else:
            plot_snapshots(run, os.path.join(a.out, "snapshots.png"))
    print(f"tip_dx peak {s['tip_dx_peak_m']:.4f} m at {s['tip_dx_peak_time_s']:.3f} s "
          f"(published {BAND_PEAK_M[0]}-{BAND_PEAK_M[1]} m at {BAND_TIME_S[0]}-{BAND_TIME_S[1]} s); "
          f"RMSE vs Meduri {s['tip_dx_rmse_vs_reference_m']:.4f} m over "
          f"{s['tip_dx_rmse_vs_reference_time_range_s'][0]:.2f}-"
          f"{s['tip_dx_rmse_vs_reference_time_range_s'][1]:.2f} s"
          + ("" if s["complete"] else f"  [run stopped at t = {s['t_end_s']:.3f} s]"))
    if "tip_dx_rmse_vs_single_by_phase_m" in s:
        print("vs single by phase: " + ", ".join(
            f"{k} {v:.4f} m" for k, v in s["tip_dx_rmse_vs_single_by_phase_m"].items()))
    if "speed_up_vs_single" in s:
        print(f"vs single: RMSE {s['tip_dx_rmse_vs_single_m']:.4f} m, speed-up "
              f"{s['speed_up_vs_single']:.2f} wall, "
              f"{s.get('speed_up_vs_single_cpu', float('nan')):.2f} CPU (particle ratio "
              f"{s['particle_ratio_single_over_multi']:.2f})")
    print(f"wrote {a.out}/summary.json, timeseries.csv, tip_dx.png"
          + ("" if a.no_snapshots else ", snapshots.png"))


if __name__ == "__main__":
    main()
