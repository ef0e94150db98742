#!/usr/bin/python3
"""The added-mass piston study (issue 32; cases/added_mass_piston/README.md): every coupling
scheme at several mass ratios, particle spacings and time steps, each run reported by
scripts/piston_report.py, then a table and a figure.

    scripts/piston_study.py OUT [--mu 10,1,0.1,0.01,0.001] [--coarsen 1,0.5] [--cfl 0.2,0.1]
                            [--schemes staggered,constant,aitken,iqn-ils] [--extra KEY=VALUE]
                            [--tag NAME] [--jobs 1]
    scripts/piston_study.py OUT --table-only      # table.md and piston_study.png from OUT/*/piston.json

Each run: build/bin/fsi run cases/added_mass_piston/piston_2d.toml with the piston's density set
for mu (m = rho_s 0.1 x 0.04 per metre of depth, rho A L = 40 kg/m) and k = (2 pi 2 Hz)^2
(m + rho A L), one fluid thread. A run that fails (particles thrown out, NaN) is reported
unstable with the time it reached.
"""
import argparse
import json
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASE = os.path.join(ROOT, "cases", "added_mass_piston", "piston_2d.toml")
RHO_A_L = 1000.0 * 0.1 * 0.4
PISTON_AREA = 0.1 * 0.04
FREQ = 2.0


def run_one(out, mu, coarsen, cfl, scheme, extra):
    m = mu * RHO_A_L
    k = (2 * math.pi * FREQ) ** 2 * (m + RHO_A_L)
    sets = [f"structure.density={m / PISTON_AREA:.10g}",
            f"structure.stiffness=[0,0,{k:.10g}]", f"coarsen={coarsen}", f"fluid.cfl={cfl}"]
    if scheme != "staggered":
        sets += ["coupling.scheme=implicit", f"coupling.acceleration={scheme}"]
    sets += extra
    cmd = [os.path.join(ROOT, "build", "bin", "fsi"), "run", CASE, "--out", out]
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(out + ".log", "w") as log:
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    rep = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "piston_report.py"), out],
                         capture_output=True, text=True)
    if rep.returncode != 0:
        return {"mu": mu, "coarsen": coarsen, "cfl": cfl, "scheme_name": scheme, "stable": False,
                "status": f"no report (fsi exit {rc}): {rep.stderr.strip()}"}
    res = json.load(open(os.path.join(out, "piston.json")))
    res.update({"cfl": cfl, "scheme_name": scheme, "command": " ".join(cmd[1:]), "fsi_exit": rc,
                "extra": extra})
    json.dump(res, open(os.path.join(out, "piston.json"), "w"), indent=1)
    return res


def fmt(v, f):
    return "-" if v is None else f.format(v)


