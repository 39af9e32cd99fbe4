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

    python3 scripts/fidelity.py --animation   # the animated models' poses (issue 32)
    python3 scripts/fidelity.py --materials   # the PBR-extension models (issue 33)

With --animation it scores the animated models of tests/data/gltf-ext at rest and at three
times each (ANIMATION_POSES) against the Sample Renderer rendering the same pose (refrender's
--time, all clips playing; the rest pose is its render without --time and piazza's with
--animation none), 512 px wide, same HDR, and rewrites only the animation section of
docs/fidelity.md (between its two markers; a plain run keeps it). References in $OUT/anim/ref.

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


ANIM_DATA = ROOT / 'tests/data/gltf-ext'
# Per model, the times (seconds) scored besides the rest pose (None), spread over its clips:
# all clips play at once, as the Sample Viewer plays them.
ANIMATION_POSES = {
    'BoxAnimated': [0.1, 0.3, 3.6],          # one 3.71 s clip; 0.6 to 3.2 s the inner box is out of frame
    'InterpolationTest': [0.4, 0.9, 1.4],    # 9 clips of ~1.7 s: STEP, LINEAR, CUBICSPLINE T/R/S
    'SimpleSkin': [0.75, 1.25, 3.75],        # one 5.5 s clip bending one joint each way (rest at 2.5 s)
    'RiggedSimple': [0.5, 1.0, 1.6],         # one 2.08 s clip, skin with a Z-up root
    'AnimatedMorphCube': [1.0, 2.0, 3.2],    # two targets' weights over 4.2 s
    'MorphStressTest': [1.0, 3.5, 7.0],      # 8 targets, three clips of 9.4, 2.0 and 6.4 s
}
ANIM_BEGIN = '<!-- animation: written by scripts/fidelity.py --animation -->'
ANIM_END = '<!-- animation: end -->'


def pose_name(model, t):
    return f'{model}.rest' if t is None else f'{model}.t{t:g}'


def animation_main():
    if not PIAZZA.is_file():
        sys.exit(f'fidelity: {PIAZZA} is missing: cargo build --release first (or set PIAZZA)')
    poses = []
    for model, times in ANIMATION_POSES.items():
        scenario = ANIM_DATA / 'scenarios' / f'khronos-{model}.json'
        sc = json.loads(scenario.read_text())
        w = 512
        h = round(512 * sc['dimensions']['height'] / sc['dimensions']['width'])
        poses += [(model, t, scenario, sc, (w, h)) for t in [None] + times]
    ref = OUT / 'anim/ref'
    todo = [p for p in poses if not (ref / f'{pose_name(p[0], p[1])}.png').is_file()]
    if todo:
        if not (REFRENDER / 'node_modules').is_dir():
            sys.exit(f'fidelity: {REFRENDER} has no node_modules: run scripts/setup-refrender.sh (or set REFRENDER)')
        ref.mkdir(parents=True, exist_ok=True)
        jobs = [dict({'scenario': str(s), 'out': str(ref / f'{pose_name(m, t)}.full.png'), 'env': str(ENV)},
                     **({} if t is None else {'time': t})) for m, t, s, _, _ in todo]
        (ref / 'jobs.json').write_text(json.dumps(jobs))
        subprocess.run(['node', 'render.mjs', '--batch', str(ref / 'jobs.json'), '--pack', str(ANIM_DATA)],
                       cwd=REFRENDER, check=True)
        from PIL import Image
        for m, t, _, _, size in todo:
            full = Image.open(ref / f'{pose_name(m, t)}.full.png').convert('RGBA')
            full.convert('RGBa').resize(size, Image.LANCZOS).convert('RGBA').save(ref / f'{pose_name(m, t)}.png')
    mine_dir = OUT / 'anim/piazza'
    mine_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for model, t, scenario, sc, (w, h) in poses:
        mine = mine_dir / f'{pose_name(model, t)}.png'
        # --loop: the Sample Renderer wraps each clip at its own duration (t % duration, then
        # each channel clamped to its range), so a clip that ended starts again.
        when = ['--animation', 'none'] if t is None else ['--time', str(t), '--loop']
        run = subprocess.run([str(PIAZZA), 'render', str(ANIM_DATA / sc['pack_model']), '--scenario', str(scenario),
                              '--env', str(ENV), '--size', f'{w}x{h}', '--supersample', str(SUPERSAMPLE),
                              '--validation', '-o', str(mine)] + when, capture_output=True, text=True)
        errors = re.search(r'validation: (\d+) errors', run.stdout)
        row = {'model': model, 'time': t, 'rendered': run.returncode == 0,
               'validation_errors': errors and int(errors.group(1)),
               'error': run.stderr.strip().splitlines()[-1] if run.returncode != 0 and run.stderr.strip() else ''}
        if row['rendered']:
            row['vs_ref'] = compare(mine, ref / f'{pose_name(model, t)}.png')
        rows.append(row)
        print(json.dumps(row), flush=True)
    (OUT / 'anim/results.json').write_text(json.dumps(rows, indent=1))
    write_animation_doc(rows)


