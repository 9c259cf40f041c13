// The replay viewer in a real browser (docs/viewer.md, "The browser test"): records a short run with
// the built CLI, serves it with `uvswarm view DIR --port 0`, drives Debian's /usr/bin/chromium with
// playwright-core, and checks that the scene is drawn, the UAVs are all there, play advances time,
// picking a UAV shows its camera views and neighbor estimates, and the metrics cursor follows.
//
//   node tests/viewer/browser_test.mjs --cli build/bin/uvswarm --source . --out DIR [--screenshot PNG]
//
// Exits 0 when every check passed, 1 otherwise (also when the browser cannot start: never skipped).
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1]]);
  return acc;
}, []));
const source = path.resolve(args.source ?? '.');
const cli = path.resolve(args.cli ?? path.join(source, 'build/bin/uvswarm'));
const out = path.resolve(args.out ?? fs.mkdtempSync(path.join(os.tmpdir(), 'uvswarm-viewer-')));
const screenshot = path.resolve(args.screenshot ?? path.join(out, 'viewer.png'));
const chromiumPath = process.env.UVSWARM_CHROMIUM ?? '/usr/bin/chromium';

let failures = 0;
function check(ok, what, detail = '') {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${detail ? `: ${detail}` : ''}`);
  if (!ok) failures++;
  return ok;
}
function fatal(msg) {
  console.error(`browser_test: ${msg}`);
  process.exit(1);
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// playwright-core from the viewer's own npm packages (viewer/package.json's devDependency).
let chromium;
try {
  ({ chromium } = createRequire(path.join(source, 'viewer/package.json'))('playwright-core'));
} catch (e) {
  fatal(`cannot load playwright-core from ${source}/viewer/node_modules (run \`npm ci --prefix viewer\`, or \`make build\`): ${e.message}`);
}
if (!fs.existsSync(cli)) fatal(`no CLI at ${cli}`);

// 1. A short run with UVDAR neighbors (marker points), so that uv.csv has camera samples.
fs.mkdirSync(out, { recursive: true });
const runDir = path.join(out, 'run_open_4');
// The cheap obstacle and flight levels (the shipped scenarios default to lidar and full flight): this
// test is about the viewer, and kinematic UAVs swarm from the first second.
const rec = spawnSync(cli, ['run', 'scenarios/open_4.yaml', '--set', 'duration=15', '--set',
  'perception.neighbors.model=uvdar-points', '--set', 'perception.obstacles.model=known', '--set',
  'flight.model=kinematic', '--out', runDir, '--quiet'], { cwd: source, encoding: 'utf8' });
if (rec.status !== 0) fatal(`uvswarm run failed (${rec.status}): ${rec.stderr}`);
const summary = JSON.parse(fs.readFileSync(path.join(runDir, 'summary.json'), 'utf8'));
const world = JSON.parse(fs.readFileSync(path.join(runDir, 'world.json'), 'utf8'));
const trajRows = fs.readFileSync(path.join(runDir, 'trajectories.csv'), 'utf8').trim().split('\n').slice(1);
const agentsInCsv = new Set(trajRows.map((l) => l.split(',')[1])).size;
const lastT = Number(trajRows[trajRows.length - 1].split(',')[0]);
console.log(`recorded ${runDir}: ${summary.agents} UAVs, ${lastT} s, cameras ${world.uvdar?.cameras?.map((c) => c.name)}`);
check(agentsInCsv === summary.agents, 'trajectories.csv has every UAV of summary.json', `${agentsInCsv} vs ${summary.agents}`);

