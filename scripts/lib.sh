# Shared helpers for scripts/start.sh and scripts/test.sh: each installs
# what it needs and is missing, and says so.

ensure_wasm_target() {
  if ! rustup target list --installed 2>/dev/null | grep -q '^wasm32-unknown-unknown$'; then
    echo "== installing the wasm32-unknown-unknown Rust target"
    rustup target add wasm32-unknown-unknown
  fi
}

# torch for the Python package's tests (SB3, and the learner's updates
# checked against PyTorch's): the Rust build needs none since issue 37.
# The PyPI wheel is a CUDA build of about 4.7 GB: the first install takes
# ~80 s on a fast link.
TORCH_VERSION="2.13.0"
ensure_torch() {
  local have
  have="$(python3 -c 'import torch; print(torch.__version__.split("+")[0])' 2>/dev/null || true)"
  if [ "$have" != "$TORCH_VERSION" ]; then
    echo "== installing torch==$TORCH_VERSION (a 4.7 GB wheel, ~80 s; found '${have:-none}')"
    python3 -m pip install --quiet "torch==$TORCH_VERSION"
  fi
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

# wasm-pack, pinned: builds the playground (wasm-pack build --target web)
# and runs the wasm-bindgen tests (wasm-pack test --node / --headless
# --chrome). It finds wasm-bindgen-cli of Cargo.lock's version on PATH
# (ensure_wasm_bindgen) instead of downloading one; ~4 min to build.
WASM_PACK_VERSION="0.15.1"
ensure_wasm_pack() {
  ensure_wasm_target
  ensure_wasm_bindgen
  local have
  have="$(wasm-pack --version 2>/dev/null | awk '{print $2}' || true)"
  if [ "$have" != "$WASM_PACK_VERSION" ]; then
    echo "== installing wasm-pack $WASM_PACK_VERSION (found '${have:-none}'; ~4 min)"
    cargo install wasm-pack --version "$WASM_PACK_VERSION"
  fi
}

# The playground's wasm32 build settings, as cargo --config overrides of the
# release profile that wasm-pack --release uses (a wasm32 build has its own
# target directory, so native release builds keep tract at opt-level 3):
# the dependencies optimised for size (tract, ndarray, rustfft, naga, wgpu
# are most of the .wasm), our crates for speed, one codegen unit, no debug
# info (wasm-bindgen drops it anyway). Measured: .wasm 19.2 -> 12.3 MB raw,
# 2.86 -> 2.22 MB brotli, with no measurable change in the page's step or
# actor inference time. No LTO: it made the test links take ~10 min.
WASM_CARGO_CONFIG=(
  --config 'profile.release.package."*".opt-level="s"'
  --config 'profile.release.codegen-units=1'
  --config 'profile.release.debug=false'
)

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
# Why -O1 (measured on this module, docs/playground.md "Size of the .wasm"): on the
# wasm-release build it takes the .wasm from 12.3 to 11.6 MB raw and 2.22
# to 2.20 MB brotli in ~50 s; -Oz takes ~3.5 min and ends at 10.7 MB raw
# but 2.35 MB brotli (its inlining compresses worse; -O3 and -Os likewise),
# and no level runs measurably faster in V8.
WASM_OPT="${STTW_WASM_OPT:--O1}"

# The playground's .wasm and its JS glue in web/pkg: wasm-pack's release
# build (WASM_CARGO_CONFIG), then through npm's wasm-opt (wasm-pack's own
# wasm-opt download is off in crate/wasm/Cargo.toml).
build_wasm() {
  ensure_wasm_pack
  echo "== building the playground (wasm-pack build --target web, wasm32 release)"
  local stage=target/wasm-pack
  wasm-pack --quiet build crate/wasm --target web --release --no-typescript --no-pack --out-dir "$PWD/$stage" -- "${WASM_CARGO_CONFIG[@]}"
  mkdir -p web/pkg
  cp "$stage/sttw.js" web/pkg/sttw.js
  optimise_wasm "$stage/sttw_bg.wasm" web/pkg/sttw_bg.wasm
}

# wasm-opt $WASM_OPT from $1 to $2, unless $2 is what the same input and
# flags gave last time (wasm-opt takes a minute or more on 2 cores).
optimise_wasm() {
  local src="$1" dst="$2" stamp="target/wasm-pack/served.stamp" key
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

# The Python package's virtual environment, target/py-venv: it sees the
# system site-packages, so ensure_torch's torch (4.7 GB) is not installed
# twice; the rest is pinned here. Builds the abi3 wheel of crate/py with
# maturin (release: the benchmark and the TD3 smoke run use it) and
# installs it. Sets PY_VENV.
# ray[tune] for `python -m sttw.study`'s test (Ray Tune's local mode): 2.61.0
# resolves with these gymnasium and numpy pins; on top of the rest it adds
# ~150 MB of wheels (ray 78 MB, pyarrow 53 MB, pandas 12 MB) and took 48 s
# to install into a fresh venv here (2026-12-22).
PY_PACKAGES=(maturin==1.16.0 gymnasium==1.4.0 numpy==2.4.6 stable-baselines3==2.9.2 onnx==1.23.2 pytest==9.2.0 "ray[tune]==2.61.0")
ensure_py_env() {
  ensure_torch
  PY_VENV="$PWD/target/py-venv"
  if [ ! -x "$PY_VENV/bin/python" ]; then
    echo "== creating the Python virtual environment $PY_VENV"
    python3 -m venv --system-site-packages "$PY_VENV"
  fi
  local want name
  for want in "${PY_PACKAGES[@]}"; do
    # `pip show` takes the name without its extras (ray, not ray[tune]).
    name="${want%%==*}"
    if ! "$PY_VENV/bin/python" -m pip show "${name%%\[*}" 2>/dev/null | grep -qx "Version: ${want##*==}"; then
      echo "== installing ${PY_PACKAGES[*]} into $PY_VENV"
      "$PY_VENV/bin/python" -m pip install --quiet "${PY_PACKAGES[@]}"
      break
    fi
  done
  echo "== building the sttw wheel (maturin, abi3, release) and installing it"
  rm -f target/wheels/sttw-*.whl
  VIRTUAL_ENV="$PY_VENV" "$PY_VENV/bin/maturin" build --quiet --release -m crate/py/Cargo.toml -o target/wheels
  "$PY_VENV/bin/python" -m pip install --quiet --force-reinstall --no-deps target/wheels/sttw-*.whl
}
