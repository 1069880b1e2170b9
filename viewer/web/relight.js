// pif view, the relighting: relights a .pif dataset in the browser with WebGL2 (served by
// viewer/view_server.cc; viewer.js drives it).
// The maps arrive in the real orthonormal SH basis (GET /maps.bin, format in docs/viewer.md); the
// light vectors are computed here exactly as the C++ relighter does (pif/sh.cc EvalSh, pif/relight.cc
// FoldLights, dataset/rti_relight.cc RelightLinear), and the fragment shader sums y_ck * coef_ck(x).
// URL query (for tests and links): light=dir:x,y,z[:r,g,b] (repeatable, the .lp frame), exposure=EV,
// readback=1 (after the first frame, the canvas's pixels as base64 RGBA in <pre id="readback">),
// bench=N (N frames timed, the mean in <pre id="bench">).
'use strict';

const MAX_LIGHTS = 8;      // the shader's gain array; sRGB maps relight each light in its own pass
const LP_MIN_NORM = 1e-4;  // kLpMinNorm of pif/io/lp_file.h: shorter light vectors are refused
const DEFAULT_DIR = [0.35, 0.35, 0.87];

// ---- SH: EvalShGeneral of pif/sh.cc (real SH, Condon–Shortley phase, index l^2 + l + m) ----

// Y_k(dir) for k < (lmax + 1)^2; dir is a unit vector (z clamped to [-1, 1]).
function evalSh(lmax, dir) {
  const out = new Float64Array((lmax + 1) * (lmax + 1));
  const x = dir[0], y = dir[1], z = Math.min(1, Math.max(-1, dir[2]));
  let c = 1, s = 0;
  let qmm = 1 / Math.sqrt(4 * Math.PI);
  for (let m = 0; m <= lmax; ++m) {
    if (m > 0) qmm *= -Math.sqrt((2 * m + 1) / (2 * m));
    let q2 = 0;
    let q1 = m === 0 ? qmm : Math.SQRT2 * qmm;
    storePair(m, m, q1, c, s, out);
    for (let l = m + 1; l <= lmax; ++l) {
      const a = Math.sqrt((4 * l * l - 1) / (l * l - m * m));
      const b = l < m + 2 ? 0 : Math.sqrt(((l - 1) * (l - 1) - m * m) * (2 * l + 1) /
                                          ((2 * l - 3) * (l * l - m * m)));
      const q = a * z * q1 - b * q2;
      storePair(l, m, q, c, s, out);
      q2 = q1;
      q1 = q;
    }
    const cNext = x * c - y * s;
    s = x * s + y * c;
    c = cNext;
  }
  return out;
}

// Stores Y_l,±m from the column value q and (C_m, S_m) = (Re, Im)(x + iy)^m.
function storePair(l, m, q, c, s, out) {
  if (m === 0) {
    out[l * l + l] = q;
  } else {
    out[l * l + l + m] = q * c;
    out[l * l + l - m] = q * s;
  }
}

// ---- colour: the curves of pif/io/image_file.cc (the shader has the same in GLSL) ----

function srgbToLinear(v) {
  return v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4);
}
function linearToSrgb(v) {
  return v <= 0.0031308 ? v * 12.92 : 1.055 * Math.pow(v, 1 / 2.4) - 0.055;
}

// ---- lights: ParseLightSpec of dataset/rti_relight.cc, LightDirFromLp of pif/io/lp_file.cc ----

// Parses three comma-separated finite numbers, or returns null.
function parseTriple(text) {
  const parts = text.split(',');
  if (parts.length !== 3) return null;
  const v = parts.map((p) => (p.trim() === '' ? NaN : Number(p)));
  return v.every(Number.isFinite) ? v : null;
}

// A light {dir, colour, intensity} from "dir:x,y,z[:r,g,b]"; throws an Error naming the rule.
function parseLightSpec(spec) {
  const bad = `light '${spec}': `;
  if (!spec.startsWith('dir:')) throw new Error(bad + 'expected dir:x,y,z[:r,g,b]');
  const body = spec.slice(4);
  const colon = body.indexOf(':');
  const dir = parseTriple(colon < 0 ? body : body.slice(0, colon));
  if (!dir) throw new Error(bad + 'the direction must be three numbers x,y,z');
  const rgb = colon < 0 ? [1, 1, 1] : parseTriple(body.slice(colon + 1));
  if (!rgb) throw new Error(bad + 'the colour must be three numbers r,g,b');
  const norm = Math.hypot(...dir);
  if (norm < LP_MIN_NORM) throw new Error(bad + 'zero-length direction');
  if (Math.min(...rgb) < 0) throw new Error(bad + 'colour components must be >= 0');
  const intensity = Math.max(...rgb);
  return {
    dir: dir.map((d) => d / norm),  // LightDirFromLp: the identity on axes, normalised
    colour: intensity > 0 ? rgb.map((v) => v / intensity) : [1, 1, 1],
    intensity,
  };
}

