#!/usr/bin/env bash
# Packages a training run's actor as the committed model: exports
# models/td3_actor.onnx (+ .json with the run's recipe and first pass, and
# .eval.json with the evaluation table), evaluates it on the five terrains with no noise and
# under scenarios I-III (5 seeded runs each) and, with no noise, on the
# validation terrains (generated, seeds 3000000-3000015 at difficulties
# 0.30-0.90, those the Ryou baseline finishes: held out from training, for
# choosing among checkpoints without looking at the test terrains), and
# copies the learning curves. Networks (.ot), per-checkpoint plots and
# selection records stay in the run directory (runs/, not in git).
# Usage: [VALIDATION_LISTS=a.txt,b.txt] [AVERAGE_WITH=ck1,ck2,...] scripts/package_model.sh runs/NAME [CHECKPOINT_DIR]
#   (CHECKPOINT_DIR: a kept checkpoint of that run; default its latest.
#   AVERAGE_WITH: more kept checkpoints of the same run; the model is then the
#   mean of their actors and CHECKPOINT_DIR's, as `sttw export --average-with`)
set -euo pipefail
cd "$(dirname "$0")/.."
run="${1:?usage: scripts/package_model.sh runs/NAME [CHECKPOINT_DIR]}"
ck="${2:-$run}"
# The directory holding the checkpoint's state.json and networks (a run
# directory keeps them in checkpoint/, a kept checkpoint directly).
ckdir="$ck"; [ -f "$ckdir/state.json" ] || ckdir="$ck/checkpoint"
source scripts/lib.sh
ensure_torch
export OMP_NUM_THREADS=1
bin=target/release/sttw
cargo build -q --release -p sttw-cli --features train
tmp=$(mktemp -d)
average=()
[ -n "${AVERAGE_WITH:-}" ] && average=(--average-with "$AVERAGE_WITH")
"$bin" export --checkpoint "$ck" "${average[@]}" --out "$tmp/actor.onnx"
# VALIDATION_LISTS: comma-separated files, each listing validation terrain
# files one per line (the sets the checkpoint was chosen on); default: the
# current generator's set, written afresh.
if [ -n "${VALIDATION_LISTS:-}" ]; then
  val=$(for f in ${VALIDATION_LISTS//,/ }; do cat "$f"; done | paste -sd,)
else
  val=$(scripts/validation_terrains.sh "$tmp/val")
fi
terrains=training,test1,test2,test3,test4
"$bin" eval --policy "$tmp/actor.onnx" --terrain $terrains --json > "$tmp/none.json"
for s in actuator force perception; do
  "$bin" eval --policy "$tmp/actor.onnx" --terrain $terrains --scenario $s --runs 5 --json > "$tmp/$s.json"
done
"$bin" eval --policy "$tmp/actor.onnx" --terrain "$val" --json > "$tmp/validation.json"
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
runs = []
for s in ["none", "actuator", "force", "perception", "validation"]:
    runs += json.load(open(f"{d}/{s}.json"))["runs"]
json.dump({"runs": runs}, open(f"{d}/eval.json", "w"), indent=1)
PY
"$bin" export --checkpoint "$ck" "${average[@]}" --out models/td3_actor.onnx --eval-json "$tmp/eval.json"
# The run's logs up to the packaged checkpoint's episode (a kept checkpoint
# is older than the logs).
mkdir -p "$tmp/run" models/td3-training
python3 - "$ckdir" "$run" "$tmp/run" <<'PY'
import json, os, sys
ckdir, run, out = sys.argv[1:]
n = json.load(open(os.path.join(ckdir, "state.json")))["episodes"]
for name in ["episodes.csv", "eval.csv"]:
    lines = open(os.path.join(run, name)).read().splitlines()
    keep = [lines[0]] + [l for l in lines[1:] if int(l.split(",")[0]) <= n]
    open(os.path.join(out, name), "w").write("\n".join(keep) + "\n")
PY
cp "$tmp/run/episodes.csv" "$tmp/run/eval.csv" models/td3-training/
"$bin" plot-training "$tmp/run" --out models/td3-training/learning_curve.png
python3 - "$tmp/eval.json" <<'PY'
import json, sys, collections
runs = json.load(open(sys.argv[1]))["runs"]
t = collections.OrderedDict()
for r in runs:
    k = (r["terrain"], r["scenario"])
    t.setdefault(k, []).append(r)
print("| terrain | scenario | passed | ends |")
print("|---|---|---|---|")
for (terrain, scen), rs in t.items():
    ends = ", ".join(f'{r["termination"]} {r["distance_m"]:.1f} m' for r in rs if not r["completed"])
    print(f'| {terrain} | {scen} | {sum(r["completed"] for r in rs)}/{len(rs)} | {ends or "-"} |')
PY
