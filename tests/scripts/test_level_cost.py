#!/usr/bin/python3
"""scripts/level_cost.py against brute force on a synthetic two-level frame (ctest
test_level_cost): the pair rows (|r_ij| < r_e max(l_i, l_j)), the shares per level and the
bound sum share_l (1 - l_min / l). Fails with a message and exit 1."""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TOOL = os.path.normpath(os.path.join(HERE, "..", "..", "scripts", "level_cost.py"))


def fail(msg):
    print("test_level_cost: FAIL: " + msg)
    sys.exit(1)


def main():
    import h5py
    rng = np.random.default_rng(7)
    # A fine block (10 mm) beside a coarse one (20 mm), jittered, in 3D; r_e = 2.1 l.
    fine = np.array([[0.01 * (i + 0.5), 0.01 * (j + 0.5), 0.01 * (k + 0.5)]
                     for i in range(8) for j in range(6) for k in range(6)])
    coarse = np.array([[0.08 + 0.02 * (i + 0.5), 0.02 * (j + 0.5), 0.02 * (k + 0.5)]
                       for i in range(5) for j in range(3) for k in range(3)])
    x = np.vstack([fine, coarse]) + rng.uniform(-0.002, 0.002, (len(fine) + len(coarse), 3))
    l = np.concatenate([np.full(len(fine), 0.01), np.full(len(coarse), 0.02)])
    with tempfile.TemporaryDirectory() as d:
        os.makedirs(os.path.join(d, "fluid", "particles"))
        with h5py.File(os.path.join(d, "fluid", "particles", "frame_000000.h5"), "w") as h:
            h["position"] = x
            h["spacing"] = l
        with open(os.path.join(d, "fluid", "particles.xdmf"), "w") as f:
            f.write('<Xdmf><Domain><Grid GridType="Collection" CollectionType="Temporal">\n'
                    '<Grid Name="particles" GridType="Uniform"><Time Value="0.5"/>\n'
                    '<DataItem Format="HDF">particles/frame_000000.h5:/position</DataItem>\n'
                    '</Grid></Grid></Domain></Xdmf>\n')
        with open(os.path.join(d, "fluid", "case.resolved.toml"), "w") as f:
            f.write("[fluid]\nradius_factor = 2.1\n")
        out = os.path.join(d, "cost.json")
        r = subprocess.run(["/usr/bin/python3", TOOL, d, "--json", out], capture_output=True,
                           text=True)
        if r.returncode != 0:
            fail("level_cost.py exited with %d: %s" % (r.returncode, r.stderr))
        got = json.load(open(out))
    if got["radius_factor"] != 2.1 or len(got["frames"]) != 1:
        fail("radius factor or frame count: %s" % got)
    fr = got["frames"][0]
    if abs(fr["t_s"] - 0.5) > 1e-12 or fr["particles"] != len(l):
        fail("time or count: %s" % fr)
    # Brute force.
    dist = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    lim = 2.1 * np.maximum(l[:, None], l[None, :])
    rows = (dist < lim).sum(axis=1) - 1
    share_f = rows[l == 0.01].sum() / rows.sum()
    share_c = rows[l == 0.02].sum() / rows.sum()
    lev = {round(p["spacing_m"], 6): p for p in fr["levels"]}
    if lev[0.01]["particles"] != len(fine) or lev[0.02]["particles"] != len(coarse):
        fail("particles per level: %s" % fr["levels"])
    for s, want in ((0.01, share_f), (0.02, share_c)):
        if abs(lev[s]["pair_share"] - want) > 1e-12:
            fail("pair share of %g m: %.15f, brute force %.15f" % (s, lev[s]["pair_share"], want))
    bound = share_c * (1 - 0.01 / 0.02)
    if abs(fr["multirate_saving_bound"] - bound) > 1e-12:
        fail("bound %.15f, expected %.15f" % (fr["multirate_saving_bound"], bound))
    if not (0.05 < share_c < 0.95):
        fail("the synthetic frame should have both levels' rows: coarse share %.3f" % share_c)
    print("test_level_cost: ok (coarse rows %.3f of the pairs, bound %.3f)" % (share_c, bound))


if __name__ == "__main__":
    main()
