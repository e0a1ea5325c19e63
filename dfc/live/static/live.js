// dfc live: the page. Frames arrive on a websocket (binary, see dfc/live/frames.py); each is drawn on
// the next animation frame and then acknowledged, which lets the server send the next one.
(function () {
  'use strict';
  const $ = (id) => document.getElementById(id);
  const U = '#1f77b4', F = '#e67e22';
  const VIRIDIS = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779', '#6ece58', '#b5de2b', '#fde725'];
  const LUT = colourTable(VIRIDIS);
  const LUT32 = new Uint32Array(LUT.buffer), LEVELS = new Uint32Array(256);
  const TRACE_MS = 20000;
  const live = window.dfcLive = { frames: 0, step: 0, state: '', last: {}, info: null, module: null, channel: {}, events: 0, fetchingEvents: false, resets: 0 };
  let socket = null, pending = null, drawing = false, panels = {}, info = null, drawn = [], watcher = null;
  // a curve's canvas has as many pixels as it shows (scaling a larger one down costs the browser each frame)
  const sizer = new ResizeObserver((entries) => entries.forEach((entry) => {
    const p = panels[entry.target.parentElement.dataset.element];
    if (!p || !entry.contentRect.width) { return; }
    p.dpr = window.devicePixelRatio || 1;
    p.w = entry.contentRect.width; p.h = entry.contentRect.height;
    p.canvas.width = Math.round(p.w * p.dpr); p.canvas.height = Math.round(p.h * p.dpr);
    if (live.last[p.info.id]) { paint(p, live.last[p.info.id], live.t); }
  }));

  function colourTable(stops) {
    const rgb = stops.map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16)));
    const table = new Uint8ClampedArray(256 * 4);
    for (let i = 0; i < 256; i++) {
      const x = i / 255 * (rgb.length - 1), k = Math.min(Math.floor(x), rgb.length - 2), w = x - k;
      for (let c = 0; c < 3; c++) { table[4 * i + c] = rgb[k][c] * (1 - w) + rgb[k + 1][c] * w; }
      table[4 * i + 3] = 255;
    }
    return table;
  }

  // ---------------------------------------------------------------- layout: modules, panels, parameters
  function start(data) {
    info = live.info = data;
    document.title = 'dfc live · ' + data.name;
    $('name').textContent = data.name;
    $('file').textContent = data.file + (data.world ? ' · world ' + data.world : '');
    $('speed').value = data.speed === null ? 'max' : String(data.speed);
    if (!$('speed').value) { const o = new Option(data.speed + '×', String(data.speed)); $('speed').add(o); $('speed').value = String(data.speed); }
    const nav = $('modules');
    const choices = [['', 'top level']].concat(data.modules.map((m) => [m.path, m.path])).concat([['*', 'all']]);
    choices.forEach(([path, label]) => {
      if (path === '' && !data.elements.some((e) => e.module === '')) { return; }
      const b = document.createElement('button');
      b.type = 'button'; b.textContent = label; b.dataset.module = path;
      b.title = (data.modules.find((m) => m.path === path) || {}).description || '';
      b.addEventListener('click', () => choose(path));
      nav.appendChild(b);
    });
    if (data.world) { $('world-box').hidden = false; $('world-name').textContent = data.world; }
    const first = nav.querySelector('button');
    choose(first ? first.dataset.module : '*');
  }

  function inModule(module, path) {
    return path === '*' || module === path || module.startsWith(path + '.');
  }

  function choose(path) {
    live.module = path;
    document.querySelectorAll('nav#modules button').forEach((b) => b.classList.toggle('active', b.dataset.module === path));
    const plots = $('plots');
    plots.innerHTML = '';
    panels = {};
    if (watcher) { watcher.disconnect(); }
    watcher = new IntersectionObserver((entries) => entries.forEach((entry) => {
      const p = panels[entry.target.dataset.element];
      if (!p) { return; }
      const was = p.visible;
      p.visible = entry.isIntersecting;
      if (p.visible && live.last[p.info.id]) { paint(p, live.last[p.info.id], live.t); }
      if (p.visible !== was && p.info.shape.length === 2) { resubscribe(); }
    }), { rootMargin: '200px' });
    info.elements.filter((e) => path === '' ? e.module === '' : inModule(e.module, path)).forEach((e) => {
      panels[e.id] = makePanel(e);
      plots.appendChild(panels[e.id].root);
      watcher.observe(panels[e.id].root);
    });
    showParameters(path);
    showDiagram(path);
    subscribe();
  }

  function makePanel(e) {
    const root = document.createElement('div');
    root.className = 'panel'; root.id = 'panel-' + e.id; root.dataset.element = e.id;
    const h = document.createElement('h3');
    h.innerHTML = '<span></span><small></small><span class="value"></span>';
    h.children[0].textContent = e.module ? e.id.slice(e.module.length + 1) : e.id;
    h.children[1].textContent = e.what;
    h.title = e.id + (e.description ? ' — ' + e.description : '') + ' (click: show in the diagram)';
    h.addEventListener('click', () => select(e.id, false));
    root.appendChild(h);
    const panel = { root: root, info: e, value: h.children[2], lo: null, hi: null, trace: [], visible: false };
    if (e.shape.length === 2) {
      if (!live.channel[e.id]) { live.channel[e.id] = 'u'; }
      if (e.channels.length > 1) {
        const b = document.createElement('button');
        b.type = 'button'; b.className = 'channel'; b.title = 'show u or f(u)';
        b.textContent = live.channel[e.id] === 'u' ? 'u' : 'f(u)';
        b.addEventListener('click', (ev) => { ev.stopPropagation(); live.channel[e.id] = live.channel[e.id] === 'u' ? 'f' : 'u'; b.textContent = live.channel[e.id] === 'u' ? 'u' : 'f(u)'; panel.lo = panel.hi = null; subscribe(); });
        h.insertBefore(b, h.children[2]);
      }
      const box = document.createElement('div'); box.className = 'mapbox';
      panel.canvas = document.createElement('canvas'); panel.canvas.className = 'map';
      panel.canvas.width = e.shape[1] > 128 ? Math.ceil(e.shape[1] / Math.ceil(e.shape[1] / 128)) : e.shape[1];
      panel.canvas.height = e.shape[0] > 128 ? Math.ceil(e.shape[0] / Math.ceil(e.shape[0] / 128)) : e.shape[0];
      panel.canvas.style.aspectRatio = panel.canvas.width + ' / ' + panel.canvas.height;
      const bar = document.createElement('div'); bar.className = 'bar';
      bar.innerHTML = '<span></span><canvas width="1" height="256"></canvas><span></span>';
      const g = bar.children[1].getContext('2d'), img = g.createImageData(1, 256);
      for (let i = 0; i < 256; i++) { img.data.set(LUT.subarray(4 * (255 - i), 4 * (255 - i) + 4), 4 * i); }
      g.putImageData(img, 0, 0);
      panel.barHi = bar.children[0]; panel.barLo = bar.children[2];
      box.appendChild(panel.canvas); box.appendChild(bar);
      root.appendChild(box);
    } else {
      panel.canvas = document.createElement('canvas');
      panel.canvas.className = 'curve';
      panel.w = 320; panel.h = 190; panel.canvas.width = panel.w; panel.canvas.height = panel.h;
      root.appendChild(panel.canvas);
      sizer.observe(panel.canvas);
      const legend = document.createElement('div'); legend.className = 'legend';
      legend.innerHTML = (e.shape.length ? '' : 'last 20 s · ') + '<i style="background:' + U + '"></i>u' + (e.channels.length > 1 ? '<i style="background:' + F + '"></i>f(u)' : '');
      root.appendChild(legend);
    }
    return panel;
  }

  function wanted() {
    const out = [];
    Object.values(panels).forEach((p) => {
      const e = p.info;
      if (e.shape.length === 2) {
        if (p.visible) { out.push([e.id, live.channel[e.id] || 'u']); }  // a heatmap out of view is not sent
      } else { e.channels.forEach((c) => out.push([e.id, c])); }
    });
    return out;
  }

  function subscribe() { send({ cmd: 'subscribe', wanted: wanted() }); }

  let resubscribing = false;
  function resubscribe() {  // once per animation frame, however many panels came into or out of view
    if (resubscribing) { return; }
    resubscribing = true;
    requestAnimationFrame(() => { resubscribing = false; subscribe(); });
  }

  function send(message) {
    if (socket && socket.readyState === WebSocket.OPEN) { socket.send(JSON.stringify(message)); }
  }

  // ---------------------------------------------------------------- parameters
  function showParameters(path) {
    const box = $('params');
    box.innerHTML = '';
    $('params-scope').textContent = path === '*' ? 'all modules' : path === '' ? 'top level' : path;
    let group = null;
    info.parameters.filter((p) => path === '' ? p.module === '' : inModule(p.module, path)).forEach((p) => {
      const owner = p.key.indexOf('.') >= 0 ? p.key.slice(0, p.key.lastIndexOf('.')) : '';
      const heading = owner === p.module ? (p.module || 'architecture') + ' (declared)' : owner;
      if (heading !== group) { group = heading; const h = document.createElement('h4'); h.textContent = heading; box.appendChild(h); }
      box.appendChild(parameterRow(p));
    });
    if (!box.children.length) { box.textContent = 'no parameters here'; }
    markChanged(info.changed);
  }

  function parameterRow(p) {
    const row = document.createElement('div');
    row.className = 'param'; row.dataset.key = p.key;
    const label = document.createElement('label');
    label.textContent = p.key.slice(p.key.lastIndexOf('.') + 1) + ' ';
    label.title = p.key;
    const unit = document.createElement('small'); unit.textContent = p.unit; label.appendChild(unit);
    const range = document.createElement('input');
    range.type = 'range'; range.min = p.min; range.max = p.max; range.step = p.step;
    const box = document.createElement('input');
    box.type = 'number'; box.step = p.step;
    const value = (info.changed[p.key] !== undefined) ? info.changed[p.key] : p.value;
    range.value = value; box.value = value;
    range.addEventListener('input', () => { box.value = range.value; });
    range.addEventListener('change', () => apply(row, p.key, range.value));
    box.addEventListener('change', () => {
      if (+box.value < +range.min) { range.min = box.value; }
      if (+box.value > +range.max) { range.max = box.value; }
      range.value = box.value;
      apply(row, p.key, box.value);
    });
    row.appendChild(label); row.appendChild(range); row.appendChild(box);
    return row;
  }

  function apply(row, key, value) {
    if (value === '' || !isFinite(+value)) { return; }
    row.classList.add('pending');
    send({ cmd: 'set', key: key, value: +value });
  }

  function markChanged(changed) {
    info.changed = changed;
    document.querySelectorAll('.param').forEach((row) => {
      const key = row.dataset.key, p = info.parameters.find((q) => q.key === key);
      const value = changed[key] !== undefined ? changed[key] : p.value;
      row.classList.toggle('changed', changed[key] !== undefined);
      const inputs = row.querySelectorAll('input');
      if (document.activeElement !== inputs[1]) { inputs[0].value = value; inputs[1].value = value; }
    });
  }

  // ---------------------------------------------------------------- diagram
  function showDiagram(path) {
    const box = $('diagram'), module = path === '*' ? '' : path;
    $('diagram-name').textContent = module ? 'module ' + module : 'overview';
    box.textContent = 'drawing…';
    delete box.dataset.module;
    fetch('/api/diagram?module=' + encodeURIComponent(module)).then((r) => r.text().then((t) => [r.ok, t])).then(([ok, text]) => {
      if (live.module !== path) { return; }
      if (!ok) { box.textContent = text; return; }
      box.innerHTML = text;
      box.dataset.module = module;
      box.querySelectorAll('g.node.element').forEach((g) => g.addEventListener('click', (ev) => { ev.preventDefault(); select(g.id.slice(3), true); }));
      box.querySelectorAll('g[id^="mod-"]').forEach((g) => g.addEventListener('click', (ev) => {
        const target = g.id.slice(4);
        if (target !== live.module && info.modules.some((m) => m.path === target)) { ev.preventDefault(); ev.stopPropagation(); choose(target); }
      }));
    });
  }

  function select(id, scroll) {
    document.querySelectorAll('#diagram .selected').forEach((n) => n.classList.remove('selected'));
    document.querySelectorAll('.panel.highlight').forEach((n) => n.classList.remove('highlight'));
    const node = document.getElementById('el-' + id);
    if (node) { node.classList.add('selected'); }
    const panel = panels[id];
    if (panel) {
      panel.root.classList.add('highlight');
      if (scroll) { panel.root.scrollIntoView({ block: 'center' }); }
    } else {
      const e = info.elements.find((x) => x.id === id);
      if (e && scroll) { const m = e.module; choose(m === '' ? (document.querySelector('nav#modules button[data-module=""]') ? '' : '*') : m); select(id, true); return; }
      if (!e) { notice(id + ' is not drawn (only fields, memory traces, boosts and top-level inputs are)', false); }
    }
  }

  // ---------------------------------------------------------------- frames
  function decode(buffer) {
    const length = new DataView(buffer).getUint32(0, true);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, length)));
    const base = 4 + length, arrays = {};
    header.arrays.forEach((a) => {
      const n = a.shape.reduce((x, y) => x * y, 1);
      const data = a.dtype === 'f4' ? new Float32Array(buffer, base + a.offset, n) : new Uint8Array(buffer, base + a.offset, n);
      (arrays[a.id] = arrays[a.id] || {})[a.ch] = { data: data, lo: a.lo, hi: a.hi, shape: a.shape };
    });
    Object.entries(header.scalars).forEach(([id, values]) => {
      Object.entries(values).forEach(([ch, v]) => { (arrays[id] = arrays[id] || {})[ch] = { value: v }; });
    });
    return [header, arrays];
  }

  function draw() {
    drawing = false;
    if (!pending) { return; }
    const began = performance.now();
    const [header, arrays] = decode(pending);
    pending = null;
    status(header);
    live.t = header.t_ms;
    Object.entries(arrays).forEach(([id, channels]) => {
      const p = panels[id];
      live.last[id] = channels;
      if (!p) { return; }
      if (!p.info.shape.length) { record(p, channels, header.t_ms); }
      if (p.visible) { paint(p, channels, header.t_ms); }  // a panel out of sight is drawn when it comes into view
    });
    live.frames += 1;
    live.drawMs = (live.drawMs || 0) + performance.now() - began;
    drawn.push(performance.now());
    while (drawn.length && drawn[0] < performance.now() - 2000) { drawn.shift(); }
    send({ cmd: 'ack' });
  }

  function paint(p, channels, t) {
    if (p.info.shape.length === 2) { drawMap(p, channels); } else if (p.info.shape.length === 1) { drawCurve(p, channels); } else { drawTrace(p, t); }
  }

  function sticky(p, lo, hi, span) {
    if (p.lo === null) { p.lo = lo; p.hi = hi; }
    p.lo = lo < p.lo ? lo : p.lo + (lo - p.lo) * 0.03;
    p.hi = hi > p.hi ? hi : p.hi + (hi - p.hi) * 0.03;
    if (p.hi - p.lo < span) { p.hi = p.lo + span; }  // a flat field sits at the bottom of its range
  }

  function drawMap(p, channels) {
    const ch = channels[live.channel[p.info.id] || 'u'];
    if (!ch || !ch.data) { return; }
    const [rows, cols] = ch.shape, g = p.canvas.getContext('2d');
    if (p.canvas.width !== cols || p.canvas.height !== rows) { p.canvas.width = cols; p.canvas.height = rows; p.canvas.style.aspectRatio = cols + ' / ' + rows; }
    const lo = ch.lo === null ? 0 : ch.lo, hi = ch.hi === null ? lo : ch.hi;
    sticky(p, lo, hi, live.channel[p.info.id] === 'f' ? 1 : 0.5);
    const img = p.image && p.image.width === cols && p.image.height === rows ? p.image : (p.image = g.createImageData(cols, rows));
    // a uint8 level q stands for lo + q (hi - lo) / 255: its colour on the page's range, once per level
    const a = (hi - lo) / 255 / (p.hi - p.lo), b = (lo - p.lo) / (p.hi - p.lo), levels = LEVELS;
    for (let q = 0; q < 256; q++) { let k = Math.round((q * a + b) * 255); k = k < 0 ? 0 : k > 255 ? 255 : k; levels[q] = LUT32[k]; }
    const out = p.pixels && p.pixels.buffer === img.data.buffer ? p.pixels : (p.pixels = new Uint32Array(img.data.buffer)), q = ch.data;
    for (let i = 0; i < q.length; i++) { out[i] = levels[q[i]]; }
    g.putImageData(img, 0, 0);
    setText(p.barHi, p.hi.toFixed(2)); setText(p.barLo, p.lo.toFixed(2));
    setText(p.value, 'max ' + hi.toFixed(2));
  }

  function axes(g, p, w, h) {
    g.setTransform(p.dpr || 1, 0, 0, p.dpr || 1, 0, 0);
    g.clearRect(0, 0, w, h);
    g.font = '11px Helvetica, Arial, sans-serif'; g.fillStyle = '#6b7280'; g.strokeStyle = '#e5e7eb'; g.lineWidth = 1;
    const y = (v) => h - 4 - (v - p.lo) / (p.hi - p.lo) * (h - 8);
    [p.lo, 0, p.hi].forEach((v, i) => {
      if (i === 1 && (v <= p.lo || v >= p.hi)) { return; }
      g.beginPath(); g.moveTo(30, y(v)); g.lineTo(w, y(v)); g.stroke();
      g.fillText(v.toFixed(i === 1 ? 0 : 1), 1, Math.min(Math.max(y(v) + 4, 11), h - 1));
    });
    return y;
  }

  function line(g, values, x, y, colour) {
    g.strokeStyle = colour; g.lineWidth = 1.5; g.beginPath();
    for (let i = 0; i < values.length; i++) { if (i) { g.lineTo(x(i), y(values[i])); } else { g.moveTo(x(i), y(values[i])); } }
    g.stroke();
  }

  function drawCurve(p, channels) {
    const u = channels.u && channels.u.data, f = channels.f && channels.f.data;
    if (!u) { return; }
    let lo = Infinity, hi = -Infinity;
    u.forEach((v) => { if (v < lo) { lo = v; } if (v > hi) { hi = v; } });
    sticky(p, Math.min(lo, f ? 0 : lo), Math.max(hi, f ? 1 : hi), 1);
    const g = p.canvas.getContext('2d'), w = p.w, h = p.h;
    const y = axes(g, p, w, h), x = (i) => 32 + i / Math.max(u.length - 1, 1) * (w - 34);
    if (f) { line(g, f, x, y, F); }
    line(g, u, x, y, U);
    setText(p.value, 'max u ' + hi.toFixed(2));
  }

  function record(p, channels, t) {
    const u = channels.u ? channels.u.value : null, f = channels.f ? channels.f.value : null;
    if (u === null || u === undefined) { return; }
    if (p.trace.length && t < p.trace[p.trace.length - 1][0]) { p.trace = []; }
    p.trace.push([t, u, f === undefined ? null : f]);
    while (p.trace.length && p.trace[0][0] < t - TRACE_MS) { p.trace.shift(); }
  }

  function drawTrace(p, t) {
    if (!p.trace.length) { return; }
    const [, u, f] = p.trace[p.trace.length - 1];
    let lo = Infinity, hi = -Infinity;
    p.trace.forEach((s) => { lo = Math.min(lo, s[1], s[2] === null ? s[1] : 0); hi = Math.max(hi, s[1], s[2] === null ? s[1] : 1); });
    sticky(p, lo, hi, 1);
    const g = p.canvas.getContext('2d'), w = p.w, h = p.h;
    const y = axes(g, p, w, h), t0 = t - TRACE_MS, x = (i) => 32 + (p.trace[i][0] - t0) / TRACE_MS * (w - 34);
    if (f !== null) { line(g, p.trace.map((s) => s[2]), x, y, F); }
    line(g, p.trace.map((s) => s[1]), x, y, U);
    setText(p.value, 'u ' + u.toFixed(2) + (f !== null ? ' · f ' + f.toFixed(2) : ''));
  }

  function setText(el, text) { if (el.textContent !== text) { el.textContent = text; } }

  const shown = {};
  function put(id, text, cls) {  // only what changed: a DOM write costs the page a layout and a paint
    if (shown[id] === text + '|' + cls) { return; }
    shown[id] = text + '|' + cls;
    const el = $(id);
    el.textContent = text;
    if (cls !== undefined) { el.className = cls; }
  }

  function status(s) {
    live.step = s.step; live.state = s.state;
    put('step-count', s.step + (s.total ? ' / ' + s.total : ''));
    put('time', (s.t_ms / 1000).toFixed(2) + ' s');
    const rtf = s.rate * info.dt_ms / 1000;
    put('rate', s.state === 'running' ? Math.round(s.rate).toLocaleString() + ' steps/s (' + rtf.toFixed(1) + '× real time at most)' : '');
    put('fps', drawn.length > 1 ? (drawn.length / 2).toFixed(0) + ' frames/s' : '');
    put('state', s.state, 'state ' + s.state);
    put('message', s.message || '', s.message && s.message.indexOf('error') >= 0 ? 'error' : '');
    if (s.world) {
      const text = JSON.stringify(s.world);
      if (shown.counters !== text) {
        shown.counters = text;
        $('counters').innerHTML = '';
        Object.entries(s.world).forEach(([k, v]) => {
          const name = document.createElement('span'); name.textContent = k.replace(/_/g, ' ');
          const value = document.createElement('b'); value.textContent = v;
          $('counters').appendChild(name); $('counters').appendChild(value);
        });
      }
    }
    if (s.resets !== live.resets) { live.resets = s.resets; live.events = 0; $('events').innerHTML = ''; }
    live.serverEvents = s.events;
    if (s.events > live.events && !live.fetchingEvents) { fetchEvents(); }
  }

  function fetchEvents() {
    live.fetchingEvents = true;
    fetch('/api/events?from=' + live.events).then((r) => r.json()).then((data) => {
      live.fetchingEvents = false;
      if (data.from !== live.events || data.resets !== live.resets) { if (live.serverEvents > live.events) { fetchEvents(); } return; }
      data.events.forEach((e) => {
        const li = document.createElement('li'); li.className = 'kind-' + e.kind;
        const where = e.field_position != null ? ' @ field position ' + e.field_position.toFixed(0) : '';
        li.textContent = (e.time_ms / 1000).toFixed(2) + ' s  ' + e.kind.replace(/_/g, ' ') + (e.object ? ' ' + e.object : '') + where + (e.detail ? ' · ' + e.detail : '');
        $('events').insertBefore(li, $('events').firstChild);
      });
      live.events += data.events.length;
      while ($('events').children.length > 300) { $('events').removeChild($('events').lastChild); }
      if (live.serverEvents > live.events) { fetchEvents(); }  // more came while this one was on its way
    }, () => { live.fetchingEvents = false; });
  }

  let noticeTimer = null;
  function notice(text, error) {
    const n = $('notice');
    n.textContent = text; n.hidden = false; n.className = error ? 'error' : '';
    clearTimeout(noticeTimer);
    noticeTimer = setTimeout(() => { n.hidden = true; }, error ? 8000 : 4000);
  }

  function connect() {
    socket = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws');
    socket.binaryType = 'arraybuffer';
    socket.onopen = () => { subscribe(); };
    socket.onclose = () => { const s = $('state'); s.textContent = 'disconnected'; s.className = 'state disconnected'; };
    socket.onmessage = (event) => {
      if (typeof event.data === 'string') {
        const m = JSON.parse(event.data);
        if (m.type === 'params') {
          document.querySelectorAll('.param.pending').forEach((r) => { if (r.dataset.key === m.key || !m.key) { r.classList.remove('pending'); } });
          markChanged(m.changed);
        }
        notice(m.text, m.level === 'error');
        return;
      }
      if (pending) { send({ cmd: 'ack' }); }  // dropped for this newer one
      pending = event.data;
      if (!drawing) { drawing = true; requestAnimationFrame(draw); }
    };
  }

  // ---------------------------------------------------------------- controls
  $('run').addEventListener('click', () => send({ cmd: 'run' }));
  $('pause').addEventListener('click', () => send({ cmd: 'pause' }));
  $('step').addEventListener('click', () => send({ cmd: 'step', value: Math.max(1, parseInt($('step-n').value, 10) || 1) }));
  $('reset').addEventListener('click', () => { Object.values(panels).forEach((p) => { p.trace = []; p.lo = p.hi = null; }); send({ cmd: 'reset' }); });
  $('speed').addEventListener('change', () => send({ cmd: 'speed', value: $('speed').value === 'max' ? null : +$('speed').value }));
  $('fit').addEventListener('click', () => { $('diagram').classList.toggle('actual'); });
  $('revert').addEventListener('click', () => { send({ cmd: 'revert' }); });
  document.addEventListener('keydown', (ev) => {
    if (ev.key === ' ' && ev.target === document.body) { ev.preventDefault(); send({ cmd: live.state === 'running' ? 'pause' : 'run' }); }
  });
  fetch('/api/info').then((r) => r.json()).then((data) => { start(data); connect(); });
})();
