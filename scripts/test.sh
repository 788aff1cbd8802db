#!/usr/bin/env bash
# `npm test`: every test of the project. Installs what it needs.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
ensure_wasm_target

echo "== native tests (unit, integration, doc)"
cargo test --workspace

echo "== training: TD3 smoke run with exact resume, ONNX export checked in tract (libtorch from torch==2.13.0)"
ensure_torch
OMP_NUM_THREADS=1 cargo test -p sttw --features train --lib -- train:: control::onnx_actor

echo "== the core builds for wasm32-unknown-unknown (no CLI, no I/O)"
cargo build -p sttw --lib --no-default-features --target wasm32-unknown-unknown

echo "== the model against the published benchmark"
cargo run -q --release -p sttw -- validate
