#!/usr/bin/env bash
# `npm start`: the main job. Until the browser playground lands, a native
# demo: the bike model's validation, the robot's stability, and a speed check.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
cargo build -q --release -p sttw
mkdir -p runs
./target/release/sttw validate
./target/release/sttw eigen --bike robot --speed 6.944
./target/release/sttw eigen --bike robot --sweep 0:10:0.05 --plot runs/robot-eigen.png | tail -1
./target/release/sttw bench
