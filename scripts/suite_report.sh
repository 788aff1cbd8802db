#!/usr/bin/env bash
# The benchmark tables of a policy and of the baselines on a split, as JSON
# reports (sttw eval --suite ... --json), one per controller and scenario:
#   bash scripts/suite_report.sh POLICY.onnx OUT_DIR [SPLIT=suites/test] [RUNS=1]
# TD3 under every scenario; the planners (ryou, rrt, apf) and the lean PID
# with no noise, and Ryou and RRT* under every scenario. Prints each table.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
policy=$1 out=$2 split=${3:-suites/test} runs=${4:-1}
mkdir -p "$out"
sttw=target/release/sttw
[ -x "$sttw" ] || cargo build --release -q -p sttw-cli
name=$(basename "$split")
for sc in none actuator force perception; do
  "$sttw" eval --suite "$split" --policy "$policy" --scenario "$sc" --runs "$runs" --json >"$out/$name-td3-$sc.json"
  "$sttw" eval --suite "$split" --policy "$policy" --scenario "$sc" --runs "$runs"
done
for c in ryou rrt apf pid; do
  for sc in none actuator force perception; do
    case "$c/$sc" in apf/none|pid/none|ryou/*|rrt/*) ;; *) continue ;; esac
    "$sttw" eval --suite "$split" --controller "$c" --scenario "$sc" --runs "$runs" --json >"$out/$name-$c-$sc.json"
  done
done
echo "reports in $out"
