#!/usr/bin/python3
"""The added-mass piston (cases/added_mass_piston, issue 32): frequency, damping and stability of
one run against the exact root of the weakly compressible column.

    scripts/piston_report.py OUT_DIR [--json]

OUT_DIR is an `fsi run` folder (fluid/, structure/). The exact angular frequency is the lowest
root of  k - m w^2 = rho A c w tan(w L / c)  (a piston of mass m on a spring k under a column of
height L, width A, density rho, sound speed c; slip walls, free surface on top), found by
bisection on (0, min(w0, pi c / (2 L))) where w0 = sqrt(k / (m + rho A L)) is the incompressible
limit: the root lies below both (tan x >= x). The run's frequency is the least-squares fit of a
sinusoid to the piston's displacement about the spring's relaxed position (the up-crossings'
estimate, omega_crossings, starts the search); the damping ratio
from the decay of its half-cycle peaks; stability from the energy (piston kinetic + spring +
fluid kinetic) of the run's last fifth against its first.

Writes OUT_DIR/piston.json (and prints it): mu, omega_exact, omega_incompressible, omega_run,
frequency_error, damping_ratio, energy_growth, stable, the coupling figures and CPU times.
"""
import bisect
import csv
import json
import math
import os
import sys
import tomllib


def exact_root(k, m, rho, A, L, c):
    """The lowest root of k - m w^2 - rho A c w tan(w L / c) = 0 by bisection."""
    w0 = math.sqrt(k / (m + rho * A * L))
    hi = min(w0, math.pi * c / (2 * L) * (1 - 1e-12))
    f = lambda w: k - m * w * w - rho * A * c * w * math.tan(w * L / c)
    lo = 0.0
    if f(hi) > 0:  # cannot happen (tan x >= x); kept as a guard against bad input
        raise ValueError("no root below min(w0, pi c / 2L)")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi), w0


def fit_residual(t, d, w):
    """The squared residual of the best a cos(w t) + b sin(w t) + c (3 x 3 normal equations)."""
    rows = [(math.cos(w * ti), math.sin(w * ti), 1.0) for ti in t]
    m = [[sum(r[i] * r[j] for r in rows) for j in range(3)] for i in range(3)]
    y = [sum(r[i] * di for r, di in zip(rows, d)) for i in range(3)]
    # Gaussian elimination (m is symmetric positive definite for a record of several periods).
    for i in range(3):
        for k in range(i + 1, 3):
            f = m[k][i] / m[i][i]
            for j in range(i, 3):
                m[k][j] -= f * m[i][j]
            y[k] -= f * y[i]
    c = [0.0] * 3
    for i in (2, 1, 0):
        c[i] = (y[i] - sum(m[i][j] * c[j] for j in range(i + 1, 3))) / m[i][i]
    return sum((c[0] * r[0] + c[1] * r[1] + c[2] - di) ** 2 for r, di in zip(rows, d))


def fit_frequency(t, d, w0):
    """The w of the best sinusoid within 5 % of w0 (golden section)."""
    lo, hi = 0.95 * w0, 1.05 * w0
    g = (math.sqrt(5) - 1) / 2
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = fit_residual(t, d, a), fit_residual(t, d, b)
    for _ in range(40):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = fit_residual(t, d, a)
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = fit_residual(t, d, b)
    return 0.5 * (lo + hi)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


