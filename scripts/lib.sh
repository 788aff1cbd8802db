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
  have="$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')"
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

# The playground's .wasm (release, no LTO) and its JS glue in web/pkg.
build_wasm() {
  ensure_wasm_target
  ensure_wasm_bindgen
  echo "== building the playground (wasm32, release)"
  # The lib is an rlib for native users: `cargo rustc` links it as a cdylib.
  cargo rustc -q -p sttw --lib --release --no-default-features --features wasm --target wasm32-unknown-unknown --crate-type cdylib
  wasm-bindgen --target web --out-dir web/pkg --no-typescript target/wasm32-unknown-unknown/release/sttw.wasm
}
