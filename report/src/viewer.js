// WebGL viewer of a gough report.
//
// Reads the JSON embedded in <script id="gough-data" type="application/json">
// (schema "gough-report/1") and its boxes, packed exactly apart from it in
// <script id="gough-boxes"> (format gough-boxes/1, see the gough-report
// crate's pack.rs), builds one three.js scene with a layer per result
// (workspace boundary / inner boxes, singular boxes, MSFS ball, touching
// points, robot, axes) and wires the layer checkboxes rendered by the page.
// Rendering is on demand (camera change, toggle, resize), so a paving with
// ~10^5 boxes costs nothing while the view is idle.

import {
  AmbientLight,
  AxesHelper,
  Box3,
  BoxGeometry,
  BufferGeometry,
  CanvasTexture,
  Color,
  DirectionalLight,
  EdgesGeometry,
  Float32BufferAttribute,
  Group,
  InstancedMesh,
  LineBasicMaterial,
  LineSegments,
  Matrix4,
  Mesh,
  MeshBasicMaterial,
  MeshLambertMaterial,
  MeshPhongMaterial,
  PerspectiveCamera,
  Quaternion,
  Scene,
  SphereGeometry,
  SRGBColorSpace,
  Sprite,
  SpriteMaterial,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { unzlibSync } from 'three/examples/jsm/libs/fflate.module.js';

// Classes in the Okabe–Ito colours of the slices (colour-blind safe).
const COLORS = {
  background: 0xf5f6f8,
  inner: 0x009e73,
  singular: 0xd55e00,
  ball: 0x0072b2,
  points: 0xe69f00,
  robotBase: 0x444b57,
  robotLeg: 0x6b7280,
  robotPlatform: 0x8a5a00,
  region: 0x9aa3ae,
};

// Boundary boxes are coloured by height (a short viridis-like ramp), which
// gives depth cues that plain translucency does not.
const RAMP = [
  [0.267, 0.005, 0.329],
  [0.229, 0.322, 0.546],
  [0.128, 0.567, 0.551],
  [0.369, 0.789, 0.383],
  [0.993, 0.906, 0.144],
];

function rampColor(t, out) {
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const f = x - i;
  const a = RAMP[i];
  const b = RAMP[i + 1];
  return out.setRGB(a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f, SRGBColorSpace);
}

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
const isVec3 = (v) => Array.isArray(v) && v.length === 3 && v.every(isNum);
const isBox = (b) => Array.isArray(b) && b.length === 6 && b.every(isNum) && b[0] <= b[1] && b[2] <= b[3] && b[4] <= b[5];
const obj = (v) => (v !== null && typeof v === 'object' && !Array.isArray(v) ? v : null);

function boxesOf(section) {
  const s = obj(section);
  return s ? (arr) => (Array.isArray(s[arr]) ? s[arr].filter(isBox) : []) : () => [];
}

// Decodes gough-boxes/1: base64 of a zlib stream of "GBX1", the distinct
// bounds per axis (Float64, exact), the box counts of the three lists and,
// per list and axis, the lower-bound indices (differences from the previous
// box) and the upper-bound indices (minus the lower).
function unpackBoxes(text) {
  const bin = atob(text.replace(/\s+/g, ''));
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  const raw = unzlibSync(bytes);
  const dv = new DataView(raw.buffer, raw.byteOffset, raw.byteLength);
  if (String.fromCharCode(raw[0], raw[1], raw[2], raw[3]) !== 'GBX1') throw new Error('the packed boxes are not gough-boxes/1');
  let pos = 4;
  const u32 = () => {
    const v = dv.getUint32(pos, true);
    pos += 4;
    return v;
  };
  const n = [u32(), u32(), u32()];
  const tables = n.map((len) => {
    const t = new Float64Array(len);
    for (let i = 0; i < len; i++, pos += 8) t[i] = dv.getFloat64(pos, true);
    return t;
  });
  const counts = [u32(), u32(), u32()];
  return counts.map((c) => {
    const boxes = Array.from({ length: c }, () => new Array(6));
    const lo = new Uint32Array(c);
    for (let k = 0; k < 3; k++) {
      const t = tables[k];
      let idx = 0;
      for (let j = 0; j < c; j++) {
        idx = (idx + u32()) >>> 0;
        lo[j] = idx;
      }
      for (let j = 0; j < c; j++) {
        boxes[j][2 * k] = t[lo[j]];
        boxes[j][2 * k + 1] = t[lo[j] + u32()];
      }
    }
    return boxes;
  });
}

// The report's data, with the packed boxes put back in their lists.
function readData() {
  const el = document.getElementById('gough-data');
  if (!el) throw new Error('the page has no <script id="gough-data"> element');
  const data = JSON.parse(el.textContent || 'null');
  if (!obj(data)) throw new Error('the embedded gough data is not a JSON object');
  const packed = document.getElementById('gough-boxes');
  if (packed) {
    const sets = unpackBoxes(packed.textContent || '');
    [
      ['workspace', 'boundary'],
      ['workspace', 'inner'],
      ['singularity', 'boundary'],
    ].forEach(([section, list], i) => {
      if (obj(data[section])) data[section][list] = sets[i];
    });
  }
  return data;
}

// The "Download JSON" button: the whole data, every box at full precision.
function wireDownload(data) {
  const btn = document.getElementById('download-json');
  if (!btn) return;
  btn.addEventListener('click', () => {
    const blob = new Blob([JSON.stringify(data)], { type: 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = 'gough-report-data.json';
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  });
}

// Extends `bbox` by the boxes [x0,x1,y0,y1,z0,z1].
function extendByBoxes(bbox, boxes) {
  for (const b of boxes) {
    bbox.expandByPoint(new Vector3(b[0], b[2], b[4]));
    bbox.expandByPoint(new Vector3(b[1], b[3], b[5]));
  }
}

// One InstancedMesh of unit cubes, scaled and moved per box.
function boxLayer(name, boxes, material, colorize, minSize) {
  const geometry = new BoxGeometry(1, 1, 1);
  const mesh = new InstancedMesh(geometry, material, boxes.length);
  mesh.name = name;
  const m = new Matrix4();
  const q = new Quaternion();
  const p = new Vector3();
  const s = new Vector3();
  const c = new Color();
  for (let i = 0; i < boxes.length; i++) {
    const b = boxes[i];
    p.set((b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2);
    // A degenerate (flat) box would give a singular normal matrix.
    s.set(Math.max(b[1] - b[0], minSize), Math.max(b[3] - b[2], minSize), Math.max(b[5] - b[4], minSize));
    m.compose(p, q, s);
    mesh.setMatrixAt(i, m);
    if (colorize) mesh.setColorAt(i, colorize(b, c));
  }
  mesh.instanceMatrix.needsUpdate = true;
  if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  mesh.computeBoundingSphere();
  mesh.computeBoundingBox();
  return mesh;
}

function emptyLayer(name) {
  const g = new Group();
  g.name = name;
  g.userData.empty = true;
  return g;
}

function textSprite(text, worldHeight, color) {
  const fontPx = 44;
  const canvas = document.createElement('canvas');
  const ctx = canvas.getContext('2d');
  const font = `${fontPx}px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif`;
  ctx.font = font;
  const w = Math.ceil(ctx.measureText(text).width) + 16;
  const h = fontPx + 16;
  canvas.width = w;
  canvas.height = h;
  ctx.font = font;
  ctx.textBaseline = 'middle';
  ctx.fillStyle = 'rgba(245,246,248,0.78)';
  ctx.fillRect(0, 0, w, h);
  ctx.fillStyle = color;
  ctx.fillText(text, 8, h / 2);
  const texture = new CanvasTexture(canvas);
  texture.colorSpace = SRGBColorSpace;
  const material = new SpriteMaterial({ map: texture, depthTest: false, transparent: true });
  const sprite = new Sprite(material);
  sprite.scale.set((worldHeight * w) / h, worldHeight, 1);
  sprite.renderOrder = 10;
  return sprite;
}

const fmtMm = (v) => {
  const r = Math.round(v * 10) / 10;
  return `${Object.is(r, -0) ? 0 : r}`;
};

// Axes at the minimum corner of the frame box, with the box edges and mm labels.
function axesLayer(frame, size) {
  const g = new Group();
  g.name = 'axes';
  const min = frame.min;
  const max = frame.max;
  const ext = new Vector3().subVectors(max, min);
  const axes = new AxesHelper(1);
  axes.scale.set(ext.x, ext.y, ext.z);
  axes.position.copy(min);
  g.add(axes);
  const edges = new LineSegments(
    new EdgesGeometry(new BoxGeometry(ext.x, ext.y, ext.z)),
    new LineBasicMaterial({ color: COLORS.region, transparent: true, opacity: 0.6 }),
  );
  edges.position.addVectors(min, max).multiplyScalar(0.5);
  g.add(edges);
  const hgt = size * 0.028;
  const off = size * 0.03;
  const put = (text, x, y, z, color) => {
    const s = textSprite(text, hgt, color);
    s.position.set(x, y, z);
    g.add(s);
  };
  put(`x ${fmtMm(min.x)}`, min.x, min.y - off, min.z - off, '#b3261e');
  put(`x ${fmtMm(max.x)} mm`, max.x, min.y - off, min.z - off, '#b3261e');
  put(`y ${fmtMm(max.y)} mm`, min.x - off, max.y, min.z - off, '#1f7a1f');
  put(`y ${fmtMm(min.y)}`, min.x - off, min.y + off, min.z - off, '#1f7a1f');
  put(`z ${fmtMm(max.z)} mm`, min.x - off, min.y - off, max.z, '#1a4fb3');
  put(`z ${fmtMm(min.z)}`, min.x - off, min.y - off, min.z + off, '#1a4fb3');
  return g;
}

function rotate(matrix, v) {
  if (!Array.isArray(matrix) || matrix.length !== 3 || !matrix.every(isVec3)) return v.slice();
  return [0, 1, 2].map((i) => matrix[i][0] * v[0] + matrix[i][1] * v[1] + matrix[i][2] * v[2]);
}

// Legs drawn at a reference pose: platform centre `center`, given orientation.
function robotLayer(robot, orientation, center) {
  const r = obj(robot);
  const legs = r && Array.isArray(r.legs) ? r.legs.filter((l) => obj(l) && isVec3(l.base) && isVec3(l.platform)) : [];
  if (legs.length === 0 || !center) return null;
  const R = obj(orientation) ? orientation.matrix : null;
  const base = legs.map((l) => l.base);
  const plat = legs.map((l) => {
    const w = rotate(R, l.platform);
    return [w[0] + center.x, w[1] + center.y, w[2] + center.z];
  });
  const g = new Group();
  g.name = 'robot';
  const seg = (pts, closed) => {
    const out = [];
    for (let i = 0; i < pts.length - (closed ? 0 : 1); i++) {
      const a = pts[i];
      const b = pts[(i + 1) % pts.length];
      out.push(...a, ...b);
    }
    return out;
  };
  const lines = (positions, color) => {
    const geo = new BufferGeometry();
    geo.setAttribute('position', new Float32BufferAttribute(positions, 3));
    return new LineSegments(geo, new LineBasicMaterial({ color }));
  };
  g.add(lines(seg(base, true), COLORS.robotBase));
  g.add(lines(seg(plat, true), COLORS.robotPlatform));
  const legPos = [];
  for (let i = 0; i < legs.length; i++) legPos.push(...base[i], ...plat[i]);
  g.add(lines(legPos, COLORS.robotLeg));
  g.userData.points = base.concat(plat);
  return g;
}

function showMessage(text) {
  const el = document.getElementById('view-msg');
  if (el) {
    el.textContent = text;
    el.hidden = false;
  }
}

function start() {
  const data = readData();
  wireDownload(data);
  window.__goughData = data;
  const canvas = document.getElementById('view');
  if (!canvas) throw new Error('the page has no <canvas id="view">');
  const wrap = canvas.parentElement;

  let renderer;
  try {
    renderer = new WebGLRenderer({ canvas, antialias: true });
  } catch (e) {
    showMessage('This browser cannot create a WebGL 2 context, so the 3D view is unavailable. The summary and slices below are complete.');
    window.__gough = { layers: {}, renderer: null, error: String(e && e.message ? e.message : e) };
    window.__goughReady = true;
    return;
  }
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(COLORS.background, 1);

  const scene = new Scene();
  const camera = new PerspectiveCamera(40, 1, 0.1, 1e5);
  camera.up.set(0, 0, 1);
  scene.add(camera);
  scene.add(new AmbientLight(0xffffff, 1.1));
  const headlight = new DirectionalLight(0xffffff, 1.9);
  headlight.position.set(0.4, 0.6, 1);
  camera.add(headlight);
  const toplight = new DirectionalLight(0xffffff, 0.6);
  toplight.position.set(0, 0, 1);
  scene.add(toplight);

  const ws = obj(data.workspace);
  const sing = obj(data.singularity);
  const msfs = obj(data.msfs);
  const wsBoxes = boxesOf(ws);
  const boundary = wsBoxes('boundary');
  const inner = wsBoxes('inner');
  const singular = boxesOf(sing)('boundary');

  const radius = msfs && obj(msfs.radius) && isNum(msfs.radius.lo) && msfs.radius.lo > 0 ? msfs.radius.lo : null;
  const center = msfs && isVec3(msfs.center) ? new Vector3(...msfs.center) : null;
  const touching = msfs && Array.isArray(msfs.touching_points) ? msfs.touching_points.filter(isVec3) : [];

  // Bounding box of the workspace, the ball and the touching points, for
  // framing, scale of markers and axes (the singular boxes only when there is
  // no workspace: they may reach far beyond it).
  const frame = new Box3();
  extendByBoxes(frame, boundary);
  extendByBoxes(frame, inner);
  if (frame.isEmpty()) extendByBoxes(frame, singular);
  if (center && radius) {
    frame.expandByPoint(center.clone().addScalar(-radius));
    frame.expandByPoint(center.clone().addScalar(radius));
  }
  for (const p of touching) frame.expandByPoint(new Vector3(...p));
  const region = Array.isArray(data.region) && isBox(data.region) ? data.region : null;
  if (frame.isEmpty() && region) extendByBoxes(frame, [region]);
  if (frame.isEmpty()) frame.set(new Vector3(-1, -1, -1), new Vector3(1, 1, 1));
  const dataFrame = frame.clone();
  const size = Math.max(dataFrame.getSize(new Vector3()).length(), 1e-6);
  const minBox = size * 1e-6;

  const layers = {};
  const zMin = dataFrame.min.z;
  const zSpan = Math.max(dataFrame.max.z - zMin, 1e-9);

  layers.wsBoundary = boundary.length
    ? boxLayer(
        'workspace boundary',
        boundary,
        new MeshLambertMaterial({ color: 0xffffff, transparent: true, opacity: 0.14, depthWrite: false }),
        (b, c) => rampColor(((b[4] + b[5]) / 2 - zMin) / zSpan, c),
        minBox,
      )
    : emptyLayer('workspace boundary');
  layers.wsBoundary.renderOrder = 2;

  layers.wsInner = inner.length
    ? boxLayer('workspace inner', inner, new MeshLambertMaterial({ color: COLORS.inner }), null, minBox)
    : emptyLayer('workspace inner');

  layers.singular = singular.length
    ? boxLayer('singular boxes', singular, new MeshLambertMaterial({ color: COLORS.singular }), null, minBox)
    : emptyLayer('singular boxes');

  if (center && radius) {
    const ball = new Mesh(
      new SphereGeometry(radius, 64, 40),
      new MeshPhongMaterial({ color: COLORS.ball, transparent: true, opacity: 0.38, depthWrite: false, shininess: 60 }),
    );
    ball.position.copy(center);
    ball.name = 'msfs ball';
    ball.renderOrder = 1;
    layers.msfs = ball;
  } else {
    layers.msfs = emptyLayer('msfs ball');
  }

  if (touching.length) {
    const g = new Group();
    g.name = 'touching points';
    const r = Math.max((radius || size * 0.1) * 0.045, size * 0.004);
    const geo = new SphereGeometry(r, 24, 16);
    const mat = new MeshLambertMaterial({ color: COLORS.points });
    const spokes = [];
    for (const p of touching) {
      const m = new Mesh(geo, mat);
      m.position.set(p[0], p[1], p[2]);
      g.add(m);
      if (center) spokes.push(center.x, center.y, center.z, p[0], p[1], p[2]);
    }
    if (center) {
      const c = new Mesh(new SphereGeometry(r * 0.6, 16, 12), new MeshBasicMaterial({ color: COLORS.ball }));
      c.position.copy(center);
      g.add(c);
      const geoL = new BufferGeometry();
      geoL.setAttribute('position', new Float32BufferAttribute(spokes, 3));
      g.add(new LineSegments(geoL, new LineBasicMaterial({ color: COLORS.points })));
    }
    layers.points = g;
  } else {
    layers.points = emptyLayer('touching points');
  }

  const robot = robotLayer(data.robot, data.orientation, center || dataFrame.getCenter(new Vector3()));
  layers.robot = robot || emptyLayer('robot');

  layers.axes = axesLayer(dataFrame, size);

  for (const layer of Object.values(layers)) scene.add(layer);

  // Camera: framed on the workspace and the ball.
  const target = frame.getCenter(new Vector3());
  const frameRadius = Math.max(frame.getSize(new Vector3()).length() / 2, 1e-6);
  camera.near = frameRadius / 200;
  camera.far = frameRadius * 40;
  const controls = new OrbitControls(camera, canvas);
  controls.enableDamping = false;
  controls.screenSpacePanning = true;

  const views = {
    iso: new Vector3(1.0, -1.5, 0.85),
    top: new Vector3(0, -1e-3, 1),
    front: new Vector3(0, -1, 0),
    side: new Vector3(1, 0, 0),
  };
  // Room for the axis labels, which sit just outside the frame box.
  const fitBox = frame.clone().expandByScalar(size * 0.06);
  const corners = [];
  for (const x of [fitBox.min.x, fitBox.max.x])
    for (const y of [fitBox.min.y, fitBox.max.y]) for (const z of [fitBox.min.z, fitBox.max.z]) corners.push(new Vector3(x, y, z));

  // Looks at the frame box from direction `name` with the tightest camera
  // position that keeps every corner in view (solved exactly per axis: for a
  // fixed orientation the in-view conditions are linear in the position).
  function setView(name) {
    const dir = (views[name] || views.iso).clone().normalize();
    const right = new Vector3().crossVectors(camera.up, dir).normalize();
    const up = new Vector3().crossVectors(dir, right);
    const margin = 0.96;
    const tanV = Math.tan((camera.fov * Math.PI) / 360) * margin;
    const tanH = tanV * Math.max(camera.aspect, 1e-3);
    const solve = (axis, t) => {
      let a = -Infinity;
      let b = -Infinity;
      for (const q of corners) {
        const r = q.dot(axis);
        const d = q.dot(dir);
        a = Math.max(a, r + d * t);
        b = Math.max(b, -r + d * t);
      }
      return { offset: (a - b) / 2, depth: (a + b) / (2 * t) };
    };
    const h = solve(right, tanH);
    const v = solve(up, tanV);
    let depth = Math.max(h.depth, v.depth);
    // Never closer than just outside the box (degenerate, very flat data).
    for (const q of corners) depth = Math.max(depth, q.dot(dir) + frameRadius * 0.05);
    const pos = new Vector3().addScaledVector(right, h.offset).addScaledVector(up, v.offset).addScaledVector(dir, depth);
    const centerDepth = target.dot(dir);
    camera.position.copy(pos);
    controls.target.copy(pos).addScaledVector(dir, -(depth - centerDepth));
    camera.updateProjectionMatrix();
    controls.update();
    requestRender();
  }

  let pending = false;
  let firstFrame = true;
  function frameNow() {
    pending = false;
    renderer.render(scene, camera);
    if (firstFrame) {
      firstFrame = false;
      requestAnimationFrame(() => {
        window.__goughReady = true;
      });
    }
  }
  function requestRender() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(frameNow);
    }
  }
  controls.addEventListener('change', requestRender);

  function resize() {
    const w = Math.max(1, wrap.clientWidth);
    const h = Math.max(1, wrap.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    requestRender();
  }

  const toggles = {
    'toggle-ws-boundary': 'wsBoundary',
    'toggle-ws-inner': 'wsInner',
    'toggle-singular': 'singular',
    'toggle-msfs': 'msfs',
    'toggle-points': 'points',
    'toggle-robot': 'robot',
    'toggle-axes': 'axes',
  };
  for (const [id, key] of Object.entries(toggles)) {
    const box = document.getElementById(id);
    const layer = layers[key];
    if (!box) continue;
    if (layer.userData.empty) {
      box.checked = false;
      box.disabled = true;
    }
    layer.visible = box.checked;
    box.addEventListener('change', () => {
      layer.visible = box.checked;
      requestRender();
    });
  }

  for (const btn of document.querySelectorAll('[data-view]')) {
    btn.addEventListener('click', () => setView(btn.getAttribute('data-view')));
  }

  resize();
  setView('iso');
  if (typeof ResizeObserver === 'function') new ResizeObserver(resize).observe(wrap);
  else window.addEventListener('resize', resize);

  window.__gough = { layers, renderer, scene, camera, controls, render: requestRender, setView };
}

try {
  start();
} catch (e) {
  showMessage(`The 3D view could not be built: ${e && e.message ? e.message : e}`);
  throw e;
}
