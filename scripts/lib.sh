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
