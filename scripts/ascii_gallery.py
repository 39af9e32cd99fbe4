#!/usr/bin/env python3
"""Re-renders the gallery's ASCII pictures (docs/images/ascii*.png) with a piazza binary.

    python3 scripts/ascii_gallery.py [PIAZZA_BIN]   (default: target/release/piazza)

- ascii.png: scenes/ascii.jsonc as it ships (classic mode), 960x540, as the other scene pictures;
- ascii-8.png, ascii-16.png: the same at 1280x720 with cells of 8 and 16 px (docs/scene-format.md);
- ascii-demo.png, ascii-post.png, ascii-classic.png: a 640x360 crop at native pixels of a
  1280x720 render without the effect (left) and with it (right), so the glyphs are the
  renderer's, not a resize's: the demo (--time 12) and post.jsonc with `--post ascii` (the
  effect at its defaults) against `--post none`, and ascii.jsonc as it ships against `--post none`.

Needs Pillow (as scripts/fidelity.py does). Look at every picture it writes.
"""
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
IMAGES = ROOT / "docs" / "images"

# Crops (left, top) of the 640x360 halves: where each scene's subject sits in its 1280x720 frame.
PAIRS = {
    "ascii-demo.png": ("piazza.jsonc", ["--time", "12"], ["--post", "ascii"], (0, 140)),
    "ascii-post.png": ("post.jsonc", [], ["--post", "ascii"], (320, 180)),
    "ascii-classic.png": ("ascii.jsonc", [], [], (320, 180)),
}


def render(piazza, scene, out, size, *args):
    cmd = [piazza, "render", str(scene), "--size", size, "-o", str(out), *args]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def main():
    piazza = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "piazza")
    scenes = ROOT / "scenes"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        render(piazza, scenes / "ascii.jsonc", IMAGES / "ascii.png", "960x540")
        for cell in (8, 16):
            # A copy of ascii.jsonc with its cell changed, beside it so its relative paths hold.
            text = (scenes / "ascii.jsonc").read_text()
            variant = scenes / f".ascii-cell{cell}.jsonc"
            variant.write_text(re.sub(r'"cell": \d+', f'"cell": {cell}', text, count=1))
            try:
                render(piazza, variant, IMAGES / f"ascii-{cell}.png", "1280x720")
            finally:
                variant.unlink()
        for name, (scene, common, effect, (x, y)) in PAIRS.items():
            plain, ascii = tmp / "plain.png", tmp / "ascii.png"
            render(piazza, scenes / scene, plain, "1280x720", *common, "--post", "none")
            render(piazza, scenes / scene, ascii, "1280x720", *common, *effect)
            pair = Image.new("RGB", (1280, 360))
            for i, path in enumerate((plain, ascii)):
                pair.paste(Image.open(path).convert("RGB").crop((x, y, x + 640, y + 360)), (640 * i, 0))
            pair.save(IMAGES / name)
    print("wrote", ", ".join(["ascii.png", "ascii-8.png", "ascii-16.png", *PAIRS]), "in", IMAGES)


if __name__ == "__main__":
    main()
