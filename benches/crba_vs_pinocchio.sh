#!/usr/bin/env bash
# CRBA time against Pinocchio's, alternated in one loop so both see the same machine state
# (benches/README.md, "CRBA"). Each round runs every given `crba_calls` binary, then
# pinbench, each with N calls per batch (15 batches, median); prints per binary the
# median and minimum over rounds and the median over rounds of its ratio to pinbench.
#
#   benches/crba_vs_pinocchio.sh ROUNDS N URDF BASE TIP CRBA_CALLS_BINARY...
#   benches/crba_vs_pinocchio.sh 20 1000 robots/iiwa14.urdf iiwa_link_0 iiwa_link_ee \
#       target/release/examples/crba_calls
#
# On a shared machine keep N small (1000 calls take about 0.5 ms): a batch the scheduler
# interrupts counts the other process's time too.
set -euo pipefail
R=$1; N=$2; U=$3; B=$4; T=$5; shift 5
PIN=${PINBENCH:-$HOME/.cache/pinocchio-bench/pinbench}
field() { python3 -c 'import json, sys; print(json.load(sys.stdin)["crba_ns"])'; }
for _ in $(seq "$R"); do
  for b in "$@"; do echo "$b $("$b" "$U" "$B" "$T" "$N" | field)"; done
  echo "pinbench $("$PIN" "$U" "$T" "$N" | field)"
done | python3 -c '
import statistics as st, sys
runs = {}
for line in sys.stdin:
    name, ns = line.split()
    runs.setdefault(name, []).append(float(ns))
pin = runs["pinbench"]
for name, ns in runs.items():
    line = f"{name}: median {st.median(ns):.1f} ns, min {min(ns):.1f} ns, {len(ns)} rounds"
    if name != "pinbench":
        line += f", ratio to pinbench (median per round) {st.median(a / p for a, p in zip(ns, pin)):.3f}"
    print(line)
'
