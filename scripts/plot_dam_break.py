#!/usr/bin/python3
"""Surge front of a fluid_mps dam-break run against the references, as a PNG.

usage: scripts/plot_dam_break.py OUT_DIR [more OUT_DIRs ...] [--png FILE]

Reads OUT_DIR/timeseries.csv (columns t_scaled, front_scaled) and OUT_DIR/summary.json (the
reference files and the RMSE of the front), plots front/L against t sqrt(2g/L) with the
references of reference/dam_break/, and writes OUT_DIR/front.png (or --png FILE).
Uses Debian's python3 with matplotlib.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv_columns(path, names):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [[float(r[n]) for r in rows] for n in names]


def read_reference(path):
    pts = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            a, b = line.replace(",", " ").split()[:2]
            pts.append((float(a), float(b)))
    pts.sort()
    return [p[0] for p in pts], [p[1] for p in pts]


def main(argv):
    png = None
    dirs = []
    i = 0
    while i < len(argv):
        if argv[i] == "--png":
            png = argv[i + 1]
            i += 2
        elif argv[i] in ("-h", "--help"):
            print(__doc__)
            return 0
        else:
            dirs.append(argv[i])
            i += 1
    if not dirs:
        print(__doc__, file=sys.stderr)
        return 2
    fig, ax = plt.subplots(figsize=(6, 4.2))
    refs_done = False
    for d in dirs:
        ts = os.path.join(d, "timeseries.csv")
        if not os.path.exists(ts):
            print(f"plot_dam_break: error: {ts} not found", file=sys.stderr)
            return 2
        t, z = read_csv_columns(ts, ["t_scaled", "front_scaled"])
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        cmp = summary.get("front_vs_reference", {})
        label = os.path.basename(os.path.normpath(d))
        rmse = ", ".join(f"{k} {v['front_rmse_over_L']:.3f} L" for k, v in cmp.items())
        ax.plot(t, z, "-", lw=1.6, label=f"fluid_mps {label} ({summary['n_particles']} particles;"
                f" RMSE {rmse})" if rmse else f"fluid_mps {label}")
        if not refs_done:
            for name, v in cmp.items():
                rt, rz = read_reference(v["file"])
                ax.plot(rt, rz, "o" if "exp" in name else "s--", ms=4, label=name)
            refs_done = True
    ax.set_xlabel(r"$t\,\sqrt{2g/L}$")
    ax.set_ylabel(r"front $Z/L$")
    ax.set_xlim(0, 3.6)
    ax.set_ylim(0.9, 4.2)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Dam break, surge front (Koshizuka & Oka 1996 references)")
    out = png or os.path.join(dirs[0], "front.png")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
