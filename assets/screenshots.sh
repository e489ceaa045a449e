#!/usr/bin/env bash
# Makes the README's screenshots with the app itself (HSTMM_SCREENSHOT) at 1280 x 800, under
# Xvfb with lavapipe when there is no display: the editor on each built-in demo and presentation
# mode on the kata. Run it again whenever the editor's look changes:
#   bash assets/screenshots.sh
# Needs: xvfb, mesa-vulkan-drivers (apt-get install -y xvfb xauth mesa-vulkan-drivers libvulkan1).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
out=assets/screenshots
mkdir -p "$out"
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
XDG_RUNTIME_DIR="$(mktemp -d)"
export XDG_RUNTIME_DIR
if [ -z "${DISPLAY:-}" ]; then
  Xvfb :97 -screen 0 1280x800x24 >/dev/null 2>&1 &
  xvfb=$!
  trap 'kill $xvfb' EXIT
  export DISPLAY=:97
  sleep 1
fi
# name, playback time (s), then the app's arguments.
shoot() {
  local name=$1 at=$2
  shift 2
  HSTMM_SCREENSHOT="$out/$name.png" HSTMM_SCREENSHOT_WINDOW=1 HSTMM_START_AT_S="$at" \
    timeout 120 target/release/hstmm "$@"
}
shoot walking 2.2 demo:walking
shoot kata 9.0 demo:kata
shoot handwriting 5.0 demo:handwriting
shoot presentation 9.0 --present demo:kata
ls -l "$out"
