#!/usr/bin/env bash
# Packages a training run's actor as the committed model: exports
# models/td3_actor.onnx (+ .json with the run's config, first pass and the
# evaluation table), evaluates it on the five terrains with no noise and
# under scenarios I-III (5 seeded runs each), and copies the learning curves.
# Usage: scripts/package_model.sh runs/NAME
set -euo pipefail
cd "$(dirname "$0")/.."
run="${1:?usage: scripts/package_model.sh runs/NAME}"
source scripts/lib.sh
ensure_torch
export OMP_NUM_THREADS=1
bin=target/train/release/sttw
[ -x "$bin" ] || CARGO_TARGET_DIR=target/train cargo build --release -p sttw --features train
tmp=$(mktemp -d)
"$bin" export --checkpoint "$run" --out "$tmp/actor.onnx"
terrains=training,test1,test2,test3,test4
"$bin" eval --policy "$tmp/actor.onnx" --terrain $terrains --json > "$tmp/none.json"
for s in actuator force perception; do
  "$bin" eval --policy "$tmp/actor.onnx" --terrain $terrains --scenario $s --runs 5 --json > "$tmp/$s.json"
done
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
runs = []
for s in ["none", "actuator", "force", "perception"]:
    runs += json.load(open(f"{d}/{s}.json"))["runs"]
json.dump({"runs": runs}, open(f"{d}/eval.json", "w"), indent=1)
PY
"$bin" export --checkpoint "$run" --out models/td3_actor.onnx --eval-json "$tmp/eval.json"
mkdir -p models/td3-training
cp "$run/episodes.csv" "$run/eval.csv" models/td3-training/
"$bin" plot-training "$run" --out models/td3-training/learning_curve.png
"$bin" eval --policy models/td3_actor.onnx --terrain $terrains --plot-dir models/td3-training/eval-plots > /dev/null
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
