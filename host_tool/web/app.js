// easecam serve's page: the take library, a take drawn as a graph editor draws it, compare,
// export and the appliance's live view. Plain JavaScript, no libraries: everything it shows
// comes from this machine's /api/ (docs/web.md).
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const COLOURS = ['#f2b84b', '#59c2ff', '#8fd18f', '#c678dd'];

// ---- small DOM helpers: text goes in as text, never as markup ----------------------------
function h(tag, attrs, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on')) el.addEventListener(k.slice(2), v);
    else if (k === 'text') el.textContent = v;
    else el.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat()) if (c !== null && c !== undefined) el.append(c);
  return el;
}
function s(tag, attrs, ...children) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null) continue;
    if (k === 'text') el.textContent = v; else el.setAttribute(k, v);
  }
  for (const c of children.flat()) if (c) el.append(c);
  return el;
}
function fmt(v, digits = 2) { return v === null || v === undefined ? '–' : Number(v).toFixed(digits); }
function message(text, info) {
  const m = document.getElementById('message');
  m.hidden = !text;
  m.textContent = text || '';
  m.className = info ? 'info' : '';
}
async function api(path, options) {
  const res = await fetch(path, options);
  if (!res.ok) {
    let text = `HTTP ${res.status}`;
    try { text = (await res.json()).error || text; } catch (e) { /* not JSON */ }
    throw new Error(text);
  }
  return res;
}
async function getJson(path) { return (await api(path)).json(); }
async function sendJson(path, body, method = 'POST') {
  return api(path, { method, headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
}
// Counters the page test waits on (tests/interop/serve_page.mjs).
function mark(name) { document.body.dataset[name] = String(Number(document.body.dataset[name] || 0) + 1); }

// ---- plots ---------------------------------------------------------------------------------
// A plot box: x and y ranges mapped into a viewBox with margins for the axis labels.
function plotBox(width, height, x0, x1, y0, y1) {
  const m = { l: 44, r: 12, t: 10, b: 30 };
  const sx = (x) => m.l + ((x - x0) / ((x1 - x0) || 1)) * (width - m.l - m.r);
  const sy = (y) => height - m.b - ((y - y0) / ((y1 - y0) || 1)) * (height - m.t - m.b);
  const fx = (px) => x0 + ((px - m.l) / (width - m.l - m.r)) * (x1 - x0);
  const svg = s('svg', { viewBox: `0 0 ${width} ${height}`, width, height });
  return { svg, sx, sy, fx, m, width, height, x0, x1, y0, y1 };
}
function ticks(a, b, n) {
  const span = b - a || 1;
  const raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((k) => k * p).find((k) => k >= raw) || raw;
  const out = [];
  for (let v = Math.ceil(a / step) * step; v <= b + 1e-9; v += step) out.push(+v.toFixed(10));
  return out;
}
function axes(box, xLabel, yLabel, xTickText) {
  const g = s('g', {});
  for (const x of ticks(box.x0, box.x1, 8)) {
    g.append(s('line', { class: 'grid', x1: box.sx(x), x2: box.sx(x), y1: box.sy(box.y0), y2: box.sy(box.y1) }));
    g.append(s('text', { class: 'axis-label', x: box.sx(x), y: box.height - box.m.b + 13, 'text-anchor': 'middle',
      text: xTickText ? xTickText(x) : String(x) }));
  }
  for (const y of ticks(box.y0, box.y1, 5)) {
    g.append(s('line', { class: 'grid', x1: box.sx(box.x0), x2: box.sx(box.x1), y1: box.sy(y), y2: box.sy(y) }));
    g.append(s('text', { class: 'axis-label', x: box.m.l - 5, y: box.sy(y) + 4, 'text-anchor': 'end', text: String(y) }));
  }
  g.append(s('text', { class: 'axis-label', x: (box.m.l + box.width - box.m.r) / 2, y: box.height - 3,
    'text-anchor': 'middle', text: xLabel }));
  g.append(s('text', { class: 'axis-label', x: 10, y: box.m.t + 8, text: yLabel }));
  box.svg.append(g);
}
function pathOf(points) {
  return points.map(([x, y], i) => `${i ? 'L' : 'M'}${x.toFixed(2)},${y.toFixed(2)}`).join('');
}
function sparkSvg(values, width = 120, height = 22) {
  const svg = s('svg', { viewBox: `0 0 ${width} ${height}`, width, height, class: 'sparkline' });
  const peak = Math.max(...values, 1e-9), w = width / Math.max(values.length, 1);
  values.forEach((v, i) => {
    const bar = Math.max(1, (v / peak) * (height - 2));
    svg.append(s('rect', { class: 'spark', x: i * w, y: height - bar, width: Math.max(w - 0.5, 0.5), height: bar }));
  });
  return svg;
}
function legend(items) {
  return h('div', { class: 'legend' }, items.map(([cls, text]) => h('span', { class: cls, text })));
}

// ---- library -------------------------------------------------------------------------------
const libraryState = { sort: 'time', dir: -1, from: '', to: '', selected: new Set() };

async function showLibrary(view) {
  const data = await getJson('/api/library');
  document.getElementById('library-path').textContent = `library ${data.library}`;
  const table = h('table', { id: 'library' });
  const columns = [
    ['', null], ['Take', 'id'], ['Recorded (UTC)', 'time'], ['Length', 'duration_s', 'num'], ['Move', 'move_s', 'num'],
    ['Gestures', 'gestures', 'num'], ['Peak px/frame', 'peak_speed', 'num'], ['Speed', null], ['Notes', null], ['', null],
  ];
  const body = h('tbody');
  const render = () => {
    body.replaceChildren();
    const from = libraryState.from, to = libraryState.to;
    const rows = data.takes.filter((t) => {
      const day = (t.time || '').slice(0, 10);
      return (!from || day >= from) && (!to || day <= to);
    });
    const key = libraryState.sort;
    rows.sort((a, b) => {
      const x = a[key] ?? '', y = b[key] ?? '';
      return (x < y ? -1 : x > y ? 1 : 0) * libraryState.dir;
    });
    for (const t of rows) {
      const notes = [];
      if (t.rejected) notes.push('rejected');
      if (t.has_frames === false) notes.push('no frames');
      if (t.error) notes.push(t.error);
      const check = h('input', { type: 'checkbox', 'aria-label': `compare ${t.name}`,
        onchange: (e) => { e.target.checked ? libraryState.selected.add(t.id) : libraryState.selected.delete(t.id); } });
      check.checked = libraryState.selected.has(t.id);
      body.append(h('tr', { 'data-take': t.id },
        h('td', {}, check),
        h('td', {}, h('a', { href: `#/take/${t.id}`, text: t.name })),
        h('td', { text: (t.time || '').replace('T', ' ').replace('Z', '') }),
        h('td', { class: 'num', text: t.duration_s !== undefined ? `${fmt(t.duration_s)} s` : '–' }),
        h('td', { class: 'num', text: t.move_s ? `${fmt(t.move_s)} s` : '–' }),
        h('td', { class: 'num', text: t.gestures ?? '–' }),
        h('td', { class: 'num', text: fmt(t.peak_speed) }),
        h('td', {}, t.sparkline ? sparkSvg(t.sparkline) : ''),
        h('td', { class: t.error ? 'note bad' : 'note', text: notes.join(', ') }),
        h('td', {}, h('button', { class: 'danger', text: 'Delete', onclick: () => deleteTake(t) }))));
    }
    if (!rows.length)
      body.append(h('tr', {}, h('td', { colspan: columns.length, class: 'note',
        text: data.takes.length ? 'No take in these dates.' : (data.exists ? 'The library holds no takes yet: easecam pull fills it.'
          : `No library at ${data.library} yet: easecam pull fills it.`) })));
  };
  const head = h('tr', {}, columns.map(([label, key, cls]) => {
    const th = h('th', { class: [key ? 'sortable' : '', cls || '', key === libraryState.sort ? (libraryState.dir > 0 ? 'sorted-asc' : 'sorted-desc') : ''].join(' ').trim(), text: label });
    if (key) th.addEventListener('click', () => {
      libraryState.dir = libraryState.sort === key ? -libraryState.dir : 1;
      libraryState.sort = key;
      head.querySelectorAll('th').forEach((x) => x.classList.remove('sorted-asc', 'sorted-desc'));
      th.classList.add(libraryState.dir > 0 ? 'sorted-asc' : 'sorted-desc');
      render();
    });
    return th;
  }));
  table.append(h('thead', {}, head), body);
  const dateInput = (which) => h('input', { type: 'date', value: libraryState[which],
    onchange: (e) => { libraryState[which] = e.target.value; render(); } });
  const filters = h('div', { class: 'filters' },
    h('label', {}, 'From ', dateInput('from')), h('label', {}, 'to ', dateInput('to')),
    h('button', { id: 'compare-selected', text: 'Compare selected (2–4)', onclick: () => {
      const ids = [...libraryState.selected];
      if (ids.length < 2 || ids.length > 4) return message('Tick two to four takes to compare them.');
      location.hash = `#/compare/${ids.join(',')}`;
    } }),
    h('span', { class: 'note', text: `${data.takes.length} take${data.takes.length === 1 ? '' : 's'}` }));
  render();
  view.replaceChildren(h('h2', { text: 'Takes' }), filters, table);
  mark('libraryReady');
}

async function deleteTake(t) {
  if (!confirm(`Delete ${t.name} from the library? (easecam rm --local ${t.id}; the appliance keeps its own copy)`)) return;
  try {
    await api(`/api/takes/${t.id}`, { method: 'DELETE' });
    message(`Deleted ${t.name} from the library.`, true);
    libraryState.selected.delete(t.id);
    route();
  } catch (e) { message(`Could not delete ${t.name}: ${e.message}`); }
}

// ---- take view -----------------------------------------------------------------------------
const takeState = { frame: 0, take: null, frameToken: 0 };

function parameterPlot(take) {
  const c = take.curve, F = c.frames;
  const box = plotBox(560, 300, 0, F, -0.05, 1.05);
  axes(box, `frames of the move (at ${fmt(c.fps, 3)} fps; seconds in brackets)`, 'P',
    (x) => `${x} (${fmt(x / c.fps, 2)}s)`);
  const bezier = c.cubic_bezier;
  if (bezier) {
    box.svg.append(s('path', { class: 'curve-bezier', d: pathOf(bezier.samples.map((p, k) =>
      [box.sx((k / (bezier.samples.length - 1)) * F), box.sy(p)])) }));
  }
  const ease = c.named_eases[0];
  if (ease) {
    box.svg.append(s('path', { class: 'curve-ease', id: 'curve-ease', d: pathOf(ease.samples.map((p, k) =>
      [box.sx((k / (ease.samples.length - 1)) * F), box.sy(p)])) }));
  }
  box.svg.append(s('path', { class: 'curve-take', id: 'curve-parameter',
    d: pathOf(c.cumulative.map((p, k) => [box.sx(k), box.sy(p)])) }));
  // Each key with its Bezier handles, as a graph editor shows them (a span's handles at 1/3).
  const g = s('g', { id: 'fit-keys' });
  c.fit.keys.forEach((k, i) => {
    if (i > 0) {
      const hd = c.fit.handles[i - 1];
      g.append(s('line', { class: 'handle-line', x1: box.sx(k.frame), y1: box.sy(k.P), x2: box.sx(hd.in_frame), y2: box.sy(hd.in_value) }));
      g.append(s('circle', { class: 'handle-dot', cx: box.sx(hd.in_frame), cy: box.sy(hd.in_value), r: 2.5 }));
    }
    if (i + 1 < c.fit.keys.length) {
      const hd = c.fit.handles[i];
      g.append(s('line', { class: 'handle-line', x1: box.sx(k.frame), y1: box.sy(k.P), x2: box.sx(hd.out_frame), y2: box.sy(hd.out_value) }));
      g.append(s('circle', { class: 'handle-dot', cx: box.sx(hd.out_frame), cy: box.sy(hd.out_value), r: 2.5 }));
    }
    g.append(s('rect', { class: 'key', x: box.sx(k.frame) - 3.5, y: box.sy(k.P) - 3.5, width: 7, height: 7 }));
  });
  box.svg.append(g);
  const items = [['take', 'take P(k)'], ['key', `${c.fit.keys.length} fitted keys`], ['handle', 'handles']];
  if (ease) items.push(['ease', `nearest ease ${ease.name}${ease.blender ? ` (Blender ${ease.blender})` : ''}, max error ${fmt(ease.max_error, 3)}`]);
  if (bezier) items.push(['bezier', `${bezier.css}, max error ${fmt(bezier.max_error, 3)}`]);
  return h('div', { class: 'plot', id: 'plot-parameter' }, h('h2', { text: 'Parameter curve P over the move' }), box.svg, legend(items));
}

function speedPlot(take, onCut) {
  const v = take.speed.map((x) => (x === null ? null : x));
  const defined = v.filter((x) => x !== null);
  const top = Math.max(take.offset * 1.5, ...defined, 0.1) * 1.08;
  const n = take.frames;
  const box = plotBox(560, 260, 0, Math.max(n - 1, 1), 0, top);
  axes(box, `video frames (${fmt(take.fps, 3)} fps)`, 'px/frame');
  const seg = take.segment ? { ...take.segment } : null;
  const band = s('rect', { class: 'segment', id: 'segment-band' });
  const place = () => {
    if (!seg) return;
    band.setAttribute('x', box.sx(seg.ts));
    band.setAttribute('width', Math.max(box.sx(seg.te) - box.sx(seg.ts), 1));
    band.setAttribute('y', box.sy(top));
    band.setAttribute('height', box.sy(0) - box.sy(top));
    handles.ts.setAttribute('x', box.sx(seg.ts) - 4);
    handles.te.setAttribute('x', box.sx(seg.te) - 4);
    handles.ts.dataset.frame = seg.ts;
    handles.te.dataset.frame = seg.te;
  };
  const handles = {};
  if (seg) box.svg.append(band);
  // v(t) as a line, broken where the speed is undefined.
  let run = [];
  const runs = [];
  v.forEach((x, t) => { if (x === null) { if (run.length) runs.push(run); run = []; } else run.push([box.sx(t), box.sy(x)]); });
  if (run.length) runs.push(run);
  box.svg.append(s('path', { class: 'curve-speed', id: 'curve-speed', d: runs.map(pathOf).join('') }));
  box.svg.append(s('line', { class: 'offset-line', id: 'offset-line', x1: box.sx(0), x2: box.sx(box.x1), y1: box.sy(take.offset), y2: box.sy(take.offset) }));
  const cursor = s('line', { class: 'cursor', id: 'frame-cursor', y1: box.sy(0), y2: box.sy(top) });
  box.svg.append(cursor);
  const moveCursor = (t) => { cursor.setAttribute('x1', box.sx(t)); cursor.setAttribute('x2', box.sx(t)); };
  moveCursor(takeState.frame);
  if (seg) {
    for (const end of ['ts', 'te']) {
      handles[end] = s('rect', { class: 'seg-handle', id: `segment-${end}`, 'data-end': end, y: box.sy(top), width: 8,
        height: box.sy(0) - box.sy(top) });
      box.svg.append(handles[end]);
    }
    place();
    let dragging = null;
    // One set of window listeners per drawn plot: the last view's go with it.
    if (takeState.dragAbort) takeState.dragAbort.abort();
    takeState.dragAbort = new AbortController();
    const signal = takeState.dragAbort.signal;
    const frameAt = (evt) => {
      const r = box.svg.getBoundingClientRect();
      const px = ((evt.clientX - r.left) / r.width) * box.width;
      return Math.round(Math.min(Math.max(box.fx(px), 0), n));
    };
    for (const end of ['ts', 'te']) {
      handles[end].addEventListener('mousedown', (evt) => { dragging = end; evt.preventDefault(); });
    }
    window.addEventListener('mousemove', (evt) => {
      if (!dragging) return;
      const f = frameAt(evt);
      if (dragging === 'ts') seg.ts = Math.min(f, seg.te - 2); else seg.te = Math.max(f, seg.ts + 2);
      place();
    }, { signal });
    window.addEventListener('mouseup', () => {
      if (!dragging) return;
      dragging = null;
      if (seg.ts !== take.segment.ts || seg.te !== take.segment.te) onCut(seg.ts, seg.te);
    }, { signal });
  }
  box.svg.addEventListener('mousemove', (evt) => {
    if (evt.buttons) return;
    const r = box.svg.getBoundingClientRect();
    const t = Math.round(box.fx(((evt.clientX - r.left) / r.width) * box.width));
    if (t >= 0 && t < n) setFrame(t);
  });
  takeState.moveCursor = moveCursor;
  const items = [['speed', 'v(t)'], ['offset', `rest offset ${fmt(take.offset, 3)} px/frame`],
    ['take', seg ? `segment ${seg.ts}..${seg.te} (drag its ends to re-cut)` : 'no segment']];
  return h('div', { class: 'plot', id: 'plot-speed' }, h('h2', { text: 'Speed v(t)' }), box.svg, legend(items));
}

function timingPlot(take) {
  const p = take.curve.p;
  const box = plotBox(560, 220, 0.5, p.length + 0.5, 0, Math.max(...p) * 1.1);
  axes(box, 'i (frame of the move)', 'p(i)');
  const w = Math.max(box.sx(1.5) - box.sx(0.5) - 1, 1);
  const g = s('g', { id: 'timing-bars' });
  p.forEach((x, i) => g.append(s('rect', { class: 'bar', x: box.sx(i + 0.5) + 0.5, y: box.sy(x), width: w, height: box.sy(0) - box.sy(x) })));
  box.svg.append(g);
  const f = take.curve.figures;
  return h('div', { class: 'plot', id: 'plot-timing' }, h('h2', { text: 'Timing p(i)' }), box.svg,
    legend([['take', `${f.shape}, peak p(${f.peak_frame}) = ${fmt(f.peak, 4)}, mass centre ${fmt(f.centroid)}, half done at ${fmt(f.half_time)}`]]));
}

function scrubber(take) {
  const canvas = h('canvas', { id: 'frame-canvas', width: take.width || 1, height: take.height || 1 });
  const range = h('input', { type: 'range', id: 'frame-range', min: 0, max: Math.max(take.frames - 1, 0), value: takeState.frame,
    oninput: (e) => setFrame(Number(e.target.value)) });
  const label = h('span', { id: 'frame-label', class: 'note' });
  takeState.canvas = canvas; takeState.range = range; takeState.label = label;
  return h('div', { class: 'plot scrubber', id: 'plot-frame' },
    h('h2', { text: take.has_frames ? 'Frame under the cursor, with the marker and the speed window' : 'Frames (not pulled: easecam pull --frames)' }),
    canvas, range, label);
}

async function setFrame(t) {
  const take = takeState.take;
  if (!take) return;
  takeState.frame = t;
  if (takeState.range) takeState.range.value = t;
  if (takeState.moveCursor) takeState.moveCursor(t);
  const speed = take.speed[t];
  const inSeg = take.segment && t >= take.segment.ts && t <= take.segment.te;
  takeState.label.textContent = `frame ${t} (${fmt(t / take.fps, 3)} s), speed ${speed === null ? '–' : fmt(speed, 3)} px/frame${inSeg ? ', in the segment' : ''}`;
  if (!take.has_frames) return drawFrame(null, take, t);
  const token = ++takeState.frameToken;
  try {
    const res = await api(`/api/takes/${take.id}/frames/${t}`);
    const w = Number(res.headers.get('X-Width')), hgt = Number(res.headers.get('X-Height'));
    const bytes = new Uint8Array(await res.arrayBuffer());
    if (token !== takeState.frameToken) return;  // a later frame was asked for meanwhile
    drawFrame({ w, h: hgt, bytes }, take, t);
  } catch (e) { message(`Frame ${t}: ${e.message}`); }
}

function drawFrame(frame, take, t) {
  const canvas = takeState.canvas, ctx = canvas.getContext('2d');
  if (frame) {
    canvas.width = frame.w; canvas.height = frame.h;
    const img = ctx.createImageData(frame.w, frame.h);
    for (let i = 0; i < frame.w * frame.h; ++i) {
      const y = frame.bytes[i];
      img.data[4 * i] = y; img.data[4 * i + 1] = y; img.data[4 * i + 2] = y; img.data[4 * i + 3] = 255;
    }
    ctx.putImageData(img, 0, 0);
  } else {
    ctx.fillStyle = '#000'; ctx.fillRect(0, 0, canvas.width, canvas.height);
  }
  const m = take.marker && take.marker[t];
  if (m) {
    const win = take.window || { w: 0, h: 0 };
    ctx.strokeStyle = '#59c2ff'; ctx.lineWidth = Math.max(1, canvas.width / 320);
    ctx.strokeRect(m[0] - win.w / 2, m[1] - win.h / 2, win.w, win.h);
    ctx.strokeStyle = '#f2b84b';
    ctx.beginPath();
    ctx.moveTo(m[0] - 4, m[1]); ctx.lineTo(m[0] + 4, m[1]); ctx.moveTo(m[0], m[1] - 4); ctx.lineTo(m[0], m[1] + 4);
    ctx.stroke();
  }
  mark('frameDrawn');
}

async function exportForm(take) {
  const formats = await getJson('/api/formats');
  const select = h('select', { name: 'format', id: 'export-format' },
    formats.map((f) => h('option', { value: f.name, text: `${f.name} (${f.extension}) ${f.description}` })));
  const field = (name, label, value, attrs = {}) => h('label', {}, label, h('input', { name, value, ...attrs }));
  const keys = h('select', { name: 'keys' }, ['baked', 'fit', 'eased'].map((k) => h('option', { value: k, text: k })));
  const status = h('span', { class: 'note', id: 'export-status' });
  const form = h('form', { class: 'export', id: 'export-form' },
    h('label', {}, 'Format', select),
    field('from', 'From (XS; a list per channel: 0,0,0)', '0'),
    field('to', 'To (XE)', '1'),
    field('frames', 'Frames (empty: the move\'s own)', ''),
    field('fps', 'Scene fps (empty: the take\'s)', ''),
    field('start', 'Start frame (empty: the format\'s default)', ''),
    h('label', {}, 'Keys', keys),
    field('tolerance', 'Tolerance (fit, eased)', '0.001'),
    field('axis', 'Axis (x, y, z or x,z)', ''),
    field('channel', 'Channel', 'location'),
    field('node', 'Node name', 'easecam_mover'),
    h('button', { type: 'submit', id: 'export-download', text: 'Download' }), status);
  form.addEventListener('submit', async (evt) => {
    evt.preventDefault();
    const data = new FormData(form);
    const body = {};
    for (const [k, v] of data.entries()) {
      if (v === '') continue;
      body[k] = ['frames', 'start'].includes(k) ? Number(v) : k === 'tolerance' ? Number(v) : v;
    }
    try {
      const res = await sendJson(`/api/takes/${take.id}/export`, body);
      const blob = await res.blob();
      const name = (res.headers.get('Content-Disposition') || '').match(/filename="([^"]+)"/);
      const a = h('a', { href: URL.createObjectURL(blob), download: name ? name[1] : 'export' });
      document.body.append(a);
      a.click();
      a.remove();
      const warnings = JSON.parse(res.headers.get('X-Easecam-Warnings') || '[]');
      status.textContent = `${name ? name[1] : 'file'}: ${blob.size} bytes${warnings.length ? ` — ${warnings.join(' ')}` : ''}`;
      mark('exported');
    } catch (e) { status.textContent = ''; message(`Export: ${e.message}`); }
  });
  return h('div', { class: 'plot', id: 'plot-export' }, h('h2', { text: 'Export (easecam export, the same options)' }), form);
}

async function showTake(view, id) {
  const take = await getJson(`/api/takes/${encodeURIComponent(id)}`);
  takeState.take = take;
  if (takeState.frame >= take.frames) takeState.frame = 0;
  if (takeState.frame === 0 && take.segment) takeState.frame = take.segment.ts;
  const recut = async (ts, te) => {
    try {
      await sendJson(`/api/takes/${take.id}/cut`, { ts, te });
      message(`Re-cut ${take.name} to frames ${ts}..${te} (easecam cut ${take.id} --ts ${ts} --te ${te}).`, true);
      await showTake(view, id);
      mark('cutDone');
    } catch (e) { message(`Re-cut: ${e.message}`); await showTake(view, id); }
  };
  const plots = h('div', { class: 'plots' });
  const summary = h('p', { class: 'summary', text:
    `${take.time} · ${take.frames} frames at ${fmt(take.fps, 3)} fps (${fmt(take.duration_s)} s) · ${take.width}x${take.height}` +
    ` · peak ${fmt(take.peak_speed)} px/frame · ${take.gestures.length} gesture(s)${take.rejected ? ' · rejected' : ''}` });
  if (take.curve) plots.append(parameterPlot(take));
  else plots.append(h('div', { class: 'plot note bad', text: take.curve_error || 'no timing curve' }));
  plots.append(speedPlot(take, recut));
  if (take.curve) plots.append(timingPlot(take));
  plots.append(scrubber(take));
  if (take.curve) plots.append(await exportForm(take));
  view.replaceChildren(h('h2', { text: take.name }), summary, plots);
  await setFrame(takeState.frame);
  mark('takeReady');
}

// ---- compare -------------------------------------------------------------------------------
async function showCompare(view, ids) {
  if (!ids) {
    view.replaceChildren(h('p', { class: 'note', text: 'Tick two to four takes in the library, then "Compare selected".' }));
    return;
  }
  const data = await getJson(`/api/compare?ids=${encodeURIComponent(ids)}`);
  const box = plotBox(640, 360, 0, 1, -0.05, 1.05);
  axes(box, 'normalised time u', 'P');
  data.curves.forEach((c, i) => {
    const F = c.cumulative.length - 1;
    box.svg.append(s('path', { class: 'curve-take compare-curve', stroke: COLOURS[i % COLOURS.length],
      d: pathOf(c.cumulative.map((p, k) => [box.sx(k / F), box.sy(p)])) }));
  });
  const names = Object.fromEntries(data.curves.map((c) => [c.id, c.name]));
  const legendRow = h('div', { class: 'legend' }, data.curves.map((c, i) => {
    const span = h('span', { text: `${c.name} (${c.frames} frames at ${fmt(c.fps, 3)} fps)` });
    span.style.color = COLOURS[i % COLOURS.length];
    return span;
  }));
  const table = h('table', { id: 'compare-r' }, h('thead', {}, h('tr', {}, h('th', { text: 'A' }), h('th', { text: 'reference B' }),
    h('th', { class: 'num', text: 'r' }), h('th', { text: 'alignment' }))),
    h('tbody', {}, data.pairs.map((p) => h('tr', {}, h('td', { text: names[p.a] }), h('td', { text: names[p.b] }),
      h('td', { class: 'num', text: p.r === null ? '–' : fmt(p.r, 4) }), h('td', { class: 'note', text: p.error || `${p.alignment} (${p.why})` })))));
  view.replaceChildren(h('h2', { text: 'Compare' }),
    h('div', { class: 'plot' }, h('h2', { text: 'Timing curves P on one normalised time axis' }), box.svg, legendRow),
    h('p', { class: 'note', text: "r as easecam compare A B gives it; the paper's scale: 0.80 rejected, 0.92 accepted, mean of first-time users 0.90." }),
    table);
  mark('compareReady');
}

// ---- live ----------------------------------------------------------------------------------
const liveState = { timer: null, seq: 0, history: [], picture: null, pictureSeq: null };

// The newest live picture (LIVE_PICTURE, a box-filtered thumbnail) as an off-screen canvas.
async function fetchLivePicture(info) {
  if (!info || info.seq === liveState.pictureSeq) return;
  liveState.pictureSeq = info.seq;
  const res = await api('/api/live/picture');
  const w = Number(res.headers.get('X-Width')), hgt = Number(res.headers.get('X-Height'));
  const bytes = new Uint8Array(await res.arrayBuffer());
  if (!(w > 0 && hgt > 0) || bytes.length !== w * hgt) return;
  const off = document.createElement('canvas');
  off.width = w; off.height = hgt;
  const ctx = off.getContext('2d'), img = ctx.createImageData(w, hgt);
  for (let i = 0; i < w * hgt; ++i) {
    img.data[4 * i] = img.data[4 * i + 1] = img.data[4 * i + 2] = bytes[i]; img.data[4 * i + 3] = 255;
  }
  ctx.putImageData(img, 0, 0);
  liveState.picture = { canvas: off, w, h: hgt, take: info.take, frame: info.frame };
}

async function showLive(view) {
  const stateText = h('p', { id: 'live-state', class: 'note', text: 'Not connected.' });
  const meter = h('div', { class: 'meter' }, h('div', { id: 'live-meter' }));
  const speed = h('p', { id: 'live-speed', text: '–' });
  const canvas = h('canvas', { id: 'live-canvas', width: 320, height: 240 });
  const history = h('div', { id: 'live-history' });
  const button = h('button', { id: 'live-toggle', text: 'Connect to the appliance' });
  let on = false;
  button.addEventListener('click', async () => {
    try {
      const st = await (await sendJson('/api/live', { on: !on })).json();
      on = !on;
      liveState.picture = null; liveState.pictureSeq = null;  // a new session counts pictures from 0
      button.textContent = on ? 'Disconnect' : 'Connect to the appliance';
      update(st);
    } catch (e) { message(`Live: ${e.message}`); }
  });
  const update = async (st) => {
    if (st.state === 'on' && st.picture) {
      try { await fetchLivePicture(st.picture); } catch (e) { message(`Live picture: ${e.message}`); }
    }
    stateText.textContent = st.state === 'on' ? `Connected to ${st.port}${st.missed ? ` (${st.missed} updates lost)` : ''}` :
      st.state === 'error' ? `Not connected: ${st.error}` : st.state === 'connecting' ? 'Connecting…' : 'Not connected.';
    for (const e of st.events) { liveState.history.push(e); liveState.seq = e.seq + 1; }
    liveState.history = liveState.history.slice(-120);
    const last = liveState.history[liveState.history.length - 1];
    if (!last) return;
    speed.textContent = `${last.state} ${last.take ? `take ${last.take}` : ''} frame ${last.frame} · ` +
      `${last.speed === null ? '–' : fmt(last.speed, 2)} px/frame${last.reliable === null ? '' : ` · ${fmt(last.reliable * 100, 0)}% reliable`}`;
    document.getElementById('live-meter').style.width = `${Math.min(100, ((last.speed || 0) / 8) * 100)}%`;
    const size = st.frame_size || { width: 320, height: 240 };
    canvas.width = size.width; canvas.height = size.height;
    const ctx = canvas.getContext('2d');
    ctx.fillStyle = '#000'; ctx.fillRect(0, 0, canvas.width, canvas.height);
    const pic = liveState.picture;
    if (pic) {  // each picture pixel is a k x k block of the camera's frame
      const k = Math.max(1, Math.min(Math.floor(canvas.width / pic.w), Math.floor(canvas.height / pic.h)));
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(pic.canvas, 0, 0, pic.w * k, pic.h * k);
      mark('livePictureDrawn');
    }
    if (last.marker) {
      ctx.strokeStyle = '#f2b84b'; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(last.marker.x, last.marker.y, 6, 0, 2 * Math.PI); ctx.stroke();
    }
    history.replaceChildren(sparkSvg(liveState.history.map((e) => e.speed || 0), 480, 60));
    mark('liveUpdated');
  };
  const poll = async () => {
    try { update(await getJson(`/api/live?since=${liveState.seq}`)); } catch (e) { stateText.textContent = e.message; }
  };
  clearInterval(liveState.timer);
  liveState.timer = setInterval(poll, 250);
  view.replaceChildren(h('h2', { text: 'Live' }),
    h('p', { class: 'note', text: 'The camera\'s frames at about 4 a second (small thumbnails), the speed meter and the marker while a take records (LIVE and LIVE_PICTURE notifications; the port is held only while connected, so easecam pull can use it otherwise). An appliance of protocol version 2 or older sends no pictures.' }),
    button, stateText, h('div', { class: 'live-grid' }, h('div', {}, canvas), h('div', {}, speed, meter, history)));
  await poll();
}

// ---- routing -------------------------------------------------------------------------------
async function route() {
  const view = document.getElementById('view');
  const [, page, arg] = (location.hash || '#/library').split('/');
  if (page !== 'live') clearInterval(liveState.timer);
  for (const a of document.querySelectorAll('nav a')) a.classList.toggle('active', a.id === `nav-${page || 'library'}`);
  try {
    if (page === 'take' && arg) await showTake(view, arg);
    else if (page === 'compare') await showCompare(view, arg);
    else if (page === 'live') await showLive(view);
    else await showLibrary(view);
  } catch (e) {
    message(e.message);
    view.replaceChildren(h('p', { class: 'note bad', text: e.message }));
  }
}
window.addEventListener('hashchange', () => { message(''); route(); });
window.addEventListener('DOMContentLoaded', route);
