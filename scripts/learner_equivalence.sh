#!/usr/bin/env bash
# Issue #37's training equivalence: experiments/learner-equivalence/ on
# both learners, seeds 1-3, two runs at a time (one thread each), in the
# background. Run folders live outside the work tree (a fresh checkout
# removes runs/): $STTW_RUNS/learner-equivalence/<learner>-s<seed>, with
# STTW_RUNS=/work/runs by default. A run with a checkpoint is resumed.
# The binary is copied there first, so rebuilding the tree mid-run does not
# change the code a run resumes with. The libtorch arm needs a build with
# libtorch: commit aec12a7, the last one (the runs of the log used it);
# from the commit that removed libtorch on, only the native arm builds.
#   bash scripts/learner_equivalence.sh            # start or resume all six
# Then: sttw select --run DIR --curve (per run) and the log's table.
set -euo pipefail
cd "$(dirname "$0")/.."
if git merge-base --is-ancestor HEAD aec12a7 2>/dev/null; then
  source scripts/lib.sh
  ensure_torch
  export LIBTORCH_USE_PYTORCH=1
  LD_LIBRARY_PATH="$(python3 -c 'import os, torch; print(os.path.dirname(torch.__file__))')/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  export LD_LIBRARY_PATH
  cargo build --release -q -p sttw-cli --features train
else
  cargo build --release -q -p sttw-cli
fi
root="${STTW_RUNS:-/work/runs}/learner-equivalence"
mkdir -p "$root"
bin="$root/sttw-$(git rev-parse --short HEAD)"
[ -x "$bin" ] || cp target/release/sttw "$bin"
one() {
  local learner=$1 seed=$2 out="$root/$1-s$2" resume=()
  mkdir -p "$out"
  { [ -f "$out/checkpoint/state.json" ] || [ -f "$out/checkpoint.old/state.json" ]; } && resume=(--resume)
  OMP_NUM_THREADS=1 "$bin" train --config "experiments/learner-equivalence/$learner.toml" --seed "$seed" \
    --threads 1 --out "$out" "${resume[@]}" >>"$out/train.log" 2>&1 || echo "$learner-s$seed exited $?" >>"$root/queue.log"
  echo "$(date -u +%FT%TZ) $learner-s$seed done" >>"$root/queue.log"
}
export -f one; export root bin
# libtorch's runs are the long ones: each lane starts with one.
printf '%s\n' "libtorch 1" "native 1" "native 2" "libtorch 2" "native 3" "libtorch 3" |
  nohup xargs -P 2 -L 1 bash -c 'one $0 $1' >>"$root/queue.log" 2>&1 &
echo "queue pid $! -> $root/queue.log"