def analyse(out):
    case = tomllib.load(open(os.path.join(out, "structure", "case.resolved.toml"), "rb"))
    fl, st = case["fluid"], case["structure"]
    coarsen = float(case.get("coarsen", 1.0))
    rho, c = float(fl["density"]), float(fl["sound_speed"])
    reg = fl["region"][0]
    # The channel's cross-section: its width in 2D (per metre of depth), its area in 3D.
    three_d = int(case.get("dimension", 3)) == 3
    A = float(reg["max"][0]) - float(reg["min"][0])
    if three_d:
        A *= float(reg["max"][1]) - float(reg["min"][1])
    L = float(reg["max"][-1]) - float(reg["min"][-1])
    k = float(st["stiffness"][-1])
    z_eq = float(st["spring_origin"][-1])
    ssum = json.load(open(os.path.join(out, "structure", "summary.json")))
    fsum = json.load(open(os.path.join(out, "fluid", "summary.json")))
    if "mass_kg" in ssum:
        m = float(ssum["mass_kg"])
    else:  # a run that failed early: the box's area (2D, per metre of depth) times its density
        size = st["shape"][0]["size"]
        m = float(st["density"]) * float(size[0]) * float(size[-1]) * \
            (float(size[1]) if three_d else 1.0)
    mu = m / (rho * A * L)
    w_exact, w0 = exact_root(k, m, rho, A, L, c)
    ts = read_csv(os.path.join(out, "structure", "timeseries.csv"))
    t, z, vz = ts.get("t", []), ts.get("z", []), ts.get("vz", [])
    status = fsum.get("status", "missing")
    res = {"case": fsum.get("case"), "dimension": 3 if three_d else 2, "mu": mu, "mass_kg": m, "stiffness": k, "coarsen": coarsen,
           "spacing_m": float(reg["spacing"]) * coarsen, "sound_speed": c,
           "omega_exact": w_exact, "omega_incompressible": w0,
           "omega_L_over_c": w_exact * L / c, "status": status,
           "fluid_cpu_s": fsum.get("cpu_time_s"), "fluid_steps": fsum.get("steps"),
           "n_particles": fsum.get("n_particles"),
           "structure_wall_s": ssum.get("wall_time_s"),
           "t_reached": t[-1] if t else 0.0, "end_time": float(case["end_time"])}
    cp = fsum.get("coupling", {})
    for key in ("scheme", "acceleration", "iterations_mean", "iterations_max",
                "windows_not_converged", "residual_mean", "residual_max"):
        if key in cp:
            res[key] = cp[key]
    res["dt_mean"] = (t[-1] / len(t)) if t else None
    d = [zi - z_eq for zi in z]
    # Up-crossings of the displacement (linear interpolation between rows).
    ups = [t[i] - d[i] * (t[i + 1] - t[i]) / (d[i + 1] - d[i])
           for i in range(len(d) - 1) if d[i] < 0 <= d[i + 1]]
    if len(ups) >= 2:
        period = (ups[-1] - ups[0]) / (len(ups) - 1)
        res["omega_crossings"] = 2 * math.pi / period
        res["periods_measured"] = len(ups) - 1
        # The frequency: a least-squares fit of a cos(w t) + b sin(w t) + c to the whole record,
        # w refined by golden section about the crossings' estimate (every sample counts, not
        # only the few crossings a short run has).
        res["omega_run"] = fit_frequency(t, d, res["omega_crossings"])
        res["frequency_error"] = res["omega_run"] / w_exact - 1
    # Damping: the half-cycle peaks |d| decay as exp(-zeta w t).
    peaks = []
    for i in range(1, len(d) - 1):
        if abs(d[i]) >= abs(d[i - 1]) and abs(d[i]) > abs(d[i + 1]) and \
                (d[i] - d[i - 1]) * (d[i + 1] - d[i]) < 0:
            peaks.append((t[i], abs(d[i])))
    if len(peaks) >= 3 and "omega_run" in res:
        n = len(peaks)
        mt = sum(p[0] for p in peaks) / n
        ml = sum(math.log(p[1]) for p in peaks) / n
        slope = sum((p[0] - mt) * (math.log(p[1]) - ml) for p in peaks) / \
            sum((p[0] - mt) ** 2 for p in peaks)
        res["damping_ratio"] = -slope / res["omega_run"]
    # Energy: piston kinetic + spring, plus the fluid's kinetic energy (per metre of depth).
    fts = read_csv(os.path.join(out, "fluid", "timeseries.csv"))
    e_s = [0.5 * m * v * v + 0.5 * k * di * di for v, di in zip(vz, d)]
    if e_s:
        ft, fk = fts.get("t", []), fts.get("kinetic_energy", [])

        def fluid_ke(tt):  # the fluid's row nearest in time (its log interval)
            if not ft:
                return 0.0
            j = bisect.bisect_left(ft, tt)
            if j > 0 and (j == len(ft) or tt - ft[j - 1] < ft[j] - tt):
                j -= 1
            return fk[j]
        e = [es + fluid_ke(tt) for es, tt in zip(e_s, t)]
        n5 = max(1, len(e) // 5)
        first, last = max(e[:n5]), max(e[-n5:])
        res["energy_first_fifth_J"] = first
        res["energy_last_fifth_J"] = last
        res["energy_growth"] = last / first if first > 0 else float("inf")
    ok = status == "ok" and res.get("energy_growth", float("inf")) < 1.5 and \
        res["t_reached"] >= res["end_time"] * (1 - 1e-9)
    res["stable"] = bool(ok)
    return res


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    out = argv[1]
    try:
        res = analyse(out)
    except FileNotFoundError as e:
        print(f"piston_report.py: {e.filename}: missing (not an fsi run folder of the piston?)",
              file=sys.stderr)
        return 2
    with open(os.path.join(out, "piston.json"), "w") as f:
        json.dump(res, f, indent=1)
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
