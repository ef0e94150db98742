#!/usr/bin/env bash
# One exchange's round trip from Python against C++ (issue 20): the same echo fluid
# (bench_roundtrip_fluid) answers a structure written with the C++ API, the C API and the Python
# module (ctypes over the C API), over ipc:// and tcp://, alternately, ROUNDS times.
#   bench/coupling/bench_roundtrip.sh [BUILD_DIR] [NODES] [EXCHANGES] [ROUNDS]
# Prints one line per run: p50 / p10 / p90 / mean in microseconds (bench/coupling/README.md).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../../build}" && pwd)
nodes=${2:-3200}
exchanges=${3:-5000}
rounds=${4:-3}
case_file=$here/roundtrip.toml
export PYTHONPATH=$build/python OMP_NUM_THREADS=1
for round in $(seq "$rounds"); do
  for transport in ipc tcp; do
    for who in cpp c python; do
      if [ "$transport" = ipc ]; then
        ep=ipc:///tmp/fsi-bench-roundtrip-$$.ipc
      else
        ep=tcp://127.0.0.1:$((20000 + RANDOM % 20000))
      fi
      "$build/bin/bench_roundtrip_fluid" "$case_file" --out /tmp/fsi-bench-rt-fluid-$$ \
        --endpoint "$ep" --windows "$((exchanges + 200))" &
      fluid=$!
      if [ "$who" = python ]; then
        line=$(/usr/bin/python3 "$here/bench_roundtrip.py" "$case_file" --out /tmp/fsi-bench-rt-$$ \
          --endpoint "$ep" --nodes "$nodes")
      else
        line=$("$build/bin/bench_roundtrip_structure" "$case_file" --out /tmp/fsi-bench-rt-$$ \
          --endpoint "$ep" --nodes "$nodes" --api "$who")
      fi
      wait "$fluid"
      echo "round $round $transport  $line"
    done
  done
done
rm -rf /tmp/fsi-bench-rt-$$ /tmp/fsi-bench-rt-fluid-$$
