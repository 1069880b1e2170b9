// pif view, the page: the light disc, the light list, exposure, the coverage plot, and the start-up
// (fetch dataset.json and maps.bin, build the renderer of relight.js, honour the URL query).
'use strict';

// ---- the hemisphere disc: orthographic view from +z (x right, y up), used twice ----

// Sizes a canvas's backing store to its CSS size times the device pixel ratio.
function fitCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const css = canvas.getBoundingClientRect();
  canvas.width = Math.round(css.width * dpr);
  canvas.height = Math.round(css.height * dpr);
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { ctx, size: css.width };
}

// Screen position of a direction on a disc of radius r centred at (r, r) plus a margin.
function discPoint(dir, r, margin) {
  return [margin + r * (1 + dir[0]), margin + r * (1 - dir[1])];
}

// Unit direction under a point of the disc (outside the disc: on the horizon).
function discDirection(px, py, r, margin) {
  let u = (px - margin) / r - 1, v = 1 - (py - margin) / r;
  const r2 = u * u + v * v;
  if (r2 >= 1) {
    const n = Math.sqrt(r2);
    u /= n;
    v /= n;
    return [u, v, 0];
  }
  return [u, v, Math.sqrt(1 - r2)];
}

// CSS colour of a light's colour (display: sRGB-encoded, largest component 1).
function cssColour(colour) {
  const b = colour.map((v) => Math.round(255 * Math.min(1, linearToSrgb(v))));
  return `rgb(${b[0]}, ${b[1]}, ${b[2]})`;
}

// Draws the disc: rings at 30° and 60° from z, axes, coverage dots, then the lights.
function drawDisc(canvas, coverage, lights, selected, faint) {
  const { ctx, size } = fitCanvas(canvas);
  const margin = 14, r = size / 2 - margin, cx = margin + r;
  ctx.clearRect(0, 0, size, size);
  ctx.fillStyle = '#111317';
  ctx.beginPath();
  ctx.arc(cx, cx, r, 0, 2 * Math.PI);
  ctx.fill();
  ctx.strokeStyle = '#3a414b';
  ctx.lineWidth = 1;
  for (const deg of [30, 60, 90]) {
    ctx.beginPath();
    ctx.arc(cx, cx, r * Math.sin((deg * Math.PI) / 180), 0, 2 * Math.PI);
    ctx.stroke();
  }
  ctx.beginPath();
  ctx.moveTo(margin, cx);
  ctx.lineTo(margin + 2 * r, cx);
  ctx.moveTo(cx, margin);
  ctx.lineTo(cx, margin + 2 * r);
  ctx.stroke();
  ctx.fillStyle = '#8b939e';
  ctx.font = '11px system-ui, sans-serif';
  ctx.fillText('x', margin + 2 * r + 3, cx + 4);
  ctx.fillText('y', cx + 4, margin - 3);
  ctx.fillStyle = faint ? 'rgba(150, 160, 175, 0.35)' : 'rgba(120, 200, 255, 0.85)';
  for (const d of coverage || []) {
    if (d[2] < 0) continue;
    const [x, y] = discPoint(d, r, margin);
    ctx.beginPath();
    ctx.arc(x, y, faint ? 1.6 : 2.4, 0, 2 * Math.PI);
    ctx.fill();
  }
  lights.forEach((light, i) => {
    const [x, y] = discPoint(light.dir, r, margin);
    ctx.beginPath();
    ctx.arc(x, y, 7, 0, 2 * Math.PI);
    ctx.fillStyle = cssColour(light.colour);
    ctx.fill();
    ctx.lineWidth = i === selected ? 3 : 1.5;
    ctx.strokeStyle = i === selected ? '#ffffff' : '#16181c';
    ctx.stroke();
  });
  return { r, margin };
}

// ---- the page ----

// Reads a response body with progress reports (bytes so far, total).
async function readWithProgress(response, total, report) {
  if (!response.body || !total) return response.arrayBuffer();
  const out = new Uint8Array(total);
  const reader = response.body.getReader();
  let done = 0;
  for (;;) {
    const chunk = await reader.read();
    if (chunk.done) break;
    if (done + chunk.value.length > total) throw new Error('maps.bin is longer than announced');
    out.set(chunk.value, done);
    done += chunk.value.length;
    report(done, total);
  }
  if (done !== total) throw new Error('maps.bin ended early');
  return out.buffer;
}

// Fetches a resource; throws with the status line on failure.
async function fetchOk(url) {
  const response = await fetch(url, { cache: 'no-store' });
  if (!response.ok) throw new Error(`${url}: ${response.status} ${response.statusText}`);
  return response;
}

