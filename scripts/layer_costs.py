#!/usr/bin/env python3
"""What each glTF PBR extension costs per pixel: a quad filling the frame, one material each,
under the fidelity table's HDR and one directional light, profiled with `piazza profile`.

    python3 scripts/layer_costs.py [--size 640x360] [--frames 40]   # after cargo build --release

Prints a Markdown table (docs/performance.md, "PBR extensions") of the median GPU time of the
passes that shade the quad: `lighting` (the G-buffer base, every material), `forward/layered`
(opaque layered materials), `transmission/*` and `forward` (transmissive ones), and the layered
time per pixel. All materials are profiled in one run, side by side (the machine is noisy).

Environment: PIAZZA (default $CARGO_TARGET_DIR/release/piazza or target/release/piazza).
"""
import base64, json, os, struct, subprocess, sys, tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PIAZZA = Path(os.environ.get('PIAZZA', Path(os.environ.get('CARGO_TARGET_DIR', ROOT / 'target')) / 'release/piazza'))
ENV = ROOT / 'tests/data/gltf/env/aircraft_workshop_01_1k.hdr'

MATERIALS = {
    'none (metallic-roughness)': {},
    'clearcoat': {'KHR_materials_clearcoat': {'clearcoatFactor': 1.0, 'clearcoatRoughnessFactor': 0.1}},
    'sheen': {'KHR_materials_sheen': {'sheenColorFactor': [1, 1, 1], 'sheenRoughnessFactor': 0.5}},
    'specular': {'KHR_materials_specular': {'specularFactor': 0.8, 'specularColorFactor': [1, 0.8, 0.6]}},
    'ior': {'KHR_materials_ior': {'ior': 1.8}},
    'iridescence': {'KHR_materials_iridescence': {'iridescenceFactor': 1.0, 'iridescenceThicknessMaximum': 500}},
    'anisotropy': {'KHR_materials_anisotropy': {'anisotropyStrength': 0.8, 'anisotropyRotation': 0.5}},
    'transmission': {'KHR_materials_transmission': {'transmissionFactor': 1.0}},
    'transmission + volume': {'KHR_materials_transmission': {'transmissionFactor': 1.0},
                              'KHR_materials_volume': {'thicknessFactor': 0.5, 'attenuationDistance': 1.0,
                                                       'attenuationColor': [0.8, 0.5, 0.3]}},
    'transmission + volume + dispersion': {'KHR_materials_transmission': {'transmissionFactor': 1.0},
                                           'KHR_materials_volume': {'thicknessFactor': 0.5},
                                           'KHR_materials_dispersion': {'dispersion': 1.0}},
}
SHADING_PASSES = ['lighting', 'forward/layered', 'transmission/copy', 'forward']


def quad_gltf(extensions):
    floats = lambda v: struct.pack(f'<{len(v)}f', *v)
    pos = floats([-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0])
    nrm = floats([0, 0, 1] * 4)
    uv = floats([0, 1, 1, 1, 1, 0, 0, 0])
    idx = struct.pack('<6H', 0, 1, 2, 0, 2, 3) + b'\0\0'
    blob = pos + nrm + uv + idx
    views, offset = [], 0
    for part in (pos, nrm, uv, idx):
        views.append({'buffer': 0, 'byteOffset': offset, 'byteLength': len(part)})
        offset += len(part)
    views[3]['byteLength'] = 12
    return {
        'asset': {'version': '2.0'},
        'extensionsUsed': sorted(extensions),
        'buffers': [{'byteLength': len(blob), 'uri': 'data:application/octet-stream;base64,' + base64.b64encode(blob).decode()}],
        'bufferViews': views,
        'accessors': [
            {'bufferView': 0, 'componentType': 5126, 'count': 4, 'type': 'VEC3', 'min': [-1, -1, 0], 'max': [1, 1, 0]},
            {'bufferView': 1, 'componentType': 5126, 'count': 4, 'type': 'VEC3'},
            {'bufferView': 2, 'componentType': 5126, 'count': 4, 'type': 'VEC2'},
            {'bufferView': 3, 'componentType': 5123, 'count': 6, 'type': 'SCALAR'},
        ],
        'materials': [{'pbrMetallicRoughness': {'baseColorFactor': [0.8, 0.6, 0.4, 1], 'metallicFactor': 0.0,
                                                'roughnessFactor': 0.4}, 'extensions': extensions}],
        'meshes': [{'primitives': [{'attributes': {'POSITION': 0, 'NORMAL': 1, 'TEXCOORD_0': 2}, 'indices': 3, 'material': 0}]}],
        'nodes': [{'mesh': 0, 'scale': [4, 4, 1]}],
        'scenes': [{'nodes': [0]}],
    }


def main():
    args = dict(zip(sys.argv[1::2], sys.argv[2::2]))
    size, frames = args.get('--size', '640x360'), args.get('--frames', '40')
    w, h = map(int, size.split('x'))
    if not PIAZZA.is_file():
        sys.exit(f'layer_costs: {PIAZZA} is missing: cargo build --release first (or set PIAZZA)')
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, ext in MATERIALS.items():
            d = Path(tmp) / name.replace(' ', '_').replace('+', '')
            d.mkdir()
            (d / 'quad.gltf').write_text(json.dumps(quad_gltf(ext)))
            (d / 'scene.json').write_text(json.dumps({
                'environment': {'map': str(ENV)},
                'objects': [
                    {'name': 'camera', 'position': [0, 0, 2.5], 'camera': {'fov': 60}},
                    {'name': 'sun', 'rotation': [-40, 30, 0], 'light': {'type': 'directional', 'intensity': 2}},
                    {'name': 'quad', 'gltf': 'quad.gltf'},
                ],
            }))
            out = subprocess.run([str(PIAZZA), 'profile', str(d / 'scene.json'), '--size', size, '--frames', frames,
                                  '--json'], capture_output=True, text=True)
            if out.returncode != 0:
                sys.exit(f'layer_costs: profile failed for {name}: {out.stderr.strip()[-400:]}')
            report = json.loads(out.stdout)
            flat = {}
            def walk(passes):
                for p in passes:
                    flat[p['name']] = p['median_ms']
                    walk(p.get('children', []))
            walk(report['passes'])
            mips = sum(v for k, v in flat.items() if k.startswith('transmission/mip'))
            # A name with children is their group (its own time too, when it is also a pass).
            if 'forward/layered' in flat and 'forward' in flat:
                own = flat['forward'] - flat['forward/layered']
                flat['forward'] = own if own > 1.0 else None
            rows.append((name, [flat.get(p) for p in SHADING_PASSES], mips, report['frame_median_ms']))
    print(f'| material ({size}, quad filling the frame) | ' + ' | '.join(f'`{p}` ms' for p in SHADING_PASSES)
          + ' | `transmission/mip*` ms | layered ns/pixel | frame ms |')
    print('| --- |' + ' ---: |' * (len(SHADING_PASSES) + 3))
    for name, times, mips, frame in rows:
        layered = sum(t for t in times[1:] if t) + mips
        cells = ' | '.join('—' if t is None else f'{t:.2f}' for t in times)
        print(f'| {name} | {cells} | {mips:.2f} | {layered * 1e6 / (w * h):.1f} | {frame:.1f} |')


if __name__ == '__main__':
    main()
