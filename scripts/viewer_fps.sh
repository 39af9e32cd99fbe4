#!/usr/bin/env bash
# The viewer's frame rate as a user sees it: `piazza view` in a real window under Xvfb, the wall
# time of START+N frames minus that of START frames (start-up, scene load and lavapipe's shader
# JIT cancel), over N frames. Any further arguments go to `piazza view` (--target-fps, --aa,
# --render-scale, --paused...).
#
#   scripts/viewer_fps.sh [SCENE] [SIZE] [N] [-- VIEW ARGS...]
#   scripts/viewer_fps.sh scenes/piazza.jsonc 960x540 60
set -euo pipefail
scene=${1:-scenes/piazza.jsonc}
size=${2:-960x540}
frames=${3:-60}
shift $(( $# < 3 ? $# : 3 ))
[[ ${1:-} == -- ]] && shift
start=20
piazza=${PIAZZA:-${CARGO_TARGET_DIR:-target}/release/piazza}
[[ -x $piazza ]] || { echo "viewer_fps: no piazza binary at $piazza (cargo build --release, or set PIAZZA)" >&2; exit 1; }
command -v xvfb-run >/dev/null || { echo "viewer_fps: xvfb-run is missing (scripts/setup.sh installs it)" >&2; exit 1; }

run() {
  local n=$1 t0 t1
  shift
  t0=$(date +%s.%N)
  xvfb-run -a -s "-screen 0 ${size}x24" "$piazza" view "$scene" --size "$size" --vsync off \
    --exit-after-frames "$n" "$@" >/dev/null
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}
short=$(run $start "$@")
long=$(run $((start + frames)) "$@")
fps=$(echo "$frames / ($long - $short)" | bc -l)
printf 'viewer %s at %s: %d frames in %.2f s = %.2f fps (%s)\n' "$scene" "$size" "$frames" \
  "$(echo "$long - $short" | bc -l)" "$fps" "${*:-defaults}"
