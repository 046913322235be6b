#!/usr/bin/env bash
# A/B of two checkouts at the same moment: one process each, pinned to cores 0 and 1 and swapped
# every round, so that both see the same machine (the project's 2-core VM drifts by up to 1.5x within
# minutes, docs/performance.md: runs one after the other cannot resolve a 15 % change). Prints the
# last line of each.
#
#   bash benchmarks/ab.sh OLD_TREE NEW_TREE ROUNDS benchmarks/bench_bend_jam.py --load jam.npz
#
# Each tree runs the command from its own root with PYTHONPATH=.; outputs stay in $AB_OUT
# (default /tmp/ab) as old_ROUND.txt and new_ROUND.txt. Give one thread to each (--threads 1).
set -euo pipefail
old=$(realpath "$1"); new=$(realpath "$2"); rounds=$3; shift 3
out=${AB_OUT:-/tmp/ab}
mkdir -p "$out"
for r in $(seq "$rounds"); do
  a=$(( r % 2 )); b=$(( 1 - a ))
  (cd "$old" && PYTHONPATH=. taskset -c "$a" python "$@" > "$out/old_$r.txt" 2>&1) &
  (cd "$new" && PYTHONPATH=. taskset -c "$b" python "$@" > "$out/new_$r.txt" 2>&1) &
  wait
  echo "round $r old (cpu $a): $(tail -n 1 "$out/old_$r.txt")"
  echo "round $r new (cpu $b): $(tail -n 1 "$out/new_$r.txt")"
done
