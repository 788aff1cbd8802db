# Shared helpers for scripts/start.sh and scripts/test.sh: each installs
# what it needs and is missing, and says so.

ensure_wasm_target() {
  if ! rustup target list --installed 2>/dev/null | grep -q '^wasm32-unknown-unknown$'; then
    echo "== installing the wasm32-unknown-unknown Rust target"
    rustup target add wasm32-unknown-unknown
  fi
}

# libtorch for the `train` feature (tch 0.26 needs exactly torch 2.13.0).
# The PyPI wheel is a CUDA build of about 4.7 GB: the first install takes
# ~80 s on a fast link. Exports LIBTORCH_USE_PYTORCH=1 (tch's build script
# then finds libtorch inside the Python package) and puts torch's lib/ on
# LD_LIBRARY_PATH for the test and training binaries.
TORCH_VERSION="2.13.0"
ensure_torch() {
  local have
  have="$(python3 -c 'import torch; print(torch.__version__.split("+")[0])' 2>/dev/null || true)"
  if [ "$have" != "$TORCH_VERSION" ]; then
    echo "== installing torch==$TORCH_VERSION (a 4.7 GB wheel, ~80 s; found '${have:-none}')"
    python3 -m pip install --quiet "torch==$TORCH_VERSION"
  fi
  export LIBTORCH_USE_PYTORCH=1
  local lib
  lib="$(python3 -c 'import os, torch; print(os.path.join(os.path.dirname(torch.__file__), "lib"))' 2>/dev/null)"
  export LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
}

# The wasm-bindgen CLI (wasm-bindgen and wasm-bindgen-test-runner) at the
# version of the wasm-bindgen crate in Cargo.lock (they must match). Built
# from source (~5 min on 2 cores); `--locked` does not build with our registry.
ensure_wasm_bindgen() {
  local want have
  want="$(grep -A1 '^name = "wasm-bindgen"$' Cargo.lock | sed -n 's/^version = "\(.*\)"/\1/p' | head -1)"
  # `|| true`: with no wasm-bindgen yet the pipeline fails, and under the
  # callers' `set -eo pipefail` that would end the script without a word.
  have="$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)"
  if [ "$have" != "$want" ]; then
    echo "== installing wasm-bindgen-cli $want (found '${have:-none}'; ~5 min)"
    cargo install wasm-bindgen-cli --version "$want"
  fi
}

# Debian's Chromium and chromedriver for the browser tests (never a
# downloaded browser).
ensure_chromium() {
  if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
    echo "== installing chromium and chromium-driver from Debian"
    if [ "$(id -u)" = 0 ]; then apt-get install -y chromium chromium-driver; else sudo apt-get install -y chromium chromium-driver; fi
  fi
}

# The npm packages of package.json: playwright-core (the browser tests) and
# binaryen (wasm-opt for the served .wasm; Debian's binaryen 108 breaks this
# module, npm's 132 works: its wasm-opt runs under node).
ensure_node_modules() {
  if [ ! -d node_modules/playwright-core ] || [ ! -x node_modules/.bin/wasm-opt ]; then
    echo "== installing the npm packages (playwright-core, binaryen)"
    npm install --no-audit --no-fund
  fi
}

# wasm-opt's flags for the served .wasm; STTW_WASM_OPT=off serves
# wasm-bindgen's output as it is (with the function names, for debugging).
# Why -O1 (measured on this module, README "The playground"): on the
# wasm-release build it takes the .wasm from 12.3 to 11.6 MB raw and 2.22
# to 2.20 MB brotli in ~50 s; -Oz takes ~3.5 min and ends at 10.7 MB raw
# but 2.35 MB brotli (its inlining compresses worse; -O3 and -Os likewise),
# and no level runs measurably faster in V8.
WASM_OPT="${STTW_WASM_OPT:--O1}"

# The playground's .wasm and its JS glue in web/pkg: the served build, in
# the wasm-release profile (Cargo.toml: dependencies optimised for size, no
# LTO), then through wasm-opt (the wasm-bindgen tests share the profile but
# not wasm-opt).
build_wasm() {
  ensure_wasm_target
  ensure_wasm_bindgen
  echo "== building the playground (wasm32, profile wasm-release)"
  # The lib is an rlib for native users: `cargo rustc` links it as a cdylib.
  cargo rustc -q -p sttw --lib --profile wasm-release --no-default-features --features wasm --target wasm32-unknown-unknown --crate-type cdylib
  local stage=target/wasm-bindgen
  wasm-bindgen --target web --out-dir "$stage" --no-typescript target/wasm32-unknown-unknown/wasm-release/sttw.wasm
  mkdir -p web/pkg
  cp "$stage/sttw.js" web/pkg/sttw.js
  optimise_wasm "$stage/sttw_bg.wasm" web/pkg/sttw_bg.wasm
}

# wasm-opt $WASM_OPT from $1 to $2, unless $2 is what the same input and
# flags gave last time (wasm-opt takes a minute or more on 2 cores).
optimise_wasm() {
  local src="$1" dst="$2" stamp="target/wasm-bindgen/served.stamp" key
  key="$(sha256sum "$src" | cut -d' ' -f1) $WASM_OPT"
  if [ -f "$dst" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$key $(sha256sum "$dst" | cut -d' ' -f1)" ]; then
    echo "== $dst is already this build through wasm-opt $WASM_OPT"
    return
  fi
  if [ "$WASM_OPT" = off ]; then
    cp "$src" "$dst"
  else
    ensure_node_modules
    echo "== wasm-opt $WASM_OPT (binaryen from npm, about 1 min on 2 cores)"
    # shellcheck disable=SC2086  # the flags are words
    node_modules/.bin/wasm-opt $WASM_OPT "$src" -o "$dst.tmp"
    mv "$dst.tmp" "$dst"
  fi
  echo "$key $(sha256sum "$dst" | cut -d' ' -f1)" > "$stamp"
}