// A light's linear RGB: its colour (largest component 1) times its intensity.
function lightRgb(light) {
  return light.colour.map((v) => v * light.intensity);
}

// The light-vector table the shader reads: rows (pass p, channel c), ceil(K / 4) RGBA texels each.
// Linear maps: one pass, every light folded with its colour (FoldLights). sRGB maps: one pass per
// light with white y and the colour as a gain after decoding (RelightLinear).
function lightTable(ds, lights) {
  const k = ds.coeff_count, groups = ds.maps.groups, channels = ds.channels;
  const passes = ds.srgb_maps ? lights.length : (lights.length > 0 ? 1 : 0);
  const data = new Float32Array(groups * 4 * Math.max(1, passes * channels));
  const gains = new Float32Array(MAX_LIGHTS * 4);
  lights.forEach((light, i) => {
    const y = evalSh(ds.lmax, light.dir);
    const rgb = lightRgb(light);
    const mean = (rgb[0] + rgb[1] + rgb[2]) / 3;
    for (let c = 0; c < channels; ++c) {
      const row = ds.srgb_maps ? i * channels + c : c;
      const weight = ds.srgb_maps ? 1 : (channels === 1 ? mean : rgb[Math.min(c, 2)]);
      for (let kk = 0; kk < k; ++kk) data[row * groups * 4 + kk] += weight * y[kk];
      if (ds.srgb_maps) gains[i * 4 + c] = channels === 3 ? rgb[c] : mean;
    }
  });
  return { passes, data, gains };
}

// ---- WebGL2 ----

const VERTEX_SHADER = `#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;

const FRAGMENT_SHADER = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp sampler2DArray;
uniform sampler2DArray u_maps;  // layer c * groups + g: coefficients 4g..4g+3 of channel c
uniform sampler2D u_y;          // texel (g, p * channels + c): light vector of pass p, channel c
uniform int u_channels, u_groups, u_passes, u_height;
uniform bool u_srgb;            // maps fitted to sRGB code values: decode each pass, then gain
uniform vec4 u_gain[${MAX_LIGHTS}];
uniform float u_exposure;       // 2^EV
out vec4 o_colour;
float srgbToLinear(float v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }
float linearToSrgb(float v) { return v <= 0.0031308 ? v * 12.92 : 1.055 * pow(v, 1.0 / 2.4) - 0.055; }
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  px.y = u_height - 1 - px.y;  // row 0 of the maps is the top of the image
  vec4 lin = vec4(0.0);
  for (int p = 0; p < u_passes; ++p) {
    vec4 v = vec4(0.0);
    for (int c = 0; c < u_channels; ++c) {
      float s = 0.0;
      for (int g = 0; g < u_groups; ++g) {
        s += dot(texelFetch(u_maps, ivec3(px, c * u_groups + g), 0),
                 texelFetch(u_y, ivec2(g, p * u_channels + c), 0));
      }
      v[c] = s;
    }
    if (u_srgb) {
      vec4 d = clamp(v, 0.0, 1.0);
      lin += u_gain[p] * vec4(srgbToLinear(d.x), srgbToLinear(d.y), srgbToLinear(d.z),
                              srgbToLinear(d.w));
    } else {
      lin += max(v, 0.0);
    }
  }
  vec3 rgb = u_channels == 1 ? lin.xxx : (u_channels == 2 ? vec3(lin.xy, 0.0) : lin.rgb);
  rgb *= u_exposure;
  o_colour = vec4(linearToSrgb(rgb.r), linearToSrgb(rgb.g), linearToSrgb(rgb.b), 1.0);
}`;

// Compiles and links the program; throws with the driver's log.
function makeProgram(gl) {
  const program = gl.createProgram();
  for (const [type, text] of [[gl.VERTEX_SHADER, VERTEX_SHADER], [gl.FRAGMENT_SHADER, FRAGMENT_SHADER]]) {
    const shader = gl.createShader(type);
    gl.shaderSource(shader, text);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
    gl.attachShader(program, shader);
  }
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
  return program;
}

