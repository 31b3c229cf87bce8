// Browser test of a gough HTML report.
//
//   node report/test/browser.mjs <report.html> <screenshot.png>
//
// Opens the report in headless Debian Chromium (software WebGL, a new empty
// profile, no network) and fails on: any console error or warning, any page
// error, any request that is not file:/data:/blob:, a blank 3D view, or a
// layer toggle that does not change the picture and the layer's visibility.
// Saves a full-page screenshot to <screenshot.png>.
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [htmlArg, shotArg] = process.argv.slice(2);
if (!htmlArg || !shotArg) {
  console.error('usage: node report/test/browser.mjs <report.html> <screenshot.png>');
  process.exit(2);
}
const htmlPath = resolve(htmlArg);
const shotPath = resolve(shotArg);
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
if (!existsSync(htmlPath)) {
  console.error(`FAIL: no report at ${htmlArg}`);
  process.exit(1);
}
if (!existsSync(executablePath)) {
  console.error(`FAIL: no Chromium at ${executablePath} (apt-get install -y chromium, or set CHROMIUM)`);
  process.exit(1);
}

const READY_TIMEOUT_MS = Number(process.env.GOUGH_READY_TIMEOUT_MS || 180000);
const ALLOWED = /^(file|data|blob):/i;
// Chromium itself logs this when its software compositor reads back a WebGL
// canvas (any WebGL page does it with --disable-gpu); it is not page code.
const BROWSER_NOISE = [/^\[\.WebGL-[0-9a-fx]+\]GL Driver Message \(OpenGL, Performance, [A-Z_]+, High\): GPU stall due to ReadPixels/];
const problems = [];
const notes = [];
const check = (ok, message) => {
  if (!ok) problems.push(message);
  return ok;
};

// Fraction of pixels that differ from the background (the most common colour).
function nonBackground(png) {
  const img = PNG.sync.read(png);
  const d = img.data;
  const freq = new Map();
  for (let i = 0; i < d.length; i += 4) {
    const key = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
    freq.set(key, (freq.get(key) || 0) + 1);
  }
  let bg = 0;
  let best = -1;
  for (const [k, n] of freq) if (n > best) [bg, best] = [k, n];
  const [r0, g0, b0] = [bg >> 16, (bg >> 8) & 255, bg & 255];
  let n = 0;
  for (let i = 0; i < d.length; i += 4) {
    if (Math.abs(d[i] - r0) + Math.abs(d[i + 1] - g0) + Math.abs(d[i + 2] - b0) > 24) n++;
  }
  return { fraction: n / (img.width * img.height), width: img.width, height: img.height };
}

// Fraction of pixels that differ clearly between two same-size PNGs.
function difference(a, b) {
  const A = PNG.sync.read(a);
  const B = PNG.sync.read(b);
  if (A.width !== B.width || A.height !== B.height) return 1;
  let n = 0;
  for (let i = 0; i < A.data.length; i += 4) {
    const dd = Math.abs(A.data[i] - B.data[i]) + Math.abs(A.data[i + 1] - B.data[i + 1]) + Math.abs(A.data[i + 2] - B.data[i + 2]);
    if (dd > 24) n++;
  }
  return n / (A.width * A.height);
}

const pct = (f) => `${(100 * f).toFixed(2)} %`;

