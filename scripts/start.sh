#!/usr/bin/env bash
# `npm start`: builds the browser playground (the Rust core in WebAssembly,
# drawn with wgpu) and serves it on 127.0.0.1. Installs what is missing:
# the wasm32 Rust target, wasm-bindgen-cli (at Cargo.lock's version) and the
# npm packages (binaryen's wasm-opt).
# PORT=8080 by default.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
build_wasm
ls -l web/pkg/sttw_bg.wasm | awk '{printf "== web/pkg/sttw_bg.wasm: %.1f MB\n", $5 / 1e6}'
echo "== serving web/ and models/ (Ctrl-C stops)"
exec python3 scripts/serve.py --port "${PORT:-8080}"
