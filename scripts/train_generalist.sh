#!/usr/bin/env bash
# Launches (or resumes, where a checkpoint exists) the generalist recipe
# for each seed given (default: 1 2), side by side, one thread
# each, in the background; logs go to runs/generalist-sS/train.log.
#   bash scripts/train_generalist.sh [SEED...]
# Then, per seed: target/release/sttw select --run runs/generalist-sS
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
cargo build --release -q -p sttw-cli
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2)
for s in "${seeds[@]}"; do
  out="runs/generalist-s$s"
  mkdir -p "$out"
  resume=()
  [ -f "$out/checkpoint/state.json" ] || [ -f "$out/checkpoint.old/state.json" ] && resume=(--resume)
  OMP_NUM_THREADS=1 nohup target/release/sttw train --config experiments/generalist.toml --seed "$s" --threads 1 \
    --out "$out" "${resume[@]}" >>"$out/train.log" 2>&1 &
  echo "seed $s: pid $! -> $out/train.log ${resume[*]}"
done