def write_animation_doc(rows):
    lines = [
        ANIM_BEGIN,
        '## Animation: poses against the Sample Renderer (issue 32)',
        '',
        'Regenerate: `python3 scripts/fidelity.py --animation` (about 6 minutes, 5 of them the',
        'references\' first render). Each animated model of `tests/data/gltf-ext` at rest and at three times',
        'spread over its clips, all clips playing at once: piazza `render --time T --loop` against',
        '`tools/refrender --time T` (the Sample Renderer\'s own animation code, which wraps each clip at its',
        'own duration and clamps each channel to its range: piazza\'s `--loop`), same scenario and HDR, 512 px',
        'wide. Rest: refrender without `--time`, piazza with `--animation none`. IoU: the two alpha masks',
        '(alpha > 0.5). Goals: every pose <= -25 dB, IoU >= 0.99.',
        '',
        '| model | time s | piazza vs ref dB | FLIP | IoU vs ref |',
        '| --- | ---: | ---: | ---: | ---: |',
    ]
    for r in rows:
        v = r.get('vs_ref')
        when = 'rest' if r['time'] is None else f"{r['time']:g}"
        db = fmt(v and v['dB']) if r['rendered'] else f"not rendered ({r['error'][:60]})"
        lines.append(f"| {r['model']} | {when} | {db} | {fmt(v and v['flip'], '.3f')} | {fmt(v and v['iou'], '.4f')} |")
    scored = [r['vs_ref'] for r in rows if r.get('vs_ref')]
    errors = sum(r['validation_errors'] or 0 for r in rows)
    if scored:
        worst, lowest = max(s['dB'] for s in scored), min(s['iou'] for s in scored)
        whole = len(scored) == len(rows)
        lines += [
            '', f'{len(scored)} of {len(rows)} poses rendered; median {statistics.median(s["dB"] for s in scored):.2f} dB.',
            '', '| goal | result | |', '| --- | --- | --- |',
            f'| every pose <= -25 dB | worst {worst:.2f} dB | {verdict(worst <= -25 and whole)} |',
            f'| every IoU >= 0.99 | lowest {lowest:.4f} | {verdict(lowest >= 0.99 and whole)} |',
            f'| zero validation errors | {errors} | {verdict(errors == 0)} |',
        ]
    lines.append(ANIM_END)

    def after_findings_marker(text, block):
        # First run: the section goes right after the findings marker, ahead of the findings.
        marker = '<!-- findings: kept by scripts/fidelity.py -->'
        head, tail = text.split(marker, 1)
        return head + marker + '\n\n' + block + '\n' + tail
    write_section(ANIM_BEGIN, ANIM_END, '\n'.join(lines), after_findings_marker)


def verdict(ok):
    return 'met' if ok else '**missed**'


def write_section(begin, end, block, first_time):
    """Replaces docs/fidelity.md's text between `begin` and `end` with `block`; where the
    markers are not there yet, `first_time(text, block)` places it."""
    doc = ROOT / 'docs/fidelity.md'
    text = doc.read_text()
    if begin in text and end in text:
        before, rest = text.split(begin, 1)
        text = before + block + rest.split(end, 1)[1]
    else:
        text = first_time(text, block)
    doc.write_text(text)
    print(f'wrote {doc}')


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