// Checks the maps.bin header against dataset.json; returns the half-float texels.
function mapsTexels(ds, buffer) {
  const head = new DataView(buffer, 0, 32);
  const magic = String.fromCharCode(...new Uint8Array(buffer, 0, 8));
  const f = [0, 1, 2, 3, 4, 5].map((i) => head.getUint32(8 + 4 * i, true));
  const expect = [ds.width, ds.height, ds.channels, ds.lmax, ds.maps.groups, 1];
  if (magic !== 'PIFVIEW1' || f.some((v, i) => v !== expect[i]) || buffer.byteLength !== ds.maps.bytes) {
    throw new Error('maps.bin does not match dataset.json');
  }
  return new Uint16Array(buffer, 32);
}

// Creates the renderer: the maps in an RGBA16F texture array, the light table in an RGBA32F texture.
function makeRenderer(gl, ds, texels) {
  const layers = ds.maps.layers, w = ds.width, h = ds.height;
  const maxSize = gl.getParameter(gl.MAX_TEXTURE_SIZE);
  if (w > maxSize || h > maxSize || layers > gl.getParameter(gl.MAX_ARRAY_TEXTURE_LAYERS)) {
    throw new Error(`${w}x${h} with ${layers} layers exceeds this GPU's texture limits`);
  }
  const program = makeProgram(gl);
  gl.useProgram(program);
  const maps = gl.createTexture();
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D_ARRAY, maps);
  gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, gl.RGBA16F, w, h, layers);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  const layerTexels = w * h * 4;
  for (let layer = 0; layer < layers; ++layer) {
    gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, 0, 0, 0, layer, w, h, 1, gl.RGBA, gl.HALF_FLOAT,
                     texels.subarray(layer * layerTexels, (layer + 1) * layerTexels));
  }
  setNearest(gl, gl.TEXTURE_2D_ARRAY);
  const table = gl.createTexture();
  gl.activeTexture(gl.TEXTURE1);
  gl.bindTexture(gl.TEXTURE_2D, table);
  setNearest(gl, gl.TEXTURE_2D);
  const u = (name) => gl.getUniformLocation(program, name);
  gl.uniform1i(u('u_maps'), 0);
  gl.uniform1i(u('u_y'), 1);
  gl.uniform1i(u('u_channels'), ds.channels);
  gl.uniform1i(u('u_groups'), ds.maps.groups);
  gl.uniform1i(u('u_height'), h);
  gl.uniform1i(u('u_srgb'), ds.srgb_maps ? 1 : 0);
  gl.viewport(0, 0, w, h);
  return (lights, exposureEv) => {
    const t = lightTable(ds, lights);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, ds.maps.groups, Math.max(1, t.passes * ds.channels),
                  0, gl.RGBA, gl.FLOAT, t.data);
    gl.uniform1i(u('u_passes'), t.passes);
    gl.uniform4fv(u('u_gain'), t.gains);
    gl.uniform1f(u('u_exposure'), Math.pow(2, exposureEv));
    gl.drawArrays(gl.TRIANGLES, 0, 3);
  };
}

function setNearest(gl, target) {
  gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.texParameteri(target, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(target, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
}

// The canvas's pixels, top row first, as base64 RGBA (gl.readPixels reads bottom-up).
function readBackBase64(gl, w, h) {
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const flipped = new Uint8Array(px.length);
  for (let y = 0; y < h; ++y) flipped.set(px.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
  let text = '';
  for (let i = 0; i < flipped.length; i += 32768) {
    text += String.fromCharCode.apply(null, flipped.subarray(i, i + 32768));
  }
  return btoa(text);
}

// Mean milliseconds per frame over n frames, each finished by a 1-pixel read (forces completion).
function benchFrames(gl, draw, n) {
  const px = new Uint8Array(4);
  draw();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const t0 = performance.now();
  for (let i = 0; i < n; ++i) {
    draw();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  }
  return (performance.now() - t0) / n;
}

// Appends <pre id="..."> with `text` (and data attributes) for --dump-dom readers.
function writePre(id, text, attrs = {}) {
  const pre = document.createElement('pre');
  pre.id = id;
  pre.hidden = true;
  for (const [key, value] of Object.entries(attrs)) pre.dataset[key] = String(value);
  pre.textContent = text;
  document.body.appendChild(pre);
}
