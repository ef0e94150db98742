#!/usr/bin/python3
"""A fluid_mps scene at several resolutions: runs it (or reads runs already made), tabulates the
figures of each run's summary.json against its cost.

usage: scripts/resolution_study.py CASE.toml --coarsen 4 2 1 [--label NAME] [--out DIR]
                                   [--set key=value ...] [--figures key ...] [--no-run]
                                   [--png FILE] [--report SCRIPT] [--bin DIR]

For each coarsen value c it runs `build/bin/fluid_mps CASE.toml --out DIR/NAME_c<c>
--set coarsen=<c> [--set ...]` with OMP_NUM_THREADS=1 (unless --no-run: the folders exist
already), then prints one Markdown table row per run: coarsen, finest spacing, particles, steps,
CPU seconds, CPU ms per step, and each of --figures (default: the hydrostatic probe's
bottom_pressure_rel_error and pressure_rms_rel_error, in %, and the tank force over the water's
weight). Several studies (single against multi resolution) go in one table by running the script
once per case with its own --label. With --png (and matplotlib) it plots |first figure| against
CPU time. Uses Debian's python3; matplotlib only for --png.

A coupled scene (the case has a [structure] section) runs through `fsi run` instead; a figure
key is then looked up in a merged summary: plain keys in the fluid's summary.json, "fluid.KEY",
"structure.KEY" (e.g. structure.water_entry.depth_rmse_over_D) and, with --report SCRIPT (a
scene tool such as scripts/dam_break_elastic_report.py, run on each folder with
--no-snapshots), "report.KEY" in the summary.json it writes (e.g. report.tip_dx_peak_m). Its
CPU figure is the fluid's plus the structure's cpu_time_s where the structure reports one
(structure_fem and structure_rigid do not: the fluid's CPU is the scene's cost). The table's last column is the
observed order of the first figure between consecutive rows, log(e1/e2) / log(h1/h2) over the
finest spacing h. A run that fails is reported and left out.
"""
import argparse
import json
import math
import os
import re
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


def order_from_previous(rows, row, key):
    """Observed order of |figure| from the previous row to this one, or "" (first, or n/a)."""
    k = rows.index(row)
    if k == 0:
        return ""
    (_, s0), (_, s1) = rows[k - 1], row
    e0, e1 = figure(s0, key), figure(s1, key)
    h0, h1 = min(s0["spacings_m"]), min(s1["spacings_m"])
    if not (number(e0) and number(e1)) or e0 == 0 or e1 == 0 or h0 == h1:
        return "n/a"
    return f"{math.log(abs(e0) / abs(e1)) / math.log(h0 / h1):.2f}"


def is_coupled(case):
    """True when the case has a [structure] section (an `fsi run` scene)."""
    with open(case) as f:
        return re.search(r"^\s*\[structure\]", f.read(), re.M) is not None


def read_json(path):
    with open(path) as f:
        return json.load(f)


def load_run(run, coupled, report):
    """The run's summary; for a coupled run the fluid's with "fluid", "structure", "report"."""
    if not coupled:
        return read_json(os.path.join(run, "summary.json"))
    fs = read_json(os.path.join(run, "fluid", "summary.json"))
    ss = read_json(os.path.join(run, "structure", "summary.json"))
    s = dict(fs, fluid=fs, structure=ss)
    s["cpu_time_s"] = fs.get("cpu_time_s", 0.0) + ss.get("cpu_time_s", 0.0)
    if report:
        s["report"] = read_json(os.path.join(run, "summary.json"))
    return s


def number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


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
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"),
                    help="folder of fluid_mps and fsi (default build/bin)")
    ap.add_argument("--exe", default=None, help="fluid_mps (default BIN/fluid_mps)")
    ap.add_argument("--report", default=None,
                    help="scene tool run on each coupled run's folder (report.KEY figures)")
    a = ap.parse_args()
    label = a.label or os.path.splitext(os.path.basename(a.case))[0]
    coupled = is_coupled(a.case)
    rows = []
    for c in a.coarsen:
        run = os.path.join(a.out, f"{label}_c{c:g}")
        if not a.no_run:
            if coupled:
                cmd = [os.path.join(a.bin, "fsi"), "run", a.case, "--out", run]
            else:
                cmd = [a.exe or os.path.join(a.bin, "fluid_mps"), a.case, "--out", run]
            cmd += ["--set", f"coarsen={c:g}"]
            for s in a.sets:
                cmd += ["--set", s]
            print("running:", " ".join(cmd), file=sys.stderr)
            env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
            r = subprocess.run(cmd, env=env, stderr=subprocess.DEVNULL)
            if r.returncode != 0:
                print(f"resolution_study: {run}: exit {r.returncode}, left out", file=sys.stderr)
                continue
        if coupled and a.report:
            subprocess.run([a.report, run, "--no-snapshots"], check=False,  # its own python3
                           stdout=subprocess.DEVNULL)
        try:
            rows.append((c, load_run(run, coupled, a.report)))
        except (OSError, ValueError) as e:
            print(f"resolution_study: {run}: {e}, left out", file=sys.stderr)
    head = ["run", "coarsen", "finest (mm)", "particles", "steps", "CPU (s)", "CPU ms / step"]
    head += [k + (" (%)" if k in PERCENT else "") for k in a.figures] + ["order"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for c, s in rows:
        steps = max(1, s["steps"])
        cells = [label, f"{c:g}", f"{1000 * min(s['spacings_m']):g}", f"{s['n_particles']:,}",
                 f"{s['steps']:,}", f"{s['cpu_time_s']:.1f}", f"{1000 * s['cpu_time_s'] / steps:.2f}"]
        for k in a.figures:
            v = figure(s, k)
            if not number(v):
                cells.append("n/a")
            elif k in PERCENT:
                cells.append(f"{100 * v:+.2f}" if k.startswith("bottom") else f"{100 * v:.2f}")
            else:
                cells.append(f"{v:.4f}")
        cells.append(order_from_previous(rows, (c, s), a.figures[0]))
        print("| " + " | ".join(cells) + " |")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        k = a.figures[0]
        pts = [(s["cpu_time_s"], abs(figure(s, k))) for _, s in rows if number(figure(s, k))]
        plt.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
        plt.xlabel("CPU time (s)")
        plt.ylabel("|" + k + "|")
        plt.legend()
        plt.savefig(a.png, dpi=120)


if __name__ == "__main__":
    main()
