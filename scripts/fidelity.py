#!/usr/bin/env python3
"""Regenerates docs/fidelity.md: piazza against the Khronos glTF Sample Renderer on the
Render-Fidelity scenarios of tests/data/gltf, beside the peers' scores.

    python3 scripts/fidelity.py            # from the repository root, after cargo build --release

For each scenario (scenarios/khronos-<Model>.json) it
1. renders the reference with tools/refrender (the Sample Renderer in headless Chromium; install
   it once with `bash scripts/setup-refrender.sh`) under the HDR we have
   (env/aircraft_workshop_01_1k.hdr), at the generator's DPR 2, and shrinks it to the golden's
   512-px size as the thumbnails were made (Lanczos3 on premultiplied alpha); kept in $OUT/ref
   and reused (delete them to re-render: ~90 s of prefiltering plus ~1 s a scenario);
2. renders piazza at the golden's size, supersampled 3x (1536 px, what the generator
   screenshots, shrunk the same way), with the same environment: `piazza render MODEL
   --scenario S --env HDR --size WxH --supersample 3 --resolve lanczos`;
3. scores piazza against the reference with `piazza compare` (Render-Fidelity dB, FLIP mean),
   and its silhouette against the gltf-sample-viewer golden (alpha IoU, lighting-independent);
4. writes docs/fidelity.md with those beside Filament's, model-viewer's and Cycles' scores from
   peer_spread.json (those are against the Sample Viewer's golden under lightroom_14b.hdr,
   which we lack, so they show the spread between good renderers, not a like-for-like race).

Environment: PIAZZA_GLTF_TESTDATA (default tests/data/gltf), REFRENDER (default tools/refrender), OUT (default
/tmp/piazza-fidelity), PIAZZA (default $CARGO_TARGET_DIR/release/piazza or target/release/piazza).
"""
import json, os, re, statistics, subprocess, sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(os.environ.get('PIAZZA_GLTF_TESTDATA', ROOT / 'tests/data/gltf')).resolve()
REFRENDER = Path(os.environ.get('REFRENDER', ROOT / 'tools/refrender'))
OUT = Path(os.environ.get('OUT', '/tmp/piazza-fidelity'))
PIAZZA = Path(os.environ.get('PIAZZA', Path(os.environ.get('CARGO_TARGET_DIR', ROOT / 'target')) / 'release/piazza'))
ENV = DATA / 'env/aircraft_workshop_01_1k.hdr'
PEERS = ['filament', 'model-viewer', 'blender-cycles']
SUPERSAMPLE = 3


def png_size(path):
    with open(path, 'rb') as f:
        head = f.read(24)
    return int.from_bytes(head[16:20], 'big'), int.from_bytes(head[20:24], 'big')


def scenarios():
    for s in sorted((DATA / 'scenarios').glob('khronos-*.json')):
        model = s.stem[len('khronos-'):]
        yield model, s, json.loads(s.read_text())


def render_references(todo):
    """The Sample Renderer at DPR 2, then shrunk to the golden's size like the thumbnails."""
    if not todo:
        return
    if not (REFRENDER / 'node_modules').is_dir():
        sys.exit(f'fidelity: {REFRENDER} has no node_modules: run scripts/setup-refrender.sh (or set REFRENDER)')
    jobs = [{'scenario': str(s), 'out': str(OUT / 'ref' / f'{m}.full.png'), 'env': str(ENV)} for m, s, _ in todo]
    (OUT / 'ref').mkdir(parents=True, exist_ok=True)
    (OUT / 'ref/jobs.json').write_text(json.dumps(jobs))
    subprocess.run(['node', 'render.mjs', '--batch', str(OUT / 'ref/jobs.json'), '--pack', str(DATA)],
                   cwd=REFRENDER, check=True)
    from PIL import Image
    for m, _, _ in todo:
        golden = DATA / 'goldens' / m / 'gltf-sample-viewer.png'
        full = Image.open(OUT / 'ref' / f'{m}.full.png').convert('RGBA')
        # 'RGBa' is PIL's premultiplied RGBA: transparent black does not bleed into the edges.
        full.convert('RGBa').resize(png_size(golden), Image.LANCZOS).convert('RGBA').save(OUT / 'ref' / f'{m}.png')


def compare(candidate, golden):
    out = subprocess.run([str(PIAZZA), 'compare', str(candidate), str(golden)], capture_output=True, text=True)
    if out.returncode != 0:
        return None
    db = float(re.search(r'render-fidelity: (-?[\d.]+|-inf) dB', out.stdout).group(1))
    flip = float(re.search(r'flip mean: ([\d.]+)', out.stdout).group(1))
    iou = float(re.search(r'silhouette iou: ([\d.]+)', out.stdout).group(1))
    return {'dB': db, 'flip': flip, 'iou': iou}