MATERIAL_MODELS = ['ClearCoatTest', 'SheenCloth', 'SpecularTest', 'TransmissionTest', 'TransmissionRoughnessTest',
                   'AttenuationTest', 'IridescenceSuzanne', 'AnisotropyStrengthTest', 'MaterialsVariantsShoe']
# Scored under a KHR_materials_variants variant too (the goldens show the default).
MATERIAL_VARIANTS = [('MaterialsVariantsShoe', 'beach'), ('MaterialsVariantsShoe', 'street')]
MAT_PEERS = ['filament', 'model-viewer', 'blender-cycles']
MAT_BEGIN = '<!-- materials: written by scripts/fidelity.py --materials -->'
MAT_END = '<!-- materials: end -->'


def materials_main():
    """The PBR-extension models of tests/data/gltf-ext against the Sample Renderer (issue 33)."""
    if not PIAZZA.is_file():
        sys.exit(f'fidelity: {PIAZZA} is missing: cargo build --release first (or set PIAZZA)')
    ref = OUT / 'materials/ref'
    cases = [(m, None) for m in MATERIAL_MODELS] + MATERIAL_VARIANTS
    name = lambda m, v: m if v is None else f'{m}.{v}'
    todo = [(m, v) for m, v in cases if not (ref / f'{name(m, v)}.png').is_file()]
    scenario = lambda m: ANIM_DATA / 'scenarios' / f'khronos-{m}.json'
    golden = lambda m, who='gltf-sample-viewer': ANIM_DATA / 'goldens' / m / f'{who}.png'
    if todo:
        if not (REFRENDER / 'node_modules').is_dir():
            sys.exit(f'fidelity: {REFRENDER} has no node_modules: run scripts/setup-refrender.sh (or set REFRENDER)')
        ref.mkdir(parents=True, exist_ok=True)
        jobs = [dict({'scenario': str(scenario(m)), 'out': str(ref / f'{name(m, v)}.full.png'), 'env': str(ENV)},
                     **({} if v is None else {'variant': v})) for m, v in todo]
        (ref / 'jobs.json').write_text(json.dumps(jobs))
        subprocess.run(['node', 'render.mjs', '--batch', str(ref / 'jobs.json'), '--pack', str(ANIM_DATA)],
                       cwd=REFRENDER, check=True)
        from PIL import Image
        for m, v in todo:
            full = Image.open(ref / f'{name(m, v)}.full.png').convert('RGBA')
            full.convert('RGBa').resize(png_size(golden(m)), Image.LANCZOS).convert('RGBA').save(ref / f'{name(m, v)}.png')
    mine_dir = OUT / 'materials/piazza'
    mine_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for model, variant in cases:
        sc = json.loads(scenario(model).read_text())
        w, h = png_size(golden(model))
        mine = mine_dir / f'{name(model, variant)}.png'
        run = subprocess.run([str(PIAZZA), 'render', str(ANIM_DATA / sc['pack_model']), '--scenario', str(scenario(model)),
                              '--env', str(ENV), '--size', f'{w}x{h}', '--supersample', str(SUPERSAMPLE),
                              '--resolve', 'lanczos', '--validation', '-o', str(mine)]
                             + ([] if variant is None else ['--variant', variant]), capture_output=True, text=True)
        errors = re.search(r'validation: (\d+) errors', run.stdout)
        row = {'model': model if variant is None else f'{model} ({variant})', 'rendered': run.returncode == 0,
               'validation_errors': errors and int(errors.group(1)),
               'error': run.stderr.strip().splitlines()[-1] if run.returncode != 0 and run.stderr.strip() else ''}
        if row['rendered']:
            row['vs_ref'] = compare(mine, ref / f'{name(model, variant)}.png')
            row['vs_golden'] = compare(mine, golden(model))
        # The goldens show the default variant: the peers' scores are for it only.
        row['ref_vs_golden'] = compare(ref / f'{name(model, variant)}.png', golden(model)) if variant is None else None
        row['peers'] = {p: (compare(golden(model, p), golden(model)) or {}).get('dB')
                        if variant is None and golden(model, p).is_file() else None for p in MAT_PEERS}
        rows.append(row)
        print(json.dumps(row), flush=True)
    (OUT / 'materials/results.json').write_text(json.dumps(rows, indent=1))
    write_materials_doc(rows)


