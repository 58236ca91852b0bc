"""The viewer's page: HTML template and the script that draws and animates the scene.

Split from :mod:`ompl_exact.viewer` (which fills ``@@MARKERS@@`` in :data:`HTML_TEMPLATE` and
inlines :data:`APP_JS` and three.js). The script reads the JSON data block written by
:func:`ompl_exact.viewer.write_html`: meshes, placements, camera bounds, and optionally a start
frame, highlighted bodies and a per-frame plot drawn under the scrub bar.
"""

__all__ = ["HTML_TEMPLATE", "APP_JS"]

HTML_TEMPLATE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>@@TITLE@@</title>
<style>
  html, body { margin: 0; height: 100%; overflow: hidden; background: #eef0f3;
    font: 13px/1.35 system-ui, sans-serif; color: #222; }
  #view { position: absolute; inset: 0; }
  #overlay { position: absolute; top: 8px; left: 8px; max-width: 45%; max-height: 60%; overflow: auto;
    background: rgba(255,255,255,0.85); border-radius: 6px; padding: 6px 10px; }
  #overlay h1 { font-size: 14px; margin: 0 0 4px 0; }
  #info { margin: 0; font: 12px/1.3 ui-monospace, monospace; white-space: pre-wrap; }
  #help { color: #666; font-size: 11px; margin-top: 4px; }
  #bar { position: absolute; left: 8px; right: 8px; bottom: 8px; display: flex; flex-wrap: wrap; gap: 4px 10px;
    align-items: center; background: rgba(255,255,255,0.85); border-radius: 6px; padding: 6px 10px; }
  #slider { flex: 1; }
  #play { width: 5.5em; }
  #counter { font-variant-numeric: tabular-nums; min-width: 9em; text-align: right; }
  #error { color: #a00; white-space: pre-wrap; }
  #plot { flex-basis: 100%; height: 56px; font-size: 11px; color: #555; }
  #plot svg { width: 100%; height: 44px; display: block; }
</style>
</head>
<body>
<div id="view"></div>
<div id="overlay">
  <h1>@@TITLE@@</h1>
  <pre id="info"@@INFO_HIDDEN@@>@@INFO@@</pre>
  <div id="help">drag: orbit &middot; right-drag / shift-drag: pan &middot; wheel: zoom &middot;
    space: play/pause &middot; &larr;/&rarr;: step</div>
  <div id="error" hidden></div>
</div>
<div id="bar">
  <button id="play" type="button">Pause</button>
  <input id="slider" type="range" min="0" max="0" step="1" value="0" aria-label="frame">
  <span id="counter"></span>
  <div id="plot" hidden><svg viewBox="0 0 1000 100" preserveAspectRatio="none"><polyline id="curve"
    fill="none" stroke="#1b6ac9" stroke-width="2" vector-effect="non-scaling-stroke"/><line id="cursor" y1="0"
    y2="100" stroke="#d22" stroke-width="2" vector-effect="non-scaling-stroke"/></svg><span
    id="plot-label"></span></div>
</div>
<script type="application/json" id="ompl-data">@@DATA@@</script>
<script>@@THREE@@</script>
<script type="module">@@APP@@</script>
</body>
</html>
"""

APP_JS = r"""
const errorBox = document.getElementById('error');
function showError(msg) { errorBox.hidden = false; errorBox.textContent += msg + '\n'; }
window.addEventListener('error', (e) => { if (!(e.error && e.error.omplShown)) showError('error: ' + e.message); });

function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

const data = JSON.parse(document.getElementById('ompl-data').textContent);
const T = data.nFrames;
const staticP = decode(data.staticPlacements, Float32Array);
const dynamicP = decode(data.dynamicPlacements, Float32Array);

let renderer;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true });
} catch (e) {
  showError('WebGL is not available in this browser: ' + e.message);
  e.omplShown = true;  // stop here, without reporting the error twice
  throw e;
}
renderer.setPixelRatio(window.devicePixelRatio);
document.getElementById('view').appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0xeef0f3);

