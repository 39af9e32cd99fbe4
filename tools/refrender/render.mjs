#!/usr/bin/env node
// Headless reference render of one Render-Fidelity scenario with the Khronos glTF Sample Renderer
// (npm @khronosgroup/gltf-viewer 1.1.0) in Debian's Chromium, WebGL2 on SwiftShader (CPU).
//
// usage: node render.mjs --scenario S.json --out out.png [--model M.glb] [--env E.hdr]
//                        [--dpr 2] [--auto-radius] [--tonemap ACES_HILL_EXPOSURE_BOOST] [--chromium PATH]
//                        [--time SECONDS] [--animations all|none|0,2] [--variant NAME]
//        node render.mjs --batch jobs.json [common options]
//   jobs.json = [{"scenario": "S.json", "out": "o.png", "model"?: "...", "env"?: "...",
//                 "time"?: 1.5, "animations"?: "all", "variant"?: "..."}, ...]; all jobs run
//   in one page, and each distinct .hdr is prefiltered once (that step is ~90 s on 2 CPU cores).
//   --model / --env default to the scenario's pack_model / pack_lighting resolved against --pack
//   (default $PIAZZA_GLTF_TESTDATA, else the repository's tests/data/gltf). Output: RGBA PNG, (width*dpr) x (height*dpr), transparent background.
//   A JSON line with timings / GL renderer / camera is printed to stdout.
//   --time T plays the glTF's animations (all of them, or those --animations lists) and renders the
//   pose at T seconds (the Sample Viewer's Animation.advance: each channel clamped to its own range,
//   no looping); the camera is framed on the rest pose first, as the generator frames it. Without
//   --time no animation is applied (the generator's goldens are rest poses). --variant NAME selects a
//   KHR_materials_variants variant by name.
//
// Only a static file server on 127.0.0.1 (random port) is used; nothing else is contacted.
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import puppeteer from 'puppeteer-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));

function parseArgs(argv) {
  const a = { dpr: 2, pack: process.env.PIAZZA_GLTF_TESTDATA || path.resolve(HERE, '../../tests/data/gltf'), chromium: '/usr/bin/chromium', autoRadius: false,
              tonemap: 'ACES_HILL_EXPOSURE_BOOST', timeout: 600 };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const v = () => argv[++i];
    if (k === '--scenario') a.scenario = v();
    else if (k === '--out') a.out = v();
    else if (k === '--batch') a.batch = v();
    else if (k === '--model') a.model = v();
    else if (k === '--env') a.env = v();
    else if (k === '--dpr') a.dpr = Number(v());
    else if (k === '--pack') a.pack = v();
    else if (k === '--chromium') a.chromium = v();
    else if (k === '--auto-radius') a.autoRadius = true;
    else if (k === '--tonemap') a.tonemap = v();
    else if (k === '--timeout') a.timeout = Number(v());
    else if (k === '--time') a.time = Number(v());
    else if (k === '--animations') a.animations = v();
    else if (k === '--variant') a.variant = v();
    else throw new Error(`unknown argument ${k}`);
  }
  if (!a.batch && (!a.scenario || !a.out)) throw new Error('need --scenario and --out, or --batch');
  return a;
}

const MIME = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript',
  '.wasm': 'application/wasm', '.json': 'application/json', '.png': 'image/png',
  '.jpg': 'image/jpeg', '.jpeg': 'image/jpeg', '.gltf': 'model/gltf+json', '.glb': 'model/gltf-binary',
  '.bin': 'application/octet-stream', '.hdr': 'application/octet-stream', '.ktx2': 'image/ktx2' };

// Tiny static server: URL prefix -> directory. Bound to 127.0.0.1 only.
function serve(mounts) {
  const server = http.createServer((req, res) => {
    const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    for (const [prefix, dir] of Object.entries(mounts)) {
      if (!url.startsWith(prefix)) continue;
      const file = path.resolve(dir, '.' + url.slice(prefix.length - 1));
      if (!file.startsWith(path.resolve(dir))) break;            // no escaping the mount
      fs.readFile(file, (err, data) => {
        if (err) { res.writeHead(404); res.end(); return; }
        res.writeHead(200, { 'Content-Type': MIME[path.extname(file).toLowerCase()] || 'application/octet-stream' });
        res.end(data);
      });
      return;
    }
    res.writeHead(404); res.end();
  });
  return new Promise((r) => server.listen(0, '127.0.0.1', () => r(server)));
}