def table(out):
    rows = []
    for d in sorted(os.listdir(out)):
        p = os.path.join(out, d, "piston.json")
        if os.path.isfile(p):
            r = json.load(open(p))
            r["name"] = d
            rows.append(r)
    rows.sort(key=lambda r: (r.get("spacing_m", 0), r.get("cfl", 0), r.get("scheme_name", ""),
                             -r.get("mu", 0)))
    lines = ["| run | mu | dx (mm) | cfl | scheme | stable | t reached (s) | freq. error | "
             "damping ratio | energy last/first | iterations mean / max | fluid CPU (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        # A run that broke has no frequency, damping or iteration figures worth reading (a few
        # windows of a blow-up).
        if not r.get("stable"):
            for k in ("frequency_error", "damping_ratio", "iterations_mean"):
                r.pop(k, None)
        it = "-" if "iterations_mean" not in r else \
            f"{r['iterations_mean']:.2f} / {r['iterations_max']}"
        lines.append(
            f"| {r['name']} | {r['mu']:g} | {1000 * r.get('spacing_m', 0):g} | {r.get('cfl', 0):g} "
            f"| {r.get('scheme_name', '?')} | {'yes' if r.get('stable') else '**no**'} "
            f"| {fmt(r.get('t_reached'), '{:.3f}')} | {fmt(r.get('frequency_error'), '{:+.2%}')} "
            f"| {fmt(r.get('damping_ratio'), '{:.4f}')} | {fmt(r.get('energy_growth'), '{:.3g}')} "
            f"| {it} | {fmt(r.get('fluid_cpu_s'), '{:.1f}')} |")
    open(os.path.join(out, "table.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return rows
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    groups = {}
    for r in rows:
        groups.setdefault((r.get("scheme_name"), r.get("spacing_m"), r.get("cfl")), []).append(r)
    # Colour: the scheme; line and marker: the spacing and CFL.
    colours = {"staggered": "tab:red", "constant": "tab:orange", "aitken": "tab:green",
               "iqn-ils": "tab:blue"}
    styles = {}
    for (sch, dx, cfl), rs in sorted(groups.items(), key=lambda g: str(g[0])):
        rs = sorted(rs, key=lambda r: r["mu"])
        lab = f"{sch}, dx {1000 * dx:g} mm, cfl {cfl:g}"
        ls, mk = styles.setdefault((dx, cfl), [("-", "o"), ("--", "s"), (":", "^"),
                                               ("-.", "D")][len(styles) % 4])
        kw = dict(color=colours.get(sch, "k"), ls=ls, marker=mk, label=lab)
        st = [r for r in rs if r.get("stable") and "frequency_error" in r]
        if st:
            ax[0].plot([r["mu"] for r in st], [100 * abs(r["frequency_error"]) for r in st], **kw)
        ax[1].plot([r["mu"] for r in rs], [r.get("t_reached", 0) / r.get("end_time", 1) for r in rs],
                   **kw)
    ax[0].set_xscale("log"), ax[0].set_yscale("log")
    ax[0].axhline(1.0, color="k", lw=0.8, ls="--")
    ax[0].set_xlabel("mass ratio mu = m / (rho A L)"), ax[0].set_ylabel("|frequency error| (%)")
    ax[0].set_title("stable runs: frequency against the exact root")
    ax[1].set_xscale("log"), ax[1].set_ylim(0, 1.05)
    ax[1].set_xlabel("mass ratio mu"), ax[1].set_ylabel("fraction of end_time reached")
    ax[1].set_title("stability (1 = ran to the end)")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "piston_study.png"), dpi=110)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--mu", default="10,1,0.1,0.01,0.001")
    ap.add_argument("--coarsen", default="1,0.5")
    ap.add_argument("--cfl", default="0.2,0.1")
    ap.add_argument("--schemes", default="staggered,constant,aitken,iqn-ils")
    ap.add_argument("--extra", action="append", default=[])
    ap.add_argument("--tag", default="")
    ap.add_argument("--table-only", action="store_true")
    ap.add_argument("--rereport", action="store_true",
                    help="run scripts/piston_report.py again on every run of OUT (keeping the "
                         "study's own keys), then the table")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    if a.rereport:
        for d in sorted(os.listdir(a.out)):
            p = os.path.join(a.out, d, "piston.json")
            if not os.path.isfile(p):
                continue
            old = json.load(open(p))
            subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "piston_report.py"),
                            os.path.join(a.out, d)], capture_output=True)
            new = json.load(open(p))
            for k in ("cfl", "scheme_name", "command", "fsi_exit", "extra"):
                if k in old:
                    new[k] = old[k]
            # A folder reported by hand lost them: its name carries scheme and cfl.
            if "scheme_name" not in new:
                new["scheme_name"] = d.split("_mu")[0]
            if "cfl" not in new and "_cfl" in d:
                new["cfl"] = float(d.split("_cfl")[1].split("_")[0])
            json.dump(new, open(p, "w"), indent=1)
        a.table_only = True
    if not a.table_only:
        for coarsen in [float(x) for x in a.coarsen.split(",")]:
            for cfl in [float(x) for x in a.cfl.split(",")]:
                for scheme in a.schemes.split(","):
                    for mu in [float(x) for x in a.mu.split(",")]:
                        name = f"{scheme}_mu{mu:g}_c{coarsen:g}_cfl{cfl:g}{a.tag}"
                        r = run_one(os.path.join(a.out, name), mu, coarsen, cfl, scheme, a.extra)
                        print(f"{name}: stable {r.get('stable')} freq.err "
                              f"{r.get('frequency_error')} iters {r.get('iterations_mean')} "
                              f"cpu {r.get('fluid_cpu_s')}", flush=True)
    table(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
