#!/usr/bin/env bash
# Runs every test of hstmm. This is the README's test command; .ci/run calls it.
set -euo pipefail
cd "$(dirname "$0")/.."

if command -v rustfmt >/dev/null 2>&1; then
  cargo fmt --check
fi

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

cargo test --all-targets
cargo test --doc
