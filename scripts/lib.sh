# Shared helpers for scripts/start.sh and scripts/test.sh: each installs
# what it needs and is missing, and says so.

ensure_wasm_target() {
  if ! rustup target list --installed 2>/dev/null | grep -q '^wasm32-unknown-unknown$'; then
    echo "== installing the wasm32-unknown-unknown Rust target"
    rustup target add wasm32-unknown-unknown
  fi
}