async function main() {
  const a = parseArgs(process.argv.slice(2));
  const specs = a.batch ? JSON.parse(fs.readFileSync(a.batch, 'utf8'))
                        : [{ scenario: a.scenario, out: a.out, model: a.model, env: a.env,
                             time: a.time, animations: a.animations, variant: a.variant }];
  const jobs = specs.map((j) => {
    const scenario = JSON.parse(fs.readFileSync(j.scenario, 'utf8'));
    const model = path.resolve(j.model || path.join(a.pack, scenario.pack_model));
    const env = path.resolve(j.env || path.join(a.pack, scenario.pack_lighting));
    for (const f of [model, env]) if (!fs.existsSync(f)) throw new Error(`missing input ${f}`);
    const time = j.time ?? a.time, animations = j.animations ?? a.animations, variant = j.variant ?? a.variant;
    if (time !== undefined && !(Number.isFinite(time) && time >= 0)) throw new Error(`bad time ${time}`);
    return { scenario, model, env, out: j.out, time, animations, variant };
  });

  // URL mounts: /h/ = this folder, /m<i>/ = folder of job i's model, /e<i>/ = folder of job i's env
  const mounts = { '/h/': HERE };
  jobs.forEach((j, i) => { mounts[`/m${i}/`] = path.dirname(j.model); mounts[`/e${i}/`] = path.dirname(j.env); });
  const server = await serve(mounts);
  const base = `http://127.0.0.1:${server.address().port}`;

  const browser = await puppeteer.launch({
    executablePath: a.chromium,
    headless: true,                 // new headless mode
    protocolTimeout: 0,
    args: [
      '--no-sandbox',               // running as root
      '--use-angle=swiftshader',    // WebGL2 through ANGLE on SwiftShader (CPU)
      '--enable-unsafe-swiftshader',// Chromium >=137 refuses SwiftShader WebGL without this
      '--ignore-gpu-blocklist',
      '--enable-webgl',
      '--hide-scrollbars',
      '--disable-dev-shm-usage',
      '--no-first-run', '--no-default-browser-check',
    ],
  });
  let failed = 0;
  try {
    const page = await browser.newPage();
    page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warn') console.error(`[page ${m.type()}] ${m.text()}`); });
    page.on('pageerror', (e) => console.error(`[pageerror] ${e.message}`));
    page.on('requestfailed', (r) => console.error(`[requestfailed] ${r.url()} ${r.failure()?.errorText}`));
    page.on('response', (r) => { if (r.status() >= 400) console.error(`[http ${r.status()}] ${r.url()}`); });
    page.setDefaultTimeout(a.timeout * 1000);

    let viewport = null;
    for (const [i, j] of jobs.entries()) {
      const { width, height } = j.scenario.dimensions;
      if (!viewport || viewport.width !== width || viewport.height !== height) {
        // resize without reloading, so the prefiltered environment cache survives
        viewport = { width, height, deviceScaleFactor: a.dpr };
        await page.setViewport(viewport);
      }
      if (i === 0) {
        await page.goto(`${base}/h/page.html`);
        await page.waitForFunction('window.harnessReady === true');
      }
      const cfg = {
        scenario: j.scenario,
        modelUrl: `${base}/m${i}/${encodeURIComponent(path.basename(j.model))}`,
        envUrl: `${base}/e${i}/${encodeURIComponent(path.basename(j.env))}`,
        libPath: `${base}/h/node_modules/@khronosgroup/gltf-viewer/dist/libs/`,
        sheenLutUrl: `${base}/h/assets/lut_sheen_E.png`,
        autoRadius: a.autoRadius,
        toneMap: a.tonemap,
        time: j.time, animations: j.animations, variant: j.variant,
      };
      // same .hdr file => same cache key even though the mount differs per job
      const envIdx = jobs.findIndex((k) => k.env === j.env);
      cfg.envUrl = `${base}/e${envIdx}/${encodeURIComponent(path.basename(j.env))}`;
      try {
        const t0 = Date.now();
        const result = await page.evaluate((c) => window.renderScenario(c), cfg);
        // Same capture as the generator: page screenshot, PNG, transparent background.
        const t1 = Date.now();
        const png = await page.screenshot({ type: 'png', omitBackground: true });
        fs.writeFileSync(j.out, png);
        result.screenshotMs = Date.now() - t1;
        result.wallMs = Date.now() - t0;
        Object.assign(result, { name: j.scenario.name, out: j.out, model: j.model, env: j.env, time: j.time, variant: j.variant });
        console.log(JSON.stringify(result));
      } catch (e) {
        failed++;
        console.log(JSON.stringify({ name: j.scenario.name, out: j.out, error: String(e.message || e) }));
        await page.goto(`${base}/h/page.html`);             // fresh context after a failure
        await page.waitForFunction('window.harnessReady === true');
      }
    }
  } finally {
    await browser.close();
    server.close();
  }
  if (failed) process.exit(2);
}

main().catch((e) => { console.error(e.stack || String(e)); process.exit(1); });
