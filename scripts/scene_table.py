#!/usr/bin/python3
"""The README's table of validated scenes, from the recorded runs' summary.json files.

    scripts/scene_table.py            rewrites the table in README.md (between its marker lines)
    scripts/scene_table.py --check    exits 1 if README.md's table differs from what the recorded
                                      summaries give (the ctest test_scene_table)
    scripts/scene_table.py --print    prints the table

The figures come from cases/<scene>/results/<run>.summary.json, each copied from a real run's
output folder, and cases/<scene>/results/<run>.run.json, which says how that run was made
(command, commit, date, machine, threads). To refresh a row: rerun its command, copy the new
summary.json over the recorded one, update run.json, run this script. Uses Debian's python3, no
third-party module.
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
README = os.path.join(ROOT, "README.md")
BEGIN = "<!-- scene-table:begin"
END = "<!-- scene-table:end -->"


def get(d, path):
    """d["a"]["b"] for path "a.b"; None where any part is missing."""
    for k in path.split("."):
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def num(v, fmt):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        raise ValueError("missing")
    return fmt % v


# Each row: the scene's page, the recorded run, the reference it is compared with, how its error
# reads from the summary, and its CPU time. `error` and `cpu` get the loaded summary.
def err_dam_break_elastic(s):
    return (f"tip peak {num(s['tip_dx_peak_m'], '%.4f')} m at {num(s['tip_dx_peak_time_s'], '%.3f')} s "
            f"(published {s['published_band']['peak_m'][0]}–{s['published_band']['peak_m'][1]} m); "
            f"RMSE {num(s['tip_dx_rmse_vs_reference_m'], '%.4f')} m over 0–"
            f"{num(s['tip_dx_rmse_vs_reference_time_range_s'][1], '%.2g')} s")


def err_water_entry(s):
    return (f"depth RMSE {num(s['depth_rmse_over_D'], '%.3f')} D (max "
            f"{num(s['depth_max_abs_over_D'], '%.3f')} D) over t sqrt(g/D) = 0–"
            f"{num(s['bem_range_t_sqrt_g_over_D'][1], '%.2f')}")


def err_hydrostatic(s):
    weight = -s["walls"]["tank"]["force_avg_N"][2] / s["water_weight_N"]
    return (f"bottom pressure {num(100 * s['bottom_pressure_rel_error'], '%+.1f')} %, "
            f"RMS {num(100 * s['pressure_rms_rel_error'], '%.1f')} %; "
            f"tank force / weight {num(weight, '%.3f')}")


def err_dam_break(s):
    e = s["front_vs_reference"]["experiment"]
    return f"surge front RMSE {num(e['front_rmse_over_L'], '%.3f')} L"


def err_cantilever(s):
    f, r = s["first_frequency_hz"], s["reference_frequency_hz"]
    return (f"f1 {num(f, '%.3f')} Hz, {num(100 * (f / r - 1), '%+.2f')} % against "
            f"Timoshenko {num(r, '%.3f')} Hz")


def err_floating(s):
    return (f"draft {num(100 * s['draft_rel_error'], '%+.1f')} % at the free surface, "
            f"{num(100 * s['draft_from_pressure_rel_error'], '%+.1f')} % from the hydrostatic head")


def err_piston(s):
    return (f"frequency {num(100 * s['frequency_error'], '%+.2f')} % against the exact root "
            f"{num(s['omega_exact'], '%.4f')} rad/s; {num(s['iterations_mean'], '%.2f')} passes "
            f"per window")


SCENES = [
    {"scene": "Dam break, elastic obstacle (default)", "page": "dam_break_elastic",
     "run": "cases/dam_break_elastic/results/multi_coarsen2", "model": "two-level, coarsen 2",
     "reference": "Meduri et al. 2018 (2D PFEM-FEM)", "error": err_dam_break_elastic,
     "cpu": "fluid_cpu_time_s"},
    {"scene": "Water entry of a cylinder", "page": "water_entry",
     "run": "cases/water_entry/results/multi_coarsen2", "model": "three-level, coarsen 2",
     "reference": "BEM, Sun & Faltinsen 2006", "error": err_water_entry, "cpu": "cpu_time_s"},
    {"scene": "Hydrostatic tank (case 1)", "page": "hydrostatic",
     "run": "cases/hydrostatic/results/case1_coarsen2", "model": "coarsen 2",
     "reference": "p = rho g (H - z)", "error": err_hydrostatic, "cpu": "cpu_time_s"},
    {"scene": "Dam break", "page": "dam_break", "run": "cases/dam_break/results/coarsen2",
     "model": "coarsen 2",
     "reference": "Koshizuka & Oka 1996 (experiment)", "error": err_dam_break, "cpu": "cpu_time_s"},
    {"scene": "Cantilever obstacle (FE)", "page": "cantilever",
     "run": "cases/cantilever/results/q1", "model": "Q1, the seed's mesh",
     "reference": "Timoshenko beam", "error": err_cantilever, "cpu": "wall_time_s",
     "cpu_note": " (wall)"},
    {"scene": "Hydrostatic tank, 2D (three levels)", "page": "hydrostatic",
     "run": "cases/hydrostatic_2d/results/tank_multi", "model": "10 / 15 / 20 mm, the seed's case 3 in the x-z plane",
     "reference": "p = rho g (H - z)", "error": err_hydrostatic, "cpu": "cpu_time_s"},
    {"scene": "Dam break, 2D", "page": "dam_break", "run": "cases/dam_break_2d/results/seed",
     "model": "7.3 mm, the x-z plane",
     "reference": "Koshizuka & Oka 1996 (experiment)", "error": err_dam_break, "cpu": "cpu_time_s"},
    {"scene": "Water entry of a cylinder, 2D (adaptive)", "page": "water_entry",
     "run": "cases/water_entry_2d/results/adaptive_dx22",
     "model": "D/dx = 22 in a zone that follows the cylinder, 15 mm elsewhere, enhanced scheme",
     "reference": "BEM, Sun & Faltinsen 2006", "error": err_water_entry, "cpu": "cpu_time_s"},
    {"scene": "Floating block", "page": "floating_block",
     "run": "cases/floating_block/results/coarsen2", "model": "coarsen 2",
     "reference": "Archimedes", "error": err_floating, "cpu": "cpu_time_s"},
    {"scene": "Added-mass piston, 2D (implicit, IQN-ILS)", "page": "added_mass_piston",
     "run": "cases/added_mass_piston/results/iqn_mu0.01", "model": "mass ratio 0.01, 10 mm",
     "reference": "exact root of k - m w^2 = rho A c w tan(w L / c)", "error": err_piston,
     "cpu": "fluid_cpu_s"},
]


def load(path):
    with open(os.path.join(ROOT, path)) as f:
        return json.load(f)


def table():
    rows = ["| scene | reference | error | CPU time | command | run |", "|---|---|---|---|---|---|"]
    notes = []
    for i, sc in enumerate(SCENES, 1):
        where = sc["run"] + ".summary.json"
        try:
            s = load(where)
            run = load(sc["run"] + ".run.json")
            err = sc["error"](s)
            cpu = get(s, sc["cpu"])
            cpu = (num(cpu, "%.0f s") if cpu >= 10 else num(cpu, "%.1f s")) + sc.get("cpu_note", "")
        except (OSError, ValueError, KeyError, TypeError, IndexError) as e:
            raise SystemExit(f"scene_table: error: {where}: {type(e).__name__}: {e}")
        if s.get("status", "ok") != "ok" and s.get("complete") is not True:
            raise SystemExit(f"scene_table: error: {where}: the recorded run did not finish "
                             f"(status {s.get('status')!r})")
        size = (f"{s['n_particles']:,} particles" if "n_particles" in s
                else f"{s['cells']:,} hexahedra" if "cells" in s else "")
        model = ", ".join(x for x in (sc["model"], size) if x)
        rows.append(f"| [{sc['scene']}](docs/scenes/{sc['page']}.md) ({model}) | {sc['reference']} | {err} | "
                    f"{cpu} | `{run['command']}` | [{i}] |")
        notes.append((f"{run['date']}, commit {run['commit'][:7]}, {run['threads']} thread, "
                      f"{run['machine']}", f"[{i}] `{where}`", run.get("load_average")))
    # What the runs share is said once; each run's own line names its file and load.
    common = {n[0] for n in notes}
    lines = [f"- {n[1]}" + ("" if len(common) == 1 else f": {n[0]}") +
             (f" (load average {n[2]})" if n[2] else "") for n in notes]
    head = (f"Runs ({common.pop()}):" if len(common) == 1 else "Runs:")
    return ("\n".join(rows) + "\n\n" +
            "CPU time: the fluid process's, one thread (structure_fem alone reports its wall "
            "time). These runs shared 2 vCPUs with other jobs, which inflates CPU time too: the "
            "default scene took 417 s of fluid CPU in an earlier run while one other job ran "
            "([docs/scenes/dam_break_elastic.md](docs/scenes/dam_break_elastic.md)). " + head +
            "\n" + "\n".join(lines) + "\n")


def splice(text, t):
    b = text.find(BEGIN)
    e = text.find(END)
    if b < 0 or e < b:
        raise SystemExit(f"scene_table: error: {README}: no '{BEGIN} ...' / '{END}' marker lines")
    b = text.index("\n", b) + 1
    return text[:b] + t + text[e:]


def main(argv):
    t = table()
    if "--print" in argv:
        print(t, end="")
        return 0
    with open(README) as f:
        text = f.read()
    new = splice(text, t)
    if "--check" in argv:
        if new != text:
            print("scene_table: error: README.md's table of validated scenes is stale: run "
                  "scripts/scene_table.py", file=sys.stderr)
            return 1
        print(f"scene_table: README.md's table matches the {len(SCENES)} recorded runs")
        return 0
    if new != text:
        with open(README, "w") as f:
            f.write(new)
    print(f"scene_table: wrote {len(SCENES)} rows into README.md")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
