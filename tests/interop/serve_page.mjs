// Drives `easecam serve`'s page in headless Chromium over the DevTools protocol on a pipe
// (--remote-debugging-pipe: no port, no npm package) as an operator would: the library, the
// take view, a drag of the segment's end, an export download and the live view. Prints one
// JSON object of what it saw; test_serve_page.cpp judges it, the screenshot and the download.
// Usage: node serve_page.mjs CHROMIUM URL OUT_DIR
import { spawn } from 'node:child_process';
import { mkdtempSync, writeFileSync, existsSync, renameSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const [chromium, url, outDir] = process.argv.slice(2);
const profile = mkdtempSync(join(tmpdir(), 'easecam-chromium-'));
const browser = spawn(chromium, [
  '--headless=new', '--remote-debugging-pipe', '--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage',
  '--no-first-run', '--no-default-browser-check', '--disable-extensions', '--mute-audio', '--hide-scrollbars',
  `--user-data-dir=${profile}`, 'about:blank',
], { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'] });
let chromiumLog = '';
browser.stderr.on('data', (d) => { chromiumLog += d; });

// ---- the protocol: JSON messages separated by NUL bytes, fd 3 in, fd 4 out ------------------
let nextId = 1, buffer = Buffer.alloc(0);
const pending = new Map(), listeners = [];
browser.stdio[4].on('data', (chunk) => {
  buffer = Buffer.concat([buffer, chunk]);
  for (let end; (end = buffer.indexOf(0)) >= 0; buffer = buffer.subarray(end + 1)) {
    const msg = JSON.parse(buffer.subarray(0, end).toString('utf8'));
    if (msg.id && pending.has(msg.id)) {
      const { resolve, reject, method } = pending.get(msg.id);
      pending.delete(msg.id);
      if (msg.error) reject(new Error(`${method}: ${msg.error.message}`)); else resolve(msg.result);
    } else if (msg.method) {
      for (const l of listeners) l(msg);
    }
  }
});
function send(method, params = {}, sessionId) {
  const id = nextId++;
  browser.stdio[3].write(JSON.stringify({ id, method, params, ...(sessionId ? { sessionId } : {}) }) + '\0');
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject, method }));
}
function waitEvent(method, test = () => true, timeoutMs = 15000) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`timed out waiting for ${method}`)), timeoutMs);
    const l = (msg) => {
      if (msg.method !== method || !test(msg.params)) return;
      clearTimeout(timer);
      listeners.splice(listeners.indexOf(l), 1);
      resolve(msg.params);
    };
    listeners.push(l);
  });
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

let session;
async function evaluate(expression) {
  const r = await send('Runtime.evaluate', { expression, returnByValue: true, awaitPromise: true }, session);
  if (r.exceptionDetails) throw new Error(`page: ${r.exceptionDetails.exception?.description || r.exceptionDetails.text}`);
  return r.result.value;
}
// Polls the page until `expression` is truthy (the page's data-* counters, mark() in app.js).
async function until(expression, what, timeoutMs = 15000) {
  const start = Date.now();
  for (;;) {
    const v = await evaluate(expression);
    if (v) return v;
    if (Date.now() - start > timeoutMs) {
      const message = await evaluate("document.getElementById('message').textContent");
      throw new Error(`timed out waiting for ${what} (page message: ${message || 'none'})`);
    }
    await sleep(50);
  }
}
const counter = (name) => `Number(document.body?.dataset.${name} || 0)`;
async function mouse(type, x, y, buttons) {
  await send('Input.dispatchMouseEvent', { type, x, y, button: 'left', buttons, clickCount: 1 }, session);
}

