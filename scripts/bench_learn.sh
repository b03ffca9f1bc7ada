#!/bin/bash
# Learning throughput: the same short learning run (default settings, UPDATES updates) with 1 and
# with 2 threads, back to back; prints rollouts/s of each and the speed-up.  The machines are noisy:
# compare only the two numbers of one run.
#   scripts/bench_learn.sh [UPDATES=5] [SPEED=1.0]
set -euo pipefail
cd "$(dirname "$0")/.."
updates=${1:-5}
speed=${2:-1.0}
bin=build/gaitlab
[ -x "$bin" ] || scripts/build.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A rate wall
for t in 1 2; do
  s=$(date +%s.%N)
  "$bin" learn --speed "$speed" --updates "$updates" --threads "$t" --out "$tmp/t$t" --quiet --json \
    --set learn.validate=0 > "$tmp/t$t.json"
  e=$(date +%s.%N)
  wall[$t]=$(python3 -c "print(f'{$e-$s:.1f}')")
  rate[$t]=$(python3 -c "import json; print(f\"{json.load(open('$tmp/t$t.json'))['rollouts_per_second']:.2f}\")")
  echo "threads $t: ${wall[$t]} s wall, ${rate[$t]} rollouts/s (episode 6 s, $updates updates x 11 rollouts)"
done
python3 -c "print(f'speed-up 1 -> 2 threads: {${rate[2]}/${rate[1]}:.2f}x')"