// The lights, exposure and flags the URL asks for.
function readQuery() {
  const q = new URLSearchParams(location.search);
  const lights = q.getAll('light').map(parseLightSpec);
  const ev = q.has('exposure') ? Number(q.get('exposure')) : 0;
  if (!Number.isFinite(ev) || Math.abs(ev) > 30) throw new Error('exposure must be within +-30 EV');
  if (lights.length > MAX_LIGHTS) throw new Error(`at most ${MAX_LIGHTS} lights`);
  const bench = q.has('bench') ? Math.max(1, Math.min(1000, Number(q.get('bench')) | 0)) : 0;
  return { lights, ev, readback: q.get('readback') === '1', bench };
}

function setStatus(text, isError = false) {
  const el = document.getElementById('status');
  el.textContent = text;
  el.classList.toggle('error', isError);
}

// Degrees of a direction: θ from +z, φ from +x.
function angles(dir) {
  const theta = (Math.acos(Math.min(1, Math.max(-1, dir[2]))) * 180) / Math.PI;
  const phi = (Math.atan2(dir[1], dir[0]) * 180) / Math.PI;
  return `θ ${theta.toFixed(0)}°  φ ${phi.toFixed(0)}°  (${dir.map((v) => v.toFixed(2)).join(', ')})`;
}

// The interactive controls around the renderer.
class Viewer {
  constructor(ds, render, query, timer) {
    this.ds = ds;
    this.render = render;
    this.timer = timer;
    this.lights = query.lights.length ? query.lights
                                      : [{ dir: DEFAULT_DIR.map((v) => v / Math.hypot(...DEFAULT_DIR)),
                                           colour: [1, 1, 1], intensity: 1 }];
    this.selected = 0;
    this.ev = query.ev;
    this.pending = false;
    this.disc = document.getElementById('disc');
    this.coverage = document.getElementById('coverage');
    this.bindControls();
    this.refresh();
  }

  bindControls() {
    const exposure = document.getElementById('exposure');
    exposure.value = String(this.ev);
    exposure.addEventListener('input', () => {
      this.ev = Number(exposure.value);
      this.refresh();
    });
    document.getElementById('add').addEventListener('click', () => {
      if (this.lights.length >= MAX_LIGHTS) return;
      this.lights.push({ dir: [-0.4, 0.3, Math.sqrt(1 - 0.25)], colour: [1, 1, 1], intensity: 1 });
      this.selected = this.lights.length - 1;
      this.refresh();
    });
    const drag = (event) => {
      if (!this.lights.length) return;
      const rect = this.disc.getBoundingClientRect();
      const px = event.clientX - rect.left, py = event.clientY - rect.top;
      const { r, margin } = this.discGeometry;
      this.lights[this.selected].dir = discDirection(px, py, r, margin);
      this.refresh();
    };
    this.disc.addEventListener('pointerdown', (event) => {
      this.pickNearest(event);
      this.disc.setPointerCapture(event.pointerId);
      drag(event);
    });
    this.disc.addEventListener('pointermove', (event) => {
      if (this.disc.hasPointerCapture(event.pointerId)) drag(event);
    });
    window.addEventListener('resize', () => this.drawPanels());
  }

  // Selects the light drawn nearest the pointer, if within 14 px.
  pickNearest(event) {
    const rect = this.disc.getBoundingClientRect();
    const { r, margin } = this.discGeometry;
    let best = -1, bestDist = 14;
    this.lights.forEach((light, i) => {
      const [x, y] = discPoint(light.dir, r, margin);
      const dist = Math.hypot(x - (event.clientX - rect.left), y - (event.clientY - rect.top));
      if (dist < bestDist) [best, bestDist] = [i, dist];
    });
    if (best >= 0) this.selected = best;
  }

