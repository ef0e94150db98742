#!/usr/bin/python3
"""The Python structure of the language round-trip benchmark (bench_roundtrip.sh): times each
exchange (fsi_coupling.Structure.exchange: send x, v, receive the forces into a preallocated
array) and prints the median, 10th and 90th percentiles and the mean in microseconds.

    bench_roundtrip.py CASE.toml --endpoint URL --nodes N [--warmup W]
"""
import sys
import time

import numpy as np

import fsi_coupling


def main():
    args = sys.argv[1:]
    nodes = int(args[args.index("--nodes") + 1])
    warmup = int(args[args.index("--warmup") + 1]) if "--warmup" in args else 200
    rest = [a for i, a in enumerate(args)
            if a not in ("--nodes", "--warmup") and (i == 0 or args[i - 1] not in ("--nodes", "--warmup"))]
    with fsi_coupling.Structure([sys.argv[0], *rest], "bench_roundtrip.py") as s:
        s.handshake(nodes, np.arange(nodes, dtype=np.uint32))  # nodes / 8 separate hexahedra
        x, v, f = np.full(3 * nodes, 0.5), np.zeros(3 * nodes), np.zeros(3 * nodes)
        times, n, clock = [], 0, time.perf_counter_ns
        while True:
            t0 = clock()
            if s.exchange(x, v, f) is None:
                break
            if n >= warmup:
                times.append((clock() - t0) / 1000)
            n += 1
        s.goodbye()
    t = np.sort(np.array(times))
    q = lambda p: t[int(p * (len(t) - 1))]
    print(f"{'Python':10s} nodes {nodes}  exchanges {len(t)}  p50 {q(0.5):.1f} us  "
          f"p10 {q(0.1):.1f} us  p90 {q(0.9):.1f} us  mean {t.mean():.1f} us")
    return 0


if __name__ == "__main__":
    fsi_coupling.run_main("bench_roundtrip.py", main)