// 2. The server on a free port; its first stdout line is the address.
const server = spawn(cli, ['view', runDir, '--port', '0'], { cwd: source, stdio: ['ignore', 'pipe', 'pipe'] });
let serverErr = '';
server.stderr.on('data', (d) => { serverErr += d; });
const serverExit = new Promise((r) => server.on('exit', (code, sig) => r({ code, sig })));
const url = await new Promise((resolve) => {
  let text = '';
  const timer = setTimeout(() => resolve(null), 20000);
  server.stdout.on('data', (d) => {
    text += d;
    const m = text.match(/^http:\/\/127\.0\.0\.1:(\d+)\/\n/);
    if (m) { clearTimeout(timer); resolve(m[0].trim()); }
  });
  server.on('exit', () => { clearTimeout(timer); resolve(null); });
});
if (!url) { server.kill('SIGKILL'); fatal(`uvswarm view printed no address; stderr: ${serverErr}`); }
console.log(`server: ${url}`);

let browser = null;
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'uvswarm-chromium-'));
try {
  // The server alone: run files, the three.js module, and refusals.
  const get = async (p) => { const r = await fetch(url + p.slice(1)); return { status: r.status, type: r.headers.get('content-type'), body: await r.text() }; };
  const w = await get('/run/world.json');
  check(w.status === 200 && w.type === 'application/json' && JSON.parse(w.body).goals?.length === world.goals.length,
    'GET /run/world.json', `${w.status} ${w.type}`);
  const three = await get('/node_modules/three/build/three.module.js');
  check(three.status === 200 && three.type.startsWith('text/javascript'), 'GET three.module.js', `${three.status} ${three.type}`);
  // fetch() would normalise the dots away: send the request line as it is.
  const raw = (line) => new Promise((resolve) => {
    const sock = net.connect(Number(new URL(url).port), '127.0.0.1', () => sock.write(`${line}\r\n\r\n`));
    let text = '';
    sock.on('data', (d) => { text += d; });
    sock.on('end', () => resolve(text.split('\r\n')[0]));
    sock.on('error', (e) => resolve(`error ${e.message}`));
  });
  for (const target of ['/run/../summary.json', '/run/%2e%2e/CMakeCache.txt', '/../../etc/passwd', '/.git/config'])
    check((await raw(`GET ${target} HTTP/1.1`)) === 'HTTP/1.1 403 Forbidden', `"${target}" is refused (403)`);
  check((await raw('POST /run/world.json HTTP/1.1')) === 'HTTP/1.1 405 Method Not Allowed', 'POST is refused (405)');
  check((await get('/node_modules/playwright-core/package.json')).status === 404, 'nothing of node_modules but three is served');

  // 3. The browser: Debian's chromium, a fresh profile, no network but loopback (machine notes).
  try {
    browser = await chromium.launchPersistentContext(profile, {
      executablePath: chromiumPath,
      headless: true,
      viewport: { width: 1500, height: 900 },
      // WebGL without a GPU: SwiftShader (newer Chromium wants it asked for explicitly).
      args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
        '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader'],
      timeout: 60000,
    });
  } catch (e) {
    throw new Error(`cannot start the browser ${chromiumPath} (Debian package chromium; scripts/install-deps.sh installs it): ${e.message}`);
  }
  const page = browser.pages()[0] ?? await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  page.on('response', (r) => { if (r.status() >= 400) errors.push(`HTTP ${r.status()}: ${r.url()}`); });
  const t0 = Date.now();
  await page.goto(url, { waitUntil: 'load', timeout: 60000 });
  await page.waitForFunction(() => window.uvswarmViewer && ('ready' in window.uvswarmViewer), null, { timeout: 60000 });
  const ready = await page.evaluate(() => window.uvswarmViewer.ready);
  if (!check(ready === true, 'the page loaded the run', `${Date.now() - t0} ms${ready ? '' : `: ${await page.evaluate(() => window.uvswarmViewer.error)}`}`))
    throw new Error('the viewer did not start');
  await page.waitForFunction(() => window.uvswarmViewer.framesRendered() >= 2, null, { timeout: 30000 });

  // 4. The scene is drawn: the WebGL canvas's pixels, read back by the test itself (the renderer
  // keeps its drawing buffer), are far from one flat colour.
  const pix = await page.evaluate(() => {
    const c = document.querySelector('#scene canvas');
    const t = document.createElement('canvas');
    t.width = c.width; t.height = c.height;
    const g = t.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, t.width, t.height).data;
    const counts = new Map();
    for (let i = 0; i < d.length; i += 4) {
      const k = (d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3);
      counts.set(k, (counts.get(k) ?? 0) + 1);
    }
    const n = d.length / 4;
    const top = Math.max(...counts.values());
    return { w: t.width, h: t.height, distinct: counts.size, nonDominant: 1 - top / n };
  });
  check(pix.w > 300 && pix.h > 300, 'the 3D canvas has a size', `${pix.w}x${pix.h}`);
  check(pix.distinct >= 50 && pix.nonDominant >= 0.05, 'the 3D canvas is not blank',
    `${pix.distinct} distinct colours, ${(100 * pix.nonDominant).toFixed(1)} % of pixels off the dominant colour`);

  // 5. The right number of UAVs: in the scene, in the list, and inside the view.
  const count = await page.evaluate(() => window.uvswarmViewer.uavCount());
  const listed = await page.locator('#uav-list button').count();
  const inView = await page.evaluate(() => window.uvswarmViewer.uavsInView());
  check(count === summary.agents, 'UAVs in the scene', `${count}, the run has ${summary.agents}`);
  check(listed === summary.agents, 'UAVs in the list', `${listed}`);
  check(inView === summary.agents, 'UAVs inside the initial view', `${inView}`);

  // 6. Play: time advances; pause: it stops.
  const before = await page.evaluate(() => window.uvswarmViewer.time());
  const readoutBefore = await page.textContent('#time');
  await page.click('#play');
  await sleep(1500);
  const during = await page.evaluate(() => ({ t: window.uvswarmViewer.time(), playing: window.uvswarmViewer.playing() }));
  const readoutDuring = await page.textContent('#time');
  const sliderDuring = Number(await page.inputValue('#slider'));
  check(during.playing, 'the play button starts playing');
  check(during.t > before + 0.5 && during.t < before + 10, 'time advances while playing (1x)', `${before.toFixed(2)} -> ${during.t.toFixed(2)} s in 1.5 s`);
  check(readoutDuring !== readoutBefore && Math.abs(sliderDuring - during.t) < 0.5, 'the time readout and the slider follow',
    `"${readoutBefore}" -> "${readoutDuring}", slider ${sliderDuring}`);
  await page.click('#play');
  const paused = await page.evaluate(() => window.uvswarmViewer.time());
  await sleep(500);
  const stillPaused = await page.evaluate(() => window.uvswarmViewer.time());
  check(stillPaused === paused, 'pause stops time', `${paused.toFixed(3)} -> ${stillPaused.toFixed(3)}`);

  // 7. Speed: at 5x, 1 s of wall time is about 5 s of run (the run is 15 s long).
  await page.selectOption('#speed', '5');
  await page.evaluate(() => window.uvswarmViewer.seek(0));
  await page.click('#play');
  await sleep(1000);
  const fast = await page.evaluate(() => { window.uvswarmViewer.pause(); return window.uvswarmViewer.time(); });
  check(fast > 2 && fast < 14, 'the speed selector speeds playback up (5x, 1x would give 1 s)', `${fast.toFixed(2)} s after 1 s`);

  // 8. Pick a UAV by clicking its body in the 3D view, at t = 8 s.
  await page.evaluate(() => window.uvswarmViewer.seek(8));
  const target = 1;
  const sp = await page.evaluate((i) => window.uvswarmViewer.screenPosition(i), target);
  await page.mouse.click(sp.x, sp.y);
  await sleep(200);
  const sel = await page.evaluate(() => window.uvswarmViewer.selected());
  check(sel === target, 'clicking a UAV in the 3D view selects it', `clicked at (${sp.x.toFixed(0)}, ${sp.y.toFixed(0)}), selected ${sel}`);
  if (sel !== target) await page.click(`#uav-list button[data-agent="${target}"]`);

  // 9. Its camera views: one canvas per camera of world.json, truth blobs and decoded detections
  // drawn at the sample at or before the slider's time.
  const camCanvases = await page.locator('#cameras canvas').count();
  check(camCanvases === (world.uvdar?.cameras?.length ?? -1) && camCanvases >= 2, 'one canvas per UV camera', `${camCanvases}`);
  const cam = await page.evaluate(() => window.uvswarmViewer.cameraStats());
  check(cam && cam.t <= 8 + 1e-9 && cam.t > 8 - 0.5 - 1e-9, 'the camera sample is the one at or before the slider', `${cam?.t}`);
  check(cam && cam.truth > 0 && cam.lit > 0 && cam.decoded > 0, 'the camera panel drew truth blobs and decoded detections',
    JSON.stringify(cam));
  // The detections' colour (#4cf0ff) on the canvases, read back by the test.
  const dots = await page.evaluate(() => [...document.querySelectorAll('#cameras canvas')].map((c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] === 0x4c && d[i + 1] === 0xf0 && d[i + 2] === 0xff) n++;
    return n;
  }));
  check(dots.reduce((a, b) => a + b, 0) > 50, 'detection dots are on the camera canvases', `pixels per camera ${dots}`);

  // 10. Its neighbor estimates against the truth, in 3D.
  const nb = await page.evaluate(() => window.uvswarmViewer.neighborStats());
  const errs = nb?.rows?.map((r) => r.error).filter(Number.isFinite) ?? [];
  check(nb && nb.rows.length >= 1 && nb.rows.length <= summary.agents - 1, 'neighbor estimates shown', `${nb?.rows?.length} at t = ${nb?.t}`);
  check(errs.length === nb?.rows?.length && errs.every((e) => e < 3), 'each estimate has its truth, within 3 m',
    errs.map((e) => e.toFixed(2)).join(', '));

  // 11. The metric curves' cursor follows the slider.
  await page.evaluate(() => window.uvswarmViewer.seek(3));
  const m3 = await page.textContent('#metrics-values');
  // Dragging the slider: its value changes and it fires 'input'.
  await page.$eval('#slider', (el) => { el.value = '12'; el.dispatchEvent(new Event('input', { bubbles: true })); });
  await page.waitForFunction(() => document.querySelector('#metrics-values').textContent.startsWith('t = 12.0 s'), null,
    { timeout: 5000 }).catch(() => {});
  const m12 = await page.textContent('#metrics-values');
  check(/^t = 3\.0 s: min UAV distance \d/.test(m3) && /^t = 12\.0 s: /.test(m12), 'the metrics readout follows the slider',
    `"${m3.slice(0, 40)}" / "${m12.slice(0, 40)}"`);

  check(errors.length === 0, 'no page errors, console errors or failed requests', errors.join(' | '));

  await page.evaluate(() => window.uvswarmViewer.seek(8));
  fs.mkdirSync(path.dirname(screenshot), { recursive: true });
  await page.screenshot({ path: screenshot });
  check(fs.statSync(screenshot).size > 20000, 'screenshot saved', screenshot);
} catch (e) {
  check(false, 'browser test', e.message);
} finally {
  if (browser) await browser.close().catch(() => {});
  fs.rmSync(profile, { recursive: true, force: true });
  // Ctrl-C is how a user stops the server: it must exit 0.
  server.kill('SIGINT');
  const ended = await Promise.race([serverExit, sleep(10000).then(() => null)]);
  if (!ended) server.kill('SIGKILL');
  check(ended && ended.code === 0, 'uvswarm view exits 0 on Ctrl-C (SIGINT)', JSON.stringify(ended));
}
console.log(failures ? `browser_test: ${failures} check(s) failed` : `browser_test: all checks passed; screenshot ${screenshot}`);
process.exit(failures ? 1 : 0);
