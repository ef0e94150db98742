#!/usr/bin/python3
"""Where a multi-resolution run's pair work goes, level by level, and what per-level time steps
could save at most (issue 22: "per-level time stepping, if it pays").

    scripts/level_cost.py OUT [--every K] [--json PATH]

OUT is an `fsi run` or `fluid_mps --out` folder (OUT/fluid/particles.xdmf or
OUT/particles.xdmf). For every K-th frame: the particles per level and the share of the
candidate pairs (|r_ij| < r_e max(l_i, l_j), the fluid list's pairs, r_e = radius_factor from the
run's case.resolved.toml) that sit in each level's rows. The passes gather along those rows, so
the share is the level's part of the pair work (a fine row's coarse neighbour counts once here;
the solver evaluates its virtual points, Eq. 14-15, so the coarse-neighbour share is if anything
larger in time).

The bound: with a CFL step dt ~ l / c (c fixed: the weakly compressible sound speed), the run
steps at the finest spacing present l_min (Solver::stable_dt); a level of spacing l could step
l / l_min times longer, so its rows would be evaluated l_min / l as often.
saving <= sum over levels of share_l (1 - l_min / l), before any cost of synchronising the levels
(the fine particles next to coarse ones need the coarse state between the coarse steps).
"""
import argparse
import json
import os
import re
import sys

import numpy as np

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None


def frames(out):
    for sub in ("fluid", "."):
        xdmf = os.path.join(out, sub, "particles.xdmf")
        if os.path.exists(xdmf):
            break
    else:
        sys.exit(f"level_cost: {out}: no particles.xdmf (fluid/particles.xdmf or particles.xdmf)")
    text = open(xdmf).read()
    res = []
    for g in re.split(r"<Grid Name=\"[^\"]*\" GridType=\"Uniform\">", text)[1:]:
        tm = re.search(r"<Time Value=\"([^\"]+)\"", g)
        fm = re.search(r"([\w./-]+\.h5):/position", g)
        if tm and fm:
            res.append((float(tm.group(1)), os.path.join(os.path.dirname(xdmf), fm.group(1))))
    return res, os.path.dirname(xdmf)


def radius_factor(folder):
    path = os.path.join(folder, "case.resolved.toml")
    if tomllib and os.path.exists(path):
        with open(path, "rb") as f:
            return float(tomllib.load(f).get("fluid", {}).get("radius_factor", 2.1))
    return 2.1


def row_lengths(x, l, re_factor):
    """Pairs |r_ij| < re max(l_i, l_j), j != i, per particle i (bucket grid of the largest cut)."""
    n = len(l)
    cut = re_factor * l.max()
    key = np.floor((x - x.min(axis=0)) / cut).astype(np.int64)
    dims = key.max(axis=0) + 1
    flat = (key[:, 0] * dims[1] + key[:, 1]) * dims[2] + key[:, 2]
    order = np.argsort(flat, kind="stable")
    fs = flat[order]
    rows = np.zeros(n, dtype=np.int64)
    cells, start = np.unique(fs, return_index=True)
    end = np.append(start[1:], len(fs))
    where = {c: (s, e) for c, s, e in zip(cells, start, end)}
    offs = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]
    for c, s, e in zip(cells, start, end):
        i = order[s:e]
        ci = np.array([c // (dims[1] * dims[2]), (c // dims[2]) % dims[1], c % dims[2]])
        js = []
        for o in offs:
            q = ci + o
            if np.any(q < 0) or np.any(q >= dims):
                continue
            r = where.get((q[0] * dims[1] + q[1]) * dims[2] + q[2])
            if r:
                js.append(order[r[0]:r[1]])
        j = np.concatenate(js)
        d2 = ((x[i, None, :] - x[None, j, :]) ** 2).sum(axis=2)
        lim = re_factor * np.maximum(l[i, None], l[None, j])
        rows[i] = (d2 < lim * lim).sum(axis=1) - 1
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--every", type=int, default=1, help="every K-th frame (default 1)")
    ap.add_argument("--json", help="write the table here too")
    a = ap.parse_args()
    import h5py
    fr, folder = frames(a.out)
    ref = radius_factor(folder)
    table = []
    print(f"r_e = {ref} max(l_i, l_j)")
    print(f"{'t (s)':>7} {'particles':>9}  per level (spacing mm: count, pair share)  bound")
    for t, path in fr[::max(1, a.every)]:
        with h5py.File(path, "r") as h:
            x = h["position"][:]
            l = h["spacing"][:]
        if len(l) == 0:
            continue
        rows = row_lengths(x, l, ref)
        total = max(1, rows.sum())
        levels = sorted(set(np.round(l, 9)))
        lmin = levels[0]  # the step is the finest spacing present's (Solver::stable_dt)
        per, bound = [], 0.0
        for s in levels:
            m = np.isclose(l, s, rtol=1e-6)
            share = rows[m].sum() / total
            bound += share * (1.0 - lmin / s)
            per.append({"spacing_m": float(s), "particles": int(m.sum()), "pair_share": share})
        table.append({"t_s": t, "particles": int(len(l)), "levels": per,
                      "multirate_saving_bound": bound})
        cols = "  ".join(f"{p['spacing_m'] * 1e3:.2f}: {p['particles']}, {p['pair_share']:.3f}"
                         for p in per)
        print(f"{t:7.3f} {len(l):9d}  {cols}  {bound:.3f}")
    if table:
        mean = float(np.mean([r["multirate_saving_bound"] for r in table]))
        print(f"mean bound over the frames: {mean:.3f}")
    if a.json:
        with open(a.json, "w") as o:
            json.dump({"run": os.path.abspath(a.out), "radius_factor": ref, "frames": table}, o,
                      indent=2)
            o.write("\n")


if __name__ == "__main__":
    main()