async function main() {
  const seen = {};
  const { targetId } = await send('Target.createTarget', { url: 'about:blank' });
  ({ sessionId: session } = await send('Target.attachToTarget', { targetId, flatten: true }));
  await send('Page.enable', {}, session);
  await send('Runtime.enable', {}, session);
  const consoleErrors = [];
  listeners.push((m) => {
    if (m.method === 'Runtime.exceptionThrown') consoleErrors.push(m.params.exceptionDetails.exception?.description || 'exception');
    if (m.method === 'Runtime.consoleAPICalled' && m.params.type === 'error')
      consoleErrors.push(m.params.args.map((a) => a.value ?? a.description).join(' '));
  });
  await send('Emulation.setDeviceMetricsOverride', { width: 1280, height: 960, deviceScaleFactor: 1, mobile: false }, session);
  await send('Browser.setDownloadBehavior', { behavior: 'allowAndName', downloadPath: outDir, eventsEnabled: true });

  // The library.
  await send('Page.navigate', { url: `${url}#/library` }, session);
  await until(`${counter('libraryReady')} >= 1`, 'the library');
  seen.library = await evaluate(`[...document.querySelectorAll('#library tbody tr[data-take]')].map((tr) => ({
    id: Number(tr.dataset.take), text: tr.textContent, sparkBars: tr.querySelectorAll('svg.sparkline rect').length }))`);
  const id = seen.library.length ? seen.library[0].id : 0;

  // The take view: its curves in the DOM, then a screenshot of what is drawn.
  await evaluate(`location.hash = '#/take/${id}'`);
  await until(`${counter('takeReady')} >= 1 && ${counter('frameDrawn')} >= 1`, 'the take view');
  const describe = `(() => {
    const d = (sel) => document.querySelector(sel)?.getAttribute('d') || '';
    return { parameter: d('#curve-parameter'), speed: d('#curve-speed'), ease: d('#curve-ease'),
      bars: document.querySelectorAll('#timing-bars rect').length, keys: document.querySelectorAll('#fit-keys rect.key').length,
      handles: document.querySelectorAll('#fit-keys line.handle-line').length,
      offsetLine: !!document.getElementById('offset-line'), band: document.getElementById('segment-band')?.getAttribute('width'),
      legend: document.querySelector('#plot-speed .legend')?.textContent || '',
      frameLabel: document.getElementById('frame-label')?.textContent || '' };
  })()`;
  seen.take = await evaluate(describe);
  await evaluate('window.scrollTo(0, 0)');
  await sleep(100);
  const shot = await send('Page.captureScreenshot', { format: 'png' }, session);
  writeFileSync(join(outDir, 'take.png'), Buffer.from(shot.data, 'base64'));

  // Scrubbing: the range input shows another frame.
  const drawnBefore = await evaluate(counter('frameDrawn'));
  await evaluate(`(() => { const r = document.getElementById('frame-range'); r.value = 3; r.dispatchEvent(new Event('input')); })()`);
  await until(`${counter('frameDrawn')} > ${drawnBefore}`, 'the scrubbed frame');
  seen.scrubbed = await evaluate("document.getElementById('frame-label').textContent");

  // Drag the segment's end 6 frames to the left, with the mouse as an operator would.
  await evaluate("document.getElementById('segment-te').scrollIntoView({ block: 'center' })");
  await sleep(100);
  const geometry = await evaluate(`(() => {
    const ts = document.getElementById('segment-ts'), te = document.getElementById('segment-te');
    const a = ts.getBoundingClientRect(), b = te.getBoundingClientRect();
    const frames = Number(te.dataset.frame) - Number(ts.dataset.frame);
    return { x: b.x + b.width / 2, y: b.y + b.height / 2, pxPerFrame: (b.x - a.x) / frames, te: Number(te.dataset.frame) };
  })()`);
  seen.dragFrom = geometry.te;
  const targetX = geometry.x - 6 * geometry.pxPerFrame;
  await mouse('mouseMoved', geometry.x, geometry.y, 0);
  await mouse('mousePressed', geometry.x, geometry.y, 1);
  for (let k = 1; k <= 6; ++k) await mouse('mouseMoved', geometry.x + (targetX - geometry.x) * (k / 6), geometry.y, 1);
  await mouse('mouseReleased', targetX, geometry.y, 0);
  await until(`${counter('cutDone')} >= 1 && ${counter('takeReady')} >= 2`, 'the re-cut', 15000);
  seen.afterCut = await evaluate(describe);
  seen.cutMessage = await evaluate("document.getElementById('message').textContent");

  // Export a glTF with the form, as a download.
  await evaluate(`(() => {
    const f = document.getElementById('export-form');
    f.elements.format.value = 'gltf'; f.elements.from.value = '0,0,0'; f.elements.to.value = '2,0.5,0'; f.elements.fps.value = '24';
    document.getElementById('export-download').click();
  })()`);
  const begun = await waitEvent('Browser.downloadWillBegin');
  await waitEvent('Browser.downloadProgress', (p) => p.guid === begun.guid && (p.state === 'completed' || p.state === 'canceled'));
  seen.download = { suggested: begun.suggestedFilename };
  const file = join(outDir, begun.guid);
  if (existsSync(file)) renameSync(file, join(outDir, 'export.gltf'));
  seen.exportStatus = await until("document.getElementById('export-status').textContent", 'the export status');

  // Compare: the take with itself is refused by the page (two different takes needed).
  // Live: connect, see the appliance's heartbeats, disconnect.
  await evaluate(`location.hash = '#/live'`);
  await until("document.getElementById('live-toggle')", 'the live view');
  await evaluate("document.getElementById('live-toggle').click()");
  await until(`${counter('liveUpdated')} >= 1 && document.getElementById('live-state').textContent.startsWith('Connected')`,
    'live updates', 15000).catch((e) => { seen.liveError = e.message; });
  seen.live = await evaluate("({ state: document.getElementById('live-state').textContent, speed: document.getElementById('live-speed').textContent })");
  await evaluate("document.getElementById('live-toggle').click()");
  await sleep(300);

  seen.consoleErrors = consoleErrors;
  console.log(JSON.stringify(seen));
}

const watchdog = setTimeout(() => { console.error('serve_page: timed out'); browser.kill('SIGKILL'); process.exit(3); }, 50000);
// The profile is removed once Chromium has exited (it writes there until then).
const exited = new Promise((resolve) => browser.on('exit', resolve));
async function finish(code) {
  clearTimeout(watchdog);
  const closed = send('Browser.close').catch(() => {});
  await Promise.race([Promise.all([closed, exited]), sleep(3000)]);
  if (browser.exitCode === null) { browser.kill('SIGKILL'); await exited; }
  try { rmSync(profile, { recursive: true, force: true }); } catch (e) { /* left in $TMPDIR */ }
  process.exit(code);
}
main().then(() => finish(0)).catch((e) => {
  console.error(`serve_page: ${e.message}\n${chromiumLog.slice(-2000)}`);
  return finish(1);
});
