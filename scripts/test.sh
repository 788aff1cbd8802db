#!/usr/bin/env bash
# `npm test`: every test of the project. Installs what it needs.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
ensure_wasm_target

echo "== code habits: cargo fmt --check, then clippy -D warnings on every crate and target (native, and the page's wasm32 build)"
cargo fmt --all -- --check
cargo clippy -q --workspace --all-targets -- -D warnings
cargo clippy -q -p sttw-wasm --target wasm32-unknown-unknown -- -D warnings

echo "== native tests: sttw-core, sttw-render, sttw-wasm natively, sttw-nn (finite-difference checks, pinned updates), sttw-train (every algorithm trains and resumes exactly, ONNX export checked in tract), sttw-cli (unit, integration, doc)"
cargo test -p sttw-core -p sttw-render -p sttw-wasm -p sttw-nn -p sttw-train -p sttw-cli

echo "== the playground: wasm-pack build into web/pkg (wasm-opt from npm)"
build_wasm

echo "== wasm-bindgen tests: WASM episodes, sensor grids and ONNX actor outputs equal the native fixtures (wasm-pack test: node, then headless Chromium)"
ensure_chromium
(
  cd crate/wasm
  export WASM_BINDGEN_TEST_WEBDRIVER_JSON="$PWD/webdriver.json"
  wasm-pack test --node --release -- "${WASM_CARGO_CONFIG[@]}" --test wasm_parity --test actor_parity
  # The suites are configured for node; WASM_BINDGEN_USE_BROWSER runs them in the browser too.
  WASM_BINDGEN_USE_BROWSER=1 wasm-pack test --headless --chrome --chromedriver /usr/bin/chromedriver --release -- "${WASM_CARGO_CONFIG[@]}" --test wasm_parity --test actor_parity
)
echo "== wasm-bindgen tests of sttw-nn: four TD3 updates in WASM equal the native ones (node, then headless Chromium)"
(
  cd crate/nn
  export WASM_BINDGEN_TEST_WEBDRIVER_JSON="$PWD/../wasm/webdriver.json"
  wasm-pack test --node --release -- --test native_and_wasm
  WASM_BINDGEN_USE_BROWSER=1 wasm-pack test --headless --chrome --chromedriver /usr/bin/chromedriver --release -- --test native_and_wasm
)

echo "== the development server (scripts/serve.py): bad requests, HEAD, listings, symlinks, load, slow clients"
python3 -m unittest tests/test_serve.py

echo "== browser tests of the page (playwright-core driving Debian's Chromium)"
ensure_node_modules
node --test --test-concurrency=1 tests/*.test.mjs

echo "== the Python package (crate/py): wheel into target/py-venv; pytest: check_env, vector env = SyncVectorEnv, Python episodes = sttw run traces, SB3 TD3 smoke run exported to ONNX driving sttw eval, the learner's four updates against PyTorch's"
ensure_py_env
PYO3_PYTHON="$PY_VENV/bin/python" cargo test -q -p sttw-py
cargo build -q -p sttw-cli
STTW_BIN="$PWD/target/debug/sttw" OMP_NUM_THREADS=1 "$PY_VENV/bin/python" -m pytest -q -p no:cacheprovider crate/py/tests

echo "== the model against the published benchmark"
cargo run -q -p sttw-cli -- validate
