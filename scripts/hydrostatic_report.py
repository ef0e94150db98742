#!/usr/bin/python3
"""Pressure against depth of fluid_mps hydrostatic runs (seed section 5.1, Fig. 8-9), as a PNG.

usage: scripts/hydrostatic_report.py OUT_DIR [more OUT_DIRs ...] [--png FILE]

For each run (`[output] analysis = "hydrostatic"`): the particles of the last HDF5 frame
(OUT_DIR/particles/frame_*.h5), pressure against z coloured by resolution level, with
rho g (H - z) (H: summary.json water_depth_m; rho, g: case.resolved.toml); and the
bottom layer's pressure error over time from OUT_DIR/timeseries.csv. Prints per run the
summary's figures and the mean relative pressure error in depth bands of the last frame.
Writes OUT_DIR/pressure.png for one run, or --png FILE (default: the first run's folder) for
several. Uses Debian's python3 with matplotlib and h5py.
"""
import csv
import glob
import json
import os
import sys
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def last_frame(run):
    frames = sorted(glob.glob(os.path.join(run, "particles", "frame_*.h5")))
    if not frames:
        sys.exit(f"hydrostatic_report: no particle frames in {run}/particles")
    with h5py.File(frames[-1], "r") as f:
        pos = f["position"][:]
        return pos[:, 2], f["pressure"][:], f["level"][:], f["free_surface"][:], frames[-1]


def load(run):
    path = os.path.join(run, "summary.json")
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"hydrostatic_report: cannot read {path}: {e}")
    if "water_depth_m" not in s:
        sys.exit(f"hydrostatic_report: {path} has no water_depth_m (not a hydrostatic run)")
    with open(os.path.join(run, "case.resolved.toml"), "rb") as f:
        case = tomllib.load(f)
    rho = case.get("fluid", {}).get("density", 1000.0)  # fluid_mps's defaults where unset
    g = abs(case.get("gravity", [0.0, 0.0, -9.8])[2])
    with open(os.path.join(run, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t"]) for r in rows]
    bottom = [float(r["bottom_pressure_rel_error"]) for r in rows]
    return s, rho * g, t, bottom


def main(argv):
    png = None
    runs = []
    it = iter(argv)
    for a in it:
        if a == "--png":
            png = next(it, None)
        elif a in ("-h", "--help"):
            print(__doc__)
            return 0
        else:
            runs.append(a.rstrip("/"))
    if not runs:
        print(__doc__)
        return 2
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 5))
    for run in runs:
        s, rho_g, t, bottom = load(run)
        H = s["water_depth_m"]
        z, p, level, surf, frame = last_frame(run)
        name = os.path.basename(run)
        for lev in sorted(set(int(v) for v in level.tolist())):
            m = level == lev
            ax.scatter(p[m] / (rho_g * H), z[m] / H, s=1, label=f"{name}, level {lev}")
        bx.plot(t, [100 * b for b in bottom], lw=1, label=name)
        print(f"{name}: bottom pressure {100 * s['bottom_pressure_rel_error']:+.2f} %, RMS "
              f"{100 * s['pressure_rms_rel_error']:.2f} % (from {s['average_from_s']} s), "
              f"{s['n_particles']} particles, {s['steps']} steps, CPU {s['cpu_time_s']:.0f} s; "
              f"last frame {os.path.basename(frame)}:")
        for lo in (0.0, 0.2, 0.4, 0.6, 0.8):
            m = (z >= lo * H) & (z < (lo + 0.2) * H) & (surf == 0)
            ref = rho_g * (H - z[m])
            if m.any():
                print(f"  z/H {lo:.1f}-{lo + 0.2:.1f}: {100 * (p[m].sum() / ref.sum() - 1):+.2f} %"
                      f" ({int(m.sum())} particles)")
    ax.plot([1.0, 0.0], [0.0, 1.0], "k-", lw=1, label="rho g (H - z)")
    ax.set_xlabel("P / (rho g H)")
    ax.set_ylabel("z / H")
    ax.legend(markerscale=6, fontsize=7)
    ax.set_title("pressure of every particle, last frame")
    bx.axhline(0.0, color="k", lw=0.5)
    bx.set_ylim(-15, 15)
    bx.set_xlabel("t (s)")
    bx.set_ylabel("bottom layer pressure error (%)")
    bx.legend(fontsize=7)
    fig.tight_layout()
    out = png or os.path.join(runs[0], "pressure.png")
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
