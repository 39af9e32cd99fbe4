#!/usr/bin/env bash
# Issue 18's goal 4: every shipped scene at 640x360 rendered by two piazza binaries, compared
# with FLIP (`piazza compare`), side by side pairs and FLIP maps kept to look at.
#   scripts/look_compare.sh BEFORE_BIN AFTER_BIN OUT_DIR
# Prints a Markdown table (scene, FLIP mean) and writes OUT_DIR/<scene>.{before,after,flip}.png.
set -euo pipefail
before=$1 after=$2 out=$3
mkdir -p "$out"
echo "| scene | FLIP mean |"
echo "| --- | ---: |"
for scene in scenes/*.jsonc; do
  name=$(basename "$scene" .jsonc)
  "$before" render "$scene" --size 640x360 -o "$out/$name.before.png" >/dev/null
  "$after" render "$scene" --size 640x360 -o "$out/$name.after.png" >/dev/null
  flip=$("$after" compare "$out/$name.after.png" "$out/$name.before.png" --diff "$out/$name.flip.png" |
    sed -n 's/^flip mean: //p')
  echo "| \`$name\` | $flip |"
done