// Scene extent (metres) over the whole path, computed in Python.
const b = data.bounds || [-1, -1, -1, 1, 1, 1];
const center = new THREE.Vector3((b[0] + b[3]) / 2, (b[1] + b[4]) / 2, (b[2] + b[5]) / 2);
const radius = Math.max(0.5 * Math.hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]), 1e-3);

const camera = new THREE.PerspectiveCamera(45, 1, radius / 200, radius * 200);
camera.up.set(0, 0, 1);  // robotics convention: z is up
const dist = 1.15 * radius / Math.sin((45 / 2) * Math.PI / 180);
const dir = new THREE.Vector3(1.0, -1.3, 0.8).normalize();
camera.position.copy(center).addScaledVector(dir, dist);
scene.add(camera);

const controls = new THREE.OrbitControls(camera, renderer.domElement);
controls.target.copy(center);
controls.enableDamping = true;
controls.update();

// Sky/ground fill plus a headlight that follows the camera, so every face the user
// looks at is lit whatever the orbit.
const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8070, 1.6);
hemi.position.set(0, 0, 1);
scene.add(hemi);
const head = new THREE.DirectionalLight(0xffffff, 1.6);
head.position.set(0.3, 0.6, 1);
camera.add(head);
camera.add(head.target);
head.target.position.set(0, 0, -1);
const sun = new THREE.DirectionalLight(0xffffff, 0.8);
sun.position.set(1, 2, 5);
scene.add(sun);

// Ground grid in the xy plane with "nice" cell sizes, at z = 0 unless the scene is below.
{
  const span = Math.max(b[3] - b[0], b[4] - b[1], radius) * 1.5;
  const raw = span / 10, p10 = Math.pow(10, Math.floor(Math.log10(raw)));
  const cell = p10 * (raw <= p10 ? 1 : raw <= 2 * p10 ? 2 : raw <= 5 * p10 ? 5 : 10);  // 1-2-5 steps
  const n = 2 * Math.ceil(span / cell / 2);
  const grid = new THREE.GridHelper(n * cell, n, 0x9a9a9a, 0xcdd0d4);
  grid.rotation.x = Math.PI / 2;  // GridHelper lies in xz; rotate into xy
  grid.position.set(Math.round(center.x / cell) * cell, Math.round(center.y / cell) * cell,
                    Math.min(0, b[2]));
  scene.add(grid);
  const axes = new THREE.AxesHelper(Math.max(cell, radius * 0.15));
  axes.position.z = Math.min(0, b[2]);
  scene.add(axes);
}

const geometries = data.meshes.map((m) => {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(decode(m.vertices, Float32Array), 3));
  g.setIndex(new THREE.BufferAttribute(decode(m.index, m.indexType === 'u16' ? Uint16Array : Uint32Array), 1));
  g.computeVertexNormals();
  return g;
});

function setMatrix(mesh, arr, off) {
  mesh.matrix.set(arr[off], arr[off + 1], arr[off + 2], arr[off + 3],
                  arr[off + 4], arr[off + 5], arr[off + 6], arr[off + 7],
                  arr[off + 8], arr[off + 9], arr[off + 10], arr[off + 11],
                  0, 0, 0, 1);
  mesh.matrixWorldNeedsUpdate = true;
}

const dynamicMeshes = [];
for (const body of data.bodies) {
  const c = body.color;
  const mat = new THREE.MeshStandardMaterial({
    color: new THREE.Color().setRGB(c[0], c[1], c[2], THREE.SRGBColorSpace),
    roughness: 0.65, metalness: 0.05,
    // Flat shading: normals from screen-space derivatives, correct for any winding
    // and for meshes without smooth-normal information.
    flatShading: true, side: THREE.DoubleSide,
    transparent: body.opacity < 1, opacity: body.opacity, depthWrite: body.opacity >= 1,
  });
  if (body.highlight) { mat.color.setRGB(0.9, 0.08, 0.08, THREE.SRGBColorSpace); mat.emissive.setRGB(0.35, 0, 0);
                        mat.transparent = false; mat.opacity = 1; mat.depthWrite = true; }
  const mesh = new THREE.Mesh(geometries[body.mesh], mat);
  mesh.name = body.name;
  mesh.matrixAutoUpdate = false;  // placements are given as matrices
  if (body.static) setMatrix(mesh, staticP, 12 * body.slot);
  else dynamicMeshes[body.slot] = mesh;
  scene.add(mesh);
}

