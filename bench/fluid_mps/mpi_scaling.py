#!/usr/bin/env python3
"""Strong scaling of fluid_mps over MPI ranks, beside OpenMP threads on one rank.

Runs the 3D dam break (cases/dam_break/dam_break.toml) at one resolution for a short time, as
1 rank x 1 thread, N ranks x 1 thread and 1 rank x N threads, one run at a time, and prints the
wall time per step, the parallel efficiency against the one-core run, and the halo's share of
the particles and of the time (summary.json: per_rank). Writes DIR/scaling.json.

  bench/fluid_mps/mpi_scaling.py --build build --out /tmp/scaling [--coarsen 0.5] [--ranks 2]

coarsen 0.5 is 128,000 particles (the issue's "about 100,000"); coarsen 1, 16,000.
"""
import argparse
import json
import os
import subprocess
import sys


def run(cmd, env):
    print("+", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"mpi_scaling: {' '.join(cmd)} failed ({r.returncode}): {r.stderr[-2000:]}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", required=True)
    ap.add_argument("--coarsen", type=float, default=0.5)
    ap.add_argument("--end-time", type=float, default=0.005)
    ap.add_argument("--ranks", type=int, default=2)
    a = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    case = os.path.join(here, "..", "..", "cases", "dam_break", "dam_break.toml")
    exe = os.path.join(a.build, "bin", "fluid_mps")
    sets = ["--set", f"coarsen={a.coarsen}", "--set", f"end_time={a.end_time}",
            "--set", "output.frame_interval=0"]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    n = a.ranks
    configs = [("1 rank x 1 thread", 1, 1), (f"{n} ranks x 1 thread", n, 1),
               (f"1 rank x {n} threads", 1, n)]
    rows = []
    for name, ranks, threads in configs:
        out = os.path.join(a.out, f"r{ranks}_t{threads}")
        e = dict(env, OMP_NUM_THREADS=str(threads))
        cmd = [exe, case, "--out", out] + sets
        if ranks > 1:
            cmd = ["mpirun", "-n", str(ranks), "--bind-to", "core"] + cmd
        run(cmd, e)
        s = json.load(open(os.path.join(out, "summary.json")))
        row = {"config": name, "ranks": ranks, "threads": threads,
               "particles": s["n_particles"], "steps": s["steps"],
               "wall_s": s["wall_time_s"], "wall_per_step_s": s["wall_time_s"] / s["steps"],
               "cpu_s": s["cpu_time_s"]}
        pr = s.get("per_rank")
        if pr:
            row["halo_share_of_particles"] = sum(pr["halo_particles"]) / sum(pr["owned_particles"])
            row["halo_refresh_share_of_wall"] = max(pr["halo_refresh_s"]) / s["wall_time_s"]
            row["distribute_share_of_wall"] = max(pr["distribute_s"]) / s["wall_time_s"]
            row["distributions"] = max(pr["distributions"])
        rows.append(row)
    base = rows[0]["wall_per_step_s"]
    for r in rows:
        cores = r["ranks"] * r["threads"]
        r["speedup"] = base / r["wall_per_step_s"]
        r["efficiency"] = r["speedup"] / cores
    print(f"\n{rows[0]['particles']:,} particles, {rows[0]['steps']} steps")
    print("| configuration | wall s / step | speed-up | efficiency | halo / owned particles | halo refresh / wall | distributions |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        h = f"{r['halo_share_of_particles']:.3f}" if "halo_share_of_particles" in r else "-"
        hr = f"{r['halo_refresh_share_of_wall']:.3f}" if "halo_refresh_share_of_wall" in r else "-"
        d = str(r.get("distributions", "-"))
        print(f"| {r['config']} | {r['wall_per_step_s']:.4f} | {r['speedup']:.2f} | {r['efficiency']:.2f} | {h} | {hr} | {d} |")
    json.dump(rows, open(os.path.join(a.out, "scaling.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
