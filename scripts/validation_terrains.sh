#!/usr/bin/env bash
# Writes the validation terrains into DIR and prints their paths, comma-
# separated: generated runways with seeds 3000000+i at difficulty
# 0.3 + 0.6 i / 15 (i = 0..15; training uses seeds 1000000+), keeping those
# the Ryou baseline (global plan + pure pursuit + lean PID) finishes, so
# each is known to be passable.
# Usage: scripts/validation_terrains.sh DIR
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:?usage: scripts/validation_terrains.sh DIR}"
bin=target/release/sttw
[ -x "$bin" ] || cargo build --release -p sttw >&2
mkdir -p "$dir"
kept=()
for i in $(seq 0 15); do
  d=$(python3 -c "print(round(0.3 + 0.6 * $i / 15, 3))")
  f="$dir/v$i.json"
  "$bin" terrain gen --seed $((3000000 + i)) --difficulty "$d" --out "$f" > /dev/null
  end=$("$bin" run --controller ryou --terrain "$f" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['termination'])")
  [ "$end" = finished ] && kept+=("$f")
done
(IFS=,; echo "${kept[*]}")
