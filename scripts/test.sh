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
OMP_NUM_THREADS=1 cargo test -p sttw --features train --lib -- train:: control::onnx_actor cli::ensemble

echo "== the core builds for wasm32-unknown-unknown (no CLI, no I/O)"
cargo build -p sttw --lib --no-default-features --target wasm32-unknown-unknown

echo "== the playground: the wasm build (profile wasm-release, wasm-opt) into web/pkg"
build_wasm

echo "== wasm-bindgen tests: WASM episodes, sensor grids and ONNX actor outputs equal the native fixtures (node, then headless Chromium)"
ensure_chromium
(
  cd crate
  export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner
  wasm_test() { cargo test -p sttw --profile wasm-release --no-default-features --features wasm --target wasm32-unknown-unknown --test wasm_parity --test actor_parity -- --nocapture; }
  wasm_test
  WASM_BINDGEN_USE_BROWSER=1 CHROMEDRIVER=/usr/bin/chromedriver WASM_BINDGEN_TEST_WEBDRIVER_JSON="$PWD/webdriver.json" wasm_test
)

echo "== browser tests of the page (playwright-core driving Debian's Chromium)"
ensure_node_modules
node --test --test-concurrency=1 tests/playground.test.mjs

echo "== the model against the published benchmark"
cargo run -q -p sttw -- validate
