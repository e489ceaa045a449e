#!/usr/bin/env bash
# Runs every test of hstmm. This is the README's test command; .ci/run calls it.
set -euo pipefail
cd "$(dirname "$0")/.."

# The editor's tests render on a software Vulkan device (lavapipe), and the glTF export is
# imported by Blender (tests/export_clients.rs; its glTF add-on needs numpy): install them when
# missing.
packages=(mesa-vulkan-drivers libvulkan1 blender python3-numpy)
missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    echo "installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  else
    echo "error: the tests need ${missing[*]}; run this script as root to install them" >&2
    exit 1
  fi
fi
# The Khronos glTF validator, from the npm registry, beside the build (tests/export_clients.rs).
validator_version=2.0.0-dev.3.10
if ! grep -qs "\"version\": \"$validator_version\"" \
    target/client-tools/node_modules/gltf-validator/package.json; then
  echo "installing gltf-validator $validator_version"
  npm install --silent --no-audit --no-fund --prefix target/client-tools \
    "gltf-validator@$validator_version"
fi

# Snapshot references were made on Vulkan; a private runtime folder keeps lavapipe quiet.
export WGPU_BACKEND=vulkan
XDG_RUNTIME_DIR="$(mktemp -d)"
export XDG_RUNTIME_DIR

if command -v rustfmt >/dev/null 2>&1; then
  cargo fmt --check
fi

# Lints: no warnings, no unwrap or expect outside tests (Cargo.toml [lints], clippy.toml).
if ! cargo clippy --version >/dev/null 2>&1 && command -v rustup >/dev/null 2>&1; then
  rustup component add clippy
fi
cargo clippy --all-targets -- -D warnings

# The numeric core, file formats and CLI build without the GUI stack.
cargo build --no-default-features
if cargo tree --no-default-features -e normal --prefix none | grep -E '^(egui|eframe|egui-wgpu|egui_plot|wgpu|rfd)( |$)'; then
  echo "error: GUI crates in the --no-default-features dependency tree" >&2
  exit 1
fi

if [ -d ../shared/data ]; then
  echo "real recordings: ../shared/data found; the tests that read them will run"
else
  echo "real recordings: ../shared/data not found; the tests that need it will say SKIPPED"
fi

# Tests that need what this machine lacks (../shared/data, a mount namespace) skip outside CI
# and name themselves here; after the run, pass or fail, one line counts them.
HSTMM_SKIPPED_LOG="$(mktemp)"
export HSTMM_SKIPPED_LOG
skipped_summary() {
  local n
  n=$(sort -u "$HSTMM_SKIPPED_LOG" | grep -c . || true)
  echo "skipped tests (missing data or tools): $n"
  if [ "$n" -gt 0 ]; then
    sort -u "$HSTMM_SKIPPED_LOG" | sed 's/^/  SKIPPED /'
  fi
}
trap skipped_summary EXIT

cargo test --all-targets
cargo test --doc

# The Python package (python/, pyo3 + maturin): formatted, linted, built and installed by pip in a
# fresh venv, imported from outside the tree, then its pytest tests, which compare it with the
# command line just built.
cargo fmt --check --manifest-path python/Cargo.toml
cargo clippy --manifest-path python/Cargo.toml -- -D warnings
python_venv="$PWD/target/python-venv"
rm -rf "$python_venv"
python3 -m venv "$python_venv"
"$python_venv/bin/pip" install --quiet --disable-pip-version-check pytest numpy
"$python_venv/bin/pip" install --quiet --disable-pip-version-check ./python
(cd /tmp && "$python_venv/bin/python" -c "import hstmm; print('python: hstmm', hstmm.__file__)")
HSTMM_BIN="$PWD/target/debug/hstmm" "$python_venv/bin/python" -m pytest -q python/tests
# The API documentation builds without broken or private links.
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --no-default-features
