#!/usr/bin/env python3
"""Compare a harness render with a Render-Fidelity golden thumbnail.

usage: compare.py render.png golden.png [--thumb out_512.png] [--side-by-side out.png]

* The goldens in tests/data/gltf/goldens are the generator's 1536x1536 (768 @ DPR 2) screenshots
  resized to 512 wide (sharp resize(512): Lanczos3 on premultiplied alpha) and webp q90 encoded.
  We mimic that: premultiplied-alpha Lanczos resize of the render to the golden's size.
* Then the Render-Fidelity metric (tools/rf_metric.py: YIQ delta, candidate-alpha mask, dB) is
  computed both ways (render as candidate, and golden as candidate), plus a few sanity stats.
"""
import sys, argparse, numpy as np
from PIL import Image
sys.path.insert(0, __import__('os').path.dirname(__file__))
from rf_metric import rms_ratio, db  # noqa: E402


def to_golden_size(img, size):
    if img.size == size:
        return img
    # 'RGBa' = premultiplied RGBA in PIL; resize there so transparent black does not bleed in.
    return img.convert('RGBA').convert('RGBa').resize(size, Image.LANCZOS).convert('RGBA')


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('render'); ap.add_argument('golden')
    ap.add_argument('--thumb'); ap.add_argument('--side-by-side')
    a = ap.parse_args()
    gold = Image.open(a.golden).convert('RGBA')
    cand = to_golden_size(Image.open(a.render).convert('RGBA'), gold.size)
    if a.thumb:
        cand.save(a.thumb)
    c = np.asarray(cand, dtype=np.float64); g = np.asarray(gold, dtype=np.float64)
    r1, n1 = rms_ratio(c, g); r2, n2 = rms_ratio(g, c)
    m = c[..., 3] > 0
    rgb = c[..., :3][m]
    print(f'render: {Image.open(a.render).size} -> {cand.size}; coverage {m.mean()*100:.1f}% '
          f'(golden {(g[...,3]>0).mean()*100:.1f}%); mean RGB over model {rgb.mean(0).round(1)} '
          f'(golden {g[...,:3][g[...,3]>0].mean(0).round(1)}); black px {(rgb.max(1)<8).mean()*100:.1f}%')
    print(f'RF metric (render as candidate): {db(r1):.2f} dB over {n1} px   '
          f'(golden as candidate: {db(r2):.2f} dB over {n2} px)   pass(<=-22 dB)={db(r1) <= -22}')
    if a.side_by_side:
        w, h = gold.size
        bg = Image.new('RGBA', (w * 3, h), (255, 255, 255, 255))
        diff = np.abs(c[..., :3] - g[..., :3]).sum(2).clip(0, 255).astype(np.uint8)
        bg.alpha_composite(cand, (0, 0)); bg.alpha_composite(gold, (w, 0))
        bg.paste(Image.fromarray(diff).convert('RGBA'), (2 * w, 0))
        bg.convert('RGB').save(a.side_by_side)


if __name__ == '__main__':
    main()