def main():
    if not PIAZZA.is_file():
        sys.exit(f'fidelity: {PIAZZA} is missing: cargo build --release first (or set PIAZZA)')
    all_scenarios = list(scenarios())
    render_references([x for x in all_scenarios if not (OUT / 'ref' / f'{x[0]}.png').is_file()])
    spread = json.loads((DATA / 'peer_spread.json').read_text())['results']
    (OUT / 'piazza').mkdir(parents=True, exist_ok=True)
    rows = []
    for model, scenario, sc in all_scenarios:
        golden = DATA / 'goldens' / model / 'gltf-sample-viewer.png'
        w, h = png_size(golden)
        mine = OUT / 'piazza' / f'{model}.png'
        run = subprocess.run([str(PIAZZA), 'render', str(DATA / sc['pack_model']), '--scenario', str(scenario),
                              '--env', str(ENV), '--size', f'{w}x{h}', '--supersample', str(SUPERSAMPLE), '--resolve', 'lanczos',
                              '--validation', '-o', str(mine)], capture_output=True, text=True)
        errors = re.search(r'validation: (\d+) errors', run.stdout)
        row = {'model': model, 'rendered': run.returncode == 0, 'validation_errors': errors and int(errors.group(1)),
               'error': run.stderr.strip().splitlines()[-1] if run.returncode != 0 and run.stderr.strip() else ''}
        if row['rendered']:
            row['vs_ref'] = compare(mine, OUT / 'ref' / f'{model}.png')
            row['vs_golden'] = compare(mine, golden)
        row['ref_vs_golden'] = compare(OUT / 'ref' / f'{model}.png', golden)
        row['peers'] = {p: spread.get(model, {}).get(p, {}).get('dB') for p in PEERS}
        rows.append(row)
        print(json.dumps(row), flush=True)
    (OUT / 'results.json').write_text(json.dumps(rows, indent=1))
    write_doc(rows)


def fmt(v, spec='.2f'):
    return '—' if v is None else format(v, spec)


def write_doc(rows):
    scored = [r['vs_ref']['dB'] for r in rows if r.get('vs_ref')]
    lines = [
        '# Render fidelity: piazza against the Khronos glTF Sample Renderer',
        '',
        'Regenerate (about 40 s on the 2-core build machine; the first run also renders the references, ~2 minutes more):',
        '`python3 scripts/fidelity.py` after `cargo build --release` (it documents itself: head of the file).',
        '',
        'Scores are the Render-Fidelity generator\'s metric (`piazza compare`: pixelmatch YIQ delta over the',
        'candidate\'s opaque pixels, both over white, RMS / 35215, dB; more negative is closer; the generator',
        'passes a scenario at <= -22 dB) and FLIP\'s mean. All images are 512 px wide, as the thumbnails are.',
        '',
        '- **piazza vs reference**: piazza against the Sample Renderer (`tools/refrender`, the renderer',
        '  behind the gltf-sample-viewer goldens) rendering the same scenario under the same HDR',
        '  (`env/aircraft_workshop_01_1k.hdr`), both with ACES_HILL_EXPOSURE_BOOST. The goals: each <= -17 dB,',
        '  median <= -22 dB.',
        '- **IoU**: piazza\'s alpha mask against the gltf-sample-viewer golden\'s (alpha > 0.5); the goldens are',
        '  lit by `lightroom_14b.hdr`, which we lack, so only the silhouette is comparable. Goal >= 0.99.',
        '- **ref vs golden**: the reference against the official golden (different HDR): what the lighting',
        '  alone moves the score by.',
        '- **peers**: Filament, model-viewer, Cycles against the golden, from `peer_spread.json` (their own',
        '  HDR, so the spread between good renderers, not a like-for-like comparison with piazza\'s column).',
        '',
        '| model | piazza vs ref dB | FLIP | IoU vs golden | ref vs golden dB | Filament dB | model-viewer dB | Cycles dB |',
        '| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
    ]
    for r in rows:
        v, g, rg, p = r.get('vs_ref'), r.get('vs_golden'), r.get('ref_vs_golden'), r['peers']
        piazza_db = fmt(v and v['dB']) if r['rendered'] else f"not rendered ({r['error'][:60]})"
        lines.append(f"| {r['model']} | {piazza_db} | {fmt(v and v['flip'], '.3f')} | {fmt(g and g['iou'], '.4f')} | "
                     f"{fmt(rg and rg['dB'])} | {fmt(p['filament'])} | {fmt(p['model-viewer'])} | {fmt(p['blender-cycles'])} |")
    lines += ['', f'Rendered {len(scored)} of {len(rows)} scenarios' +
              (f'; median {statistics.median(scored):.2f} dB, worst {max(scored):.2f} dB.' if scored else '.'), '']
    ious = [r['vs_golden']['iou'] for r in rows if r.get('vs_golden')]
    errors = sum(r['validation_errors'] or 0 for r in rows)
    if scored and ious:
        def verdict(ok):
            return 'met' if ok else '**missed**'
        lines += [
            '| goal | result | |',
            '| --- | --- | --- |',
            f"| every scenario <= -17 dB | worst {max(scored):.2f} dB | {verdict(max(scored) <= -17 and len(scored) == len(rows))} |",
            f"| median <= -22 dB | {statistics.median(scored):.2f} dB | {verdict(statistics.median(scored) <= -22)} |",
            f"| every IoU >= 0.99 | lowest {min(ious):.4f} | {verdict(min(ious) >= 0.99 and len(ious) == len(rows))} |",
            f"| zero validation errors | {errors} | {verdict(errors == 0)} |",
            '']
    doc = ROOT / 'docs/fidelity.md'
    # Hand-written findings below the marker survive regeneration.
    marker = '<!-- findings: kept by scripts/fidelity.py -->'
    kept = doc.read_text().split(marker, 1)[1] if doc.is_file() and marker in doc.read_text() else '\n'
    doc.write_text('\n'.join(lines) + '\n' + marker + kept)
    print(f'wrote {doc}')


if __name__ == '__main__':
    main()