const userDataDir = mkdtempSync(join(tmpdir(), 'gough-chromium-'));
let context;
let exitCode = 0;
try {
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    viewport: { width: 1280, height: 900 },
    deviceScaleFactor: 1,
    offline: true,
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
    ],
  });
  // Block (and report) anything that would leave the machine.
  await context.route('**/*', (route) => {
    const url = route.request().url();
    if (ALLOWED.test(url)) return route.continue();
    problems.push(`network request to ${url}`);
    return route.abort();
  });
  const page = context.pages()[0] || (await context.newPage());
  page.on('console', (msg) => {
    const type = msg.type();
    if (type !== 'error' && type !== 'warning') return;
    if (BROWSER_NOISE.some((re) => re.test(msg.text()))) return;
    problems.push(`console ${type}: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
  page.on('request', (req) => {
    if (!ALLOWED.test(req.url())) problems.push(`network request to ${req.url()}`);
  });
  page.on('requestfailed', (req) => {
    if (ALLOWED.test(req.url())) problems.push(`failed to load ${req.url()}`);
  });

  const t0 = Date.now();
  await page.goto(pathToFileURL(htmlPath).href, { waitUntil: 'load', timeout: READY_TIMEOUT_MS });
  await page.waitForFunction(() => window.__goughReady === true, null, { timeout: READY_TIMEOUT_MS, polling: 100 });
  notes.push(`ready after ${((Date.now() - t0) / 1000).toFixed(1)} s`);

  const info = await page.evaluate(() => {
    const g = window.__gough || {};
    const layers = g.layers || {};
    const gl = g.renderer ? g.renderer.getContext() : null;
    return {
      hasRenderer: !!g.renderer,
      webgl2: typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext,
      layers: Object.fromEntries(
        Object.entries(layers).map(([k, l]) => [k, { visible: l.visible, count: l.isInstancedMesh ? l.count : null, type: l.type }]),
      ),
      summaryRows: document.querySelectorAll('#summary tr').length,
      slices: document.querySelectorAll('#slices svg').length,
      dataSlices: (JSON.parse(document.getElementById('gough-data').textContent).slices || []).length,
      // Boxes decoded from the packed element, against the paving's counts.
      decoded: (() => {
        const d = window.__goughData || {};
        const n = (s, k) => (d[s] && Array.isArray(d[s][k]) ? d[s][k].length : null);
        const c = (s) => (d[s] && d[s].counts ? d[s].counts.boundary : null);
        return { ws: n('workspace', 'boundary'), wsCount: c('workspace'), sing: n('singularity', 'boundary') };
      })(),
      download: !!document.getElementById('download-json'),
      canvas: (() => {
        const c = document.getElementById('view');
        return c ? [c.width, c.height] : null;
      })(),
    };
  });
  notes.push(`canvas ${info.canvas}, layers ${JSON.stringify(info.layers)}`);
  check(info.hasRenderer, 'window.__gough.renderer is missing (no WebGL?)');
  check(info.webgl2, 'the renderer has no WebGL 2 context');
  for (const k of ['wsBoundary', 'wsInner', 'singular', 'msfs', 'points']) {
    check(k in info.layers, `window.__gough.layers.${k} is missing`);
  }
  notes.push(`decoded boxes ${JSON.stringify(info.decoded)}`);
  check(info.download, 'the page has no #download-json button');
  if (info.decoded.wsCount !== null) {
    check(info.decoded.ws === info.decoded.wsCount, `decoded ${info.decoded.ws} workspace boundary boxes, the paving has ${info.decoded.wsCount}`);
    const drawn = info.layers.wsBoundary.count;
    check(drawn === null ? info.decoded.ws === 0 : drawn === info.decoded.ws, `the boundary layer draws ${drawn} of ${info.decoded.ws} boxes`);
  }
  check(info.summaryRows >= 5, `#summary has only ${info.summaryRows} rows`);
  check(info.slices === info.dataSlices, `#slices shows ${info.slices} SVGs, the data has ${info.dataSlices}`);

  const ids = ['view', 'toggle-ws-boundary', 'toggle-ws-inner', 'toggle-singular', 'toggle-msfs', 'toggle-points', 'summary', 'slices'];
  const missing = await page.evaluate((list) => list.filter((id) => !document.getElementById(id)), ids);
  if (missing.length) throw new Error(`the page has no element with id ${missing.map((id) => `#${id}`).join(', ')}`);

  const canvas = page.locator('#view');
  const frame = async () => {
    // Two animation frames: the on-demand render has run and been presented.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    return canvas.screenshot({ animations: 'disabled' });
  };

  const shot1 = await frame();
  const filled = nonBackground(shot1);
  notes.push(`3D view: ${pct(filled.fraction)} of ${filled.width}x${filled.height} pixels are not background`);
  check(filled.fraction > 0.02, `the 3D view looks blank (${pct(filled.fraction)} non-background pixels)`);

  // Toggle the workspace boundary off: the picture and the flag must change.
  const wasVisible = await page.evaluate(() => window.__gough.layers.wsBoundary.visible);
  check(wasVisible === true, 'the workspace boundary layer is not visible by default');
  await page.click('#toggle-ws-boundary');
  const nowVisible = await page.evaluate(() => window.__gough.layers.wsBoundary.visible);
  check(nowVisible === !wasVisible, `clicking #toggle-ws-boundary left wsBoundary.visible = ${nowVisible}`);
  const shot2 = await frame();
  const diff = difference(shot1, shot2);
  notes.push(`toggling the workspace boundary changed ${pct(diff)} of the pixels`);
  check(diff > 0.01, `toggling the workspace boundary barely changed the picture (${pct(diff)})`);

  // Inner boxes (hidden by default) on, then both back to the defaults.
  if (await page.isEnabled('#toggle-ws-inner')) {
    check((await page.evaluate(() => window.__gough.layers.wsInner.visible)) === false, 'inner boxes are visible by default');
    await page.click('#toggle-ws-inner');
    check(await page.evaluate(() => window.__gough.layers.wsInner.visible), 'clicking #toggle-ws-inner did not show the inner boxes');
    const shot3 = await frame();
    const d3 = difference(shot2, shot3);
    notes.push(`showing the inner boxes changed ${pct(d3)} of the pixels`);
    check(d3 > 0.005, `showing the inner boxes barely changed the picture (${pct(d3)})`);
    await page.click('#toggle-ws-inner');
  }
  await page.click('#toggle-ws-boundary');
  check(await page.evaluate(() => window.__gough.layers.wsBoundary.visible), 'clicking #toggle-ws-boundary again did not show it');
  const shot4 = await frame();
  const back = difference(shot1, shot4);
  check(back < 0.01, `restoring the default layers did not restore the picture (${pct(back)} differ)`);

  // "Download JSON" saves the whole data: the page's JSON with every box, as decoded.
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: READY_TIMEOUT_MS }), page.click('#download-json')]);
  const saved = JSON.parse(readFileSync(await download.path(), 'utf8'));
  const same = await page.evaluate((s) => JSON.stringify(s) === JSON.stringify(window.__goughData), saved);
  check(same, 'the downloaded JSON differs from the data of the page');
  check(saved.schema === 'gough-report/1', `the downloaded JSON has schema ${saved.schema}`);
  const nSaved = saved.workspace && Array.isArray(saved.workspace.boundary) ? saved.workspace.boundary.length : null;
  check(nSaved === info.decoded.ws, `the downloaded JSON has ${nSaved} workspace boundary boxes, the page ${info.decoded.ws}`);
  notes.push(`downloaded ${download.suggestedFilename()} with ${nSaved} workspace boundary boxes`);

  await page.screenshot({ path: shotPath, fullPage: true });
  writeFileSync(shotPath.replace(/\.png$/i, '') + '-view.png', shot1);
  notes.push(`screenshots: ${shotArg} (page), ${shotArg.replace(/\.png$/i, '')}-view.png (3D view)`);
} catch (e) {
  problems.push(`test aborted: ${e && e.message ? e.message.split('\n')[0] : e}`);
} finally {
  if (context) await context.close().catch(() => {});
  rmSync(userDataDir, { recursive: true, force: true });
}

for (const n of notes) console.log(`  ${n}`);
const unique = [...new Set(problems)];
if (unique.length) {
  console.error(`FAIL: ${unique.length} problem(s) with ${htmlArg}:`);
  for (const p of unique) console.error(`  - ${p}`);
  console.log('0 passed, 1 failed');
  exitCode = 1;
} else {
  console.log(`browser test of ${htmlArg}: OK`);
  console.log('1 passed, 0 failed');
}
process.exit(exitCode);