  // Redraws the panels now and the image at the next animation frame.
  refresh() {
    this.selected = Math.min(this.selected, Math.max(0, this.lights.length - 1));
    this.drawPanels();
    this.listLights();
    document.getElementById('exposure-value').textContent =
        `${this.ev >= 0 ? '+' : ''}${this.ev.toFixed(1)} EV`;
    document.getElementById('add').disabled = this.lights.length >= MAX_LIGHTS;
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.draw();
    });
  }

  draw() {
    if (this.timer) this.timer.begin();
    this.render(this.lights, this.ev);
    if (this.timer) this.timer.end();
  }

  drawPanels() {
    const dirs = this.ds.light_dirs;
    this.discGeometry = drawDisc(this.disc, dirs, this.lights, this.selected, true);
    drawDisc(this.coverage, dirs, this.lights, -1, false);
    const note = document.getElementById('coverage-note');
    if (!dirs) {
      note.textContent = 'no coverage record (the dataset\'s metadata has no light_dirs)';
    } else {
      const below = dirs.filter((d) => d[2] < 0).length;
      note.textContent = `${dirs.length} light directions the dataset was built from` +
                         (below ? ` (${below} below the horizon not shown)` : '') +
                         '. Relighting far from them extrapolates.';
    }
  }

  listLights() {
    const list = document.getElementById('lights');
    list.replaceChildren(...this.lights.map((light, i) => this.lightRow(light, i)));
  }

  // One row of the light list: select, colour, intensity, remove; the direction below.
  lightRow(light, i) {
    const li = document.createElement('li');
    li.classList.toggle('selected', i === this.selected);
    const pick = document.createElement('button');
    pick.type = 'button';
    pick.textContent = String(i + 1);
    pick.title = 'select (then drag on the disc)';
    pick.addEventListener('click', () => { this.selected = i; this.refresh(); });
    const colour = document.createElement('input');
    colour.type = 'color';
    colour.value = '#' + light.colour.map((v) => Math.round(255 * Math.min(1, linearToSrgb(v)))
                                              .toString(16).padStart(2, '0')).join('');
    colour.title = 'colour (sRGB; used in linear light)';
    colour.addEventListener('input', () => {
      const hex = colour.value;
      light.colour = [1, 3, 5].map((o) => srgbToLinear(parseInt(hex.slice(o, o + 2), 16) / 255));
      this.selected = i;
      this.refresh();
    });
    const intensity = document.createElement('input');
    intensity.type = 'range';
    intensity.min = '0';
    intensity.max = '4';
    intensity.step = '0.05';
    intensity.value = String(light.intensity);
    intensity.title = 'intensity (linear)';
    const value = document.createElement('output');
    value.textContent = light.intensity.toFixed(2);
    intensity.addEventListener('input', () => {
      light.intensity = Number(intensity.value);
      this.selected = i;
      this.refresh();
    });
    const remove = document.createElement('button');
    remove.type = 'button';
    remove.textContent = '×';
    remove.title = 'remove this light';
    remove.addEventListener('click', () => { this.lights.splice(i, 1); this.refresh(); });
    const dir = document.createElement('span');
    dir.className = 'dir';
    dir.textContent = angles(light.dir);
    li.append(pick, colour, intensity, value, remove, dir);
    return li;
  }
}

// GPU time per frame through EXT_disjoint_timer_query_webgl2, shown in the header; null without it.
function makeTimer(gl) {
  const ext = gl.getExtension('EXT_disjoint_timer_query_webgl2');
  if (!ext) return null;
  const el = document.getElementById('timing');
  let query = null;
  const poll = (q) => {
    if (!gl.getQueryParameter(q, gl.QUERY_RESULT_AVAILABLE)) return requestAnimationFrame(() => poll(q));
    if (!gl.getParameter(ext.GPU_DISJOINT_EXT)) {
      el.textContent = `GPU ${(gl.getQueryParameter(q, gl.QUERY_RESULT) / 1e6).toFixed(2)} ms/frame`;
    }
    gl.deleteQuery(q);
  };
  return {
    begin() {
      query = gl.createQuery();
      gl.beginQuery(ext.TIME_ELAPSED_EXT, query);
    },
    end() {
      gl.endQuery(ext.TIME_ELAPSED_EXT);
      const q = query;
      requestAnimationFrame(() => poll(q));
    },
  };
}

function describe(ds) {
  const mb = (ds.maps.bytes / 1e6).toFixed(1);
  return `${ds.name} · ${ds.width}×${ds.height} · ${ds.channels} channel${ds.channels > 1 ? 's' : ''}` +
         ` · lmax ${ds.lmax} (${ds.stored_basis}) · ${ds.colour_space} · maps ${mb} MB float16`;
}

async function main() {
  const query = readQuery();
  const ds = await (await fetchOk('/dataset.json')).json();
  document.getElementById('info').textContent = describe(ds);
  const canvas = document.getElementById('image');
  canvas.width = ds.width;
  canvas.height = ds.height;
  const gl = canvas.getContext('webgl2', { antialias: false, alpha: false, depth: false,
                                           preserveDrawingBuffer: false });
  if (!gl) throw new Error('this browser has no WebGL2');
  const response = await fetchOk(ds.maps.url);
  const buffer = await readWithProgress(response, ds.maps.bytes, (done, total) =>
      setStatus(`loading maps: ${(done / 1e6).toFixed(1)} of ${(total / 1e6).toFixed(1)} MB`));
  setStatus('uploading maps to the GPU…');
  const render = makeRenderer(gl, ds, mapsTexels(ds, buffer));
  const viewer = new Viewer(ds, render, query, query.readback ? null : makeTimer(gl));
  if (query.readback) {
    viewer.draw();
    writePre('readback', readBackBase64(gl, ds.width, ds.height),
             { width: ds.width, height: ds.height });
  }
  setStatus('');
  if (query.bench) {
    const ms = benchFrames(gl, () => viewer.draw(), query.bench);
    writePre('bench', ms.toFixed(3), { frames: query.bench, width: ds.width, height: ds.height });
    setStatus(`bench: ${ms.toFixed(2)} ms per frame (${query.bench} frames, ${ds.width}×${ds.height},` +
              ` each finished by a 1-pixel read)`);
  }
}

main().catch((error) => {
  setStatus(String(error.message || error), true);
  writePre('error', String(error.message || error));
});
