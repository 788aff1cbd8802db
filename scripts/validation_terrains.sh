#!/usr/bin/env bash
# Writes the validation terrains into DIR and prints their paths, comma-
# separated: generated runways with seeds SEED_BASE+i at difficulty
# 0.3 + 0.6 i / (COUNT - 1) (i = 0..COUNT-1; defaults 3000000 and 16;
# training uses seeds 1000000+), keeping those the Ryou baseline (global
# plan + pure pursuit + lean PID) finishes, so each is known to be passable.
# Usage: scripts/validation_terrains.sh DIR [SEED_BASE] [COUNT]
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:?usage: scripts/validation_terrains.sh DIR [SEED_BASE] [COUNT]}"
base="${2:-3000000}"
count="${3:-16}"
case "$base$count" in *[!0-9]*) echo "SEED_BASE and COUNT must be whole numbers" >&2; exit 2 ;; esac
[ "$count" -ge 2 ] || { echo "COUNT must be at least 2" >&2; exit 2; }
[ "$base" -ge 2000000 ] || { echo "SEED_BASE below 2000000 would meet the training seeds (1000000+)" >&2; exit 2; }
bin=target/release/sttw
[ -x "$bin" ] || cargo build --release -p sttw-cli >&2
mkdir -p "$dir"
kept=()
for i in $(seq 0 $((count - 1))); do
  d=$(python3 -c "print(round(0.3 + 0.6 * $i / ($count - 1), 3))")
  f="$dir/v$i.json"
  "$bin" terrain gen --seed $((base + i)) --difficulty "$d" --out "$f" > /dev/null
  end=$("$bin" run --controller ryou --terrain "$f" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['termination'])")
  [ "$end" = finished ] && kept+=("$f")
done
(IFS=,; echo "${kept[*]}")