const slider = document.getElementById('slider');
const counter = document.getElementById('counter');
const playButton = document.getElementById('play');
slider.max = String(T - 1);

let frame = 0;       // integer frame index in [0, T)
let clock = 0;       // fractional frame position while playing
let playing = T > 1;
let shownFrame = -1;

// Optional per-frame curve under the scrub bar (e.g. the clearance bound), cursor at the frame.
const plotBox = document.getElementById('plot'), cursor = document.getElementById('cursor');
const plotX = (i) => (T > 1 ? 1000 * i / (T - 1) : 500);
if (data.plot) {
  const v = data.plot.values, lo = Math.min(...v), hi = Math.max(...v), span = hi > lo ? hi - lo : 1;
  document.getElementById('curve').setAttribute('points',
    v.map((y, i) => plotX(i).toFixed(1) + ',' + (95 - 90 * (y - lo) / span).toFixed(1)).join(' '));
  document.getElementById('plot-label').textContent = data.plot.label + ' (min ' + lo.toPrecision(3) +
    ', max ' + hi.toPrecision(3) + ')';
  plotBox.hidden = false;
}

function showFrame(f) {
  frame = Math.min(Math.max(f, 0), T - 1);
  if (frame === shownFrame) return;
  shownFrame = frame;
  const base = frame * data.nDynamic * 12;
  for (let j = 0; j < dynamicMeshes.length; j++) setMatrix(dynamicMeshes[j], dynamicP, base + 12 * j);
  slider.value = String(frame);
  counter.textContent = 'frame ' + (frame + 1) + ' / ' + T;
  if (data.plot) { cursor.setAttribute('x1', plotX(frame)); cursor.setAttribute('x2', plotX(frame)); }
}
function setPlaying(p) {
  playing = p && T > 1;
  playButton.textContent = playing ? 'Pause' : 'Play';
  clock = frame;
}

playButton.addEventListener('click', () => setPlaying(!playing));
slider.addEventListener('input', () => { setPlaying(false); showFrame(parseInt(slider.value, 10)); });
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
  if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); }
  else if (e.key === 'ArrowRight') { e.preventDefault(); setPlaying(false); showFrame(frame + 1); }
  else if (e.key === 'ArrowLeft') { e.preventDefault(); setPlaying(false); showFrame(frame - 1); }
  else if (e.key === 'Home') { setPlaying(false); showFrame(0); }
  else if (e.key === 'End') { setPlaying(false); showFrame(T - 1); }
});
// The space bar must not also "click" the focused button (that would toggle twice).
playButton.addEventListener('keydown', (e) => { if (e.code === 'Space') e.preventDefault(); });
playButton.addEventListener('keyup', (e) => { if (e.code === 'Space') e.preventDefault(); });

// #frame=K (1-based, as displayed) opens paused at frame K.
const m = /(?:^#|&)frame=(\d+)/.exec(window.location.hash);
// Otherwise a start frame given by the page (a collision witness) opens paused.
if (m) { showFrame(parseInt(m[1], 10) - 1); setPlaying(false); }
else if (data.startFrame !== null && data.startFrame !== undefined) { showFrame(data.startFrame); setPlaying(false); }
else { showFrame(0); setPlaying(playing); }

function resize() {
  const w = window.innerWidth, h = window.innerHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

let last = null;
renderer.setAnimationLoop((now) => {
  const dt = last === null ? 0 : Math.min((now - last) / 1000, 0.25);  // s; clamp after tab switches
  last = now;
  if (playing) {
    clock = (clock + dt * data.fps) % T;
    showFrame(Math.floor(clock));
  }
  controls.update();
  renderer.render(scene, camera);
});
"""
