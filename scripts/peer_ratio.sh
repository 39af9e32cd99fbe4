#!/bin/bash
# The frame-time peer comparison of issue #18, side by side and alternated: pbrbasic (built by
# scripts/build-pbrbasic.sh; PEER_BIN names the folder holding its binary) then piazza's
# shipped demo, both at 1280x720 on lavapipe, three rounds. Run after `cargo build --release`.
set -euo pipefail
cd "$(dirname "$0")/.."
PEER_BIN="${PEER_BIN:-/tmp/piazza-peer/build/bin}"
PIAZZA="${CARGO_TARGET_DIR:-target}/release/piazza"
export LP_NATIVE_VECTOR_WIDTH=256
for r in 1 2 3; do
  load=$(cut -d' ' -f1 /proc/loadavg)
  (cd "$PEER_BIN" && rm -f pbr.csv && timeout 120 xvfb-run -a -s '-screen 0 1920x1080x24' \
      ./pbrbasic -b -bw 2 -br 5 -bt -bf pbr.csv -w 1280 -h 720 >/dev/null 2>&1)
  peer=$(python3 -c "
import statistics
rows = open('$PEER_BIN/pbr.csv').read().split('frame,ms')[1].split()
print(round(statistics.median(float(r.split(',')[1]) for r in rows if ',' in r), 1))")
  piazza=$("$PIAZZA" profile scenes/piazza.jsonc --size 1280x720 --frames 6 --warmup 1 --json 2>/dev/null \
      | python3 -c "import json, sys; print(round(json.load(sys.stdin)['frame_median_ms'], 1))")
  echo "round $r (load $load): pbrbasic $peer ms, piazza $piazza ms, ratio $(python3 -c "print(round($piazza / $peer, 1))")x"
done