def write_materials_doc(rows):
    lines = [
        MAT_BEGIN,
        '## PBR extensions: the material models against the Sample Renderer (issue 33)',
        '',
        'Regenerate: `python3 scripts/fidelity.py --materials` (about 3 minutes, plus ~2.5 for the references\'',
        'first render). The nine models of `tests/data/gltf-ext` that exercise KHR_materials_clearcoat, sheen,',
        'specular, transmission, ior, volume, iridescence, anisotropy and variants (the shoe under its default,',
        'beach and street variants: `render --variant`, refrender `--variant`), rendered',
        'as the table above renders the core models: same scenario and HDR as `tools/refrender`, 512 px wide,',
        'piazza supersampled 3x. IoU against the Sample Viewer\'s golden. Peers: Filament, model-viewer and',
        'Cycles goldens against the Sample Viewer\'s golden (their own HDR, as above). Goals: each <= -22 dB,',
        'median <= -27 dB, IoU >= 0.99.',
        '',
        '| model | piazza vs ref dB | FLIP | IoU vs golden | ref vs golden dB | Filament dB | model-viewer dB | Cycles dB |',
        '| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
    ]
    for r in rows:
        v, g, rg = r.get('vs_ref'), r.get('vs_golden'), r.get('ref_vs_golden')
        db = fmt(v and v['dB']) if r['rendered'] else f"not rendered ({r['error'][:60]})"
        peers = ' | '.join(fmt(r['peers'][p]) for p in MAT_PEERS)
        lines.append(f"| {r['model']} | {db} | {fmt(v and v['flip'], '.3f')} | {fmt(g and g['iou'], '.4f')} | "
                     f"{fmt(rg and rg['dB'])} | {peers} |")
    scored = [r for r in rows if r.get('vs_ref')]
    errors = sum(r['validation_errors'] or 0 for r in rows)
    if scored:
        dbs = [r['vs_ref']['dB'] for r in scored]
        ious = [r['vs_golden']['iou'] for r in scored]
        whole = len(scored) == len(rows)
        median = statistics.median(dbs)
        # The goals are of the nine models (issue 33: "every one of these models"), each under its
        # default material; the variants' renders are reported beside them.
        model_dbs = [r['vs_ref']['dB'] for r in scored if ' (' not in r['model']]
        model_median, model_worst = statistics.median(model_dbs), max(model_dbs)
        lines += [
            '', f'{len(scored)} of {len(rows)} renders (nine models, two more variants) scored. The nine models: median '
            f'{model_median:.2f} dB, worst {model_worst:.2f} dB; all {len(scored)} renders: median {median:.2f} dB, worst '
            f'{max(dbs):.2f} dB.',
            '', '| goal (the nine models) | result | |', '| --- | --- | --- |',
            f'| every model <= -22 dB | worst {model_worst:.2f} dB | {verdict(model_worst <= -22 and whole)} |',
            f'| median <= -27 dB | {model_median:.2f} dB | {verdict(model_median <= -27 and whole)} |',
            f'| every IoU >= 0.99 | lowest {min(ious):.4f} | {verdict(min(ious) >= 0.99 and whole)} |',
            f'| zero validation errors | {errors} | {verdict(errors == 0)} |',
        ]
    lines.append(MAT_END)
    # First run: ahead of the animation section.
    write_section(MAT_BEGIN, MAT_END, '\n'.join(lines), lambda text, block: text.replace(ANIM_BEGIN, block + '\n\n' + ANIM_BEGIN, 1))


if __name__ == '__main__':
    modes = {'--animation': animation_main, '--materials': materials_main}
    modes.get(sys.argv[1] if sys.argv[1:] else '', main)()
