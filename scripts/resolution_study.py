#!/usr/bin/python3
"""A fluid_mps scene at several resolutions: runs it (or reads runs already made), tabulates the
figures of each run's summary.json against its cost.

usage: scripts/resolution_study.py CASE.toml --coarsen 4 2 1 [--label NAME] [--out DIR]
                                   [--set key=value ...] [--figures key ...] [--no-run]
                                   [--png FILE]

For each coarsen value c it runs `build/bin/fluid_mps CASE.toml --out DIR/NAME_c<c>
--set coarsen=<c> [--set ...]` with OMP_NUM_THREADS=1 (unless --no-run: the folders exist
already), then prints one Markdown table row per run: coarsen, finest spacing, particles, steps,
CPU seconds, CPU ms per step, and each of --figures (default: the hydrostatic probe's
bottom_pressure_rel_error and pressure_rms_rel_error, in %, and the tank force over the water's
weight). Several studies (single against multi resolution) go in one table by running the script
once per case with its own --label. With --png (and matplotlib) it plots |first figure| against
CPU time. Uses Debian's python3; matplotlib only for --png.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))

PERCENT = ("bottom_pressure_rel_error", "pressure_rms_rel_error")


def figure(summary, key):
    """A summary figure by key; "tank_over_weight": the first wall's vertical force / weight."""
    if key == "tank_over_weight":
        walls = summary.get("walls", {})
        if not walls:
            return float("nan")
        first = next(iter(walls.values()))
        return -first["force_avg_N"][2] / summary["water_weight_N"]
    value = summary
    for part in key.split("."):
        value = value.get(part, float("nan")) if isinstance(value, dict) else float("nan")
    return value


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case")
    ap.add_argument("--coarsen", nargs="+", type=float, required=True)
    ap.add_argument("--label", default=None)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "study"))
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--figures", nargs="+",
                    default=["bottom_pressure_rel_error", "pressure_rms_rel_error",
                             "tank_over_weight"])
    ap.add_argument("--no-run", action="store_true")
    ap.add_argument("--png", default=None)
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "bin", "fluid_mps"))
    a = ap.parse_args()
    label = a.label or os.path.splitext(os.path.basename(a.case))[0]
    rows = []
    for c in a.coarsen:
        run = os.path.join(a.out, f"{label}_c{c:g}")
        if not a.no_run:
            cmd = [a.exe, a.case, "--out", run, "--set", f"coarsen={c:g}"]
            for s in a.sets:
                cmd += ["--set", s]
            print("running:", " ".join(cmd), file=sys.stderr)
            env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
            subprocess.run(cmd, check=True, env=env, stderr=subprocess.DEVNULL)
        with open(os.path.join(run, "summary.json")) as f:
            s = json.load(f)
        rows.append((c, s))
    head = ["run", "coarsen", "finest (mm)", "particles", "steps", "CPU (s)", "CPU ms / step"]
    head += [k + (" (%)" if k in PERCENT else "") for k in a.figures]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for c, s in rows:
        steps = max(1, s["steps"])
        cells = [label, f"{c:g}", f"{1000 * min(s['spacings_m']):g}", f"{s['n_particles']:,}",
                 f"{s['steps']:,}", f"{s['cpu_time_s']:.1f}", f"{1000 * s['cpu_time_s'] / steps:.2f}"]
        for k in a.figures:
            v = figure(s, k)
            if k in PERCENT:
                cells.append(f"{100 * v:+.2f}" if k.startswith("bottom") else f"{100 * v:.2f}")
            else:
                cells.append(f"{v:.4f}")
        print("| " + " | ".join(cells) + " |")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        k = a.figures[0]
        plt.loglog([s["cpu_time_s"] for _, s in rows], [abs(figure(s, k)) for _, s in rows], "o-",
                   label=label)
        plt.xlabel("CPU time (s)")
        plt.ylabel("|" + k + "|")
        plt.legend()
        plt.savefig(a.png, dpi=120)


if __name__ == "__main__":
    main()
