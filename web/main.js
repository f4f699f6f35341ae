// The page of `sylva view`: the VDB map's voxel centres coloured by traversability (D4.4 Fig. 1
// viridis), the trajectory and the ground truth, and the grid as a height field; every layer
// switchable. Data: /api/scene.json, /api/points.bin (decimated by the server), /files/map/*.npy.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

// Control points of matplotlib's colour maps (as src/viz/colormap.cpp), t = 0, 1/8, ..., 1.
const MAPS = {
  viridis: [[68, 1, 84], [71, 45, 123], [59, 82, 139], [44, 114, 142], [33, 145, 140], [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]],
  magma: [[0, 0, 4], [29, 17, 71], [81, 18, 124], [131, 38, 129], [183, 55, 121], [229, 80, 100], [251, 135, 97], [254, 194, 135], [252, 253, 191]],
  cividis: [[0, 32, 81], [17, 54, 108], [60, 77, 110], [98, 100, 111], [127, 124, 117], [154, 148, 120], [187, 175, 113], [226, 203, 92], [253, 234, 69]],
};
function colour(map, t, out, k) {
  const lut = MAPS[map];
  t = Math.min(Math.max(Number.isFinite(t) ? t : 0, 0), 1) * (lut.length - 1);
  const i = Math.min(Math.floor(t), lut.length - 2), f = t - i;
  for (let c = 0; c < 3; ++c) out[k + c] = (lut[i][c] + f * (lut[i + 1][c] - lut[i][c])) / 255;
}

const status = document.getElementById('status');
THREE.ColorManagement.enabled = false;  // the colour maps' sRGB values pass through unchanged
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
renderer.setClearColor(0x18181c);
document.getElementById('view').appendChild(renderer.domElement);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(55, window.innerWidth / window.innerHeight, 0.1, 5000);
camera.up.set(0, 0, 1);  // the map is z up
const controls = new OrbitControls(camera, renderer.domElement);
const layers = {};
let pointData = null, pointCount = 0, stride = 5;

function render() { renderer.render(scene, camera); }
controls.addEventListener('change', render);
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  render();
});

function colourPoints(by) {
  const pts = layers.points;
  if (!pts) return;
  const col = pts.geometry.getAttribute('color');
  let zmin = Infinity, zmax = -Infinity;
  for (let i = 0; i < pointCount; ++i) { const z = pointData[i * stride + 2]; zmin = Math.min(zmin, z); zmax = Math.max(zmax, z); }
  for (let i = 0; i < pointCount; ++i) {
    const d = pointData.subarray(i * stride, i * stride + stride);
    if (by === 'trav') colour('viridis', d[3], col.array, i * 3);
    else if (by === 'occ') colour('magma', (d[4] - 0.5) * 2, col.array, i * 3);
    else colour('cividis', (d[2] - zmin) / Math.max(zmax - zmin, 1e-6), col.array, i * 3);
  }
  col.needsUpdate = true;
}

// A path as a line through its poses and a dot at each (a standing robot is still visible).
function path(points, hex) {
  const g = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
  const group = new THREE.Group();
  group.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: hex })));
  group.add(new THREE.Points(g, new THREE.PointsMaterial({ color: hex, size: 6, sizeAttenuation: false })));
  return group;
}

// NumPy .npy v1 (float32 or uint8, C order) -> Float32Array.
function parseNpy(buf) {
  const b = new Uint8Array(buf), hlen = b[8] | (b[9] << 8);
  const header = new TextDecoder().decode(b.subarray(10, 10 + hlen));
  const off = 10 + hlen;
  if (header.includes("'<f4'")) return new Float32Array(buf.slice(off));
  if (header.includes("'|u1'")) return Float32Array.from(b.subarray(off));
  throw new Error('unsupported .npy: ' + header);
}

async function heightField(grid, name) {
  const res = await fetch('/files/map/' + name + '.npy');
  if (!res.ok) throw new Error('grid layer ' + name + ': HTTP ' + res.status);
  const v = parseNpy(await res.arrayBuffer());
  const { rows, cols, origin_x, origin_y, resolution } = grid;
  let lo = Infinity, hi = -Infinity;
  for (const x of v) if (Number.isFinite(x)) { lo = Math.min(lo, x); hi = Math.max(hi, x); }
  const pos = new Float32Array(rows * cols * 3), col = new Float32Array(rows * cols * 3), index = [];
  for (let r = 0; r < rows; ++r)
    for (let c = 0; c < cols; ++c) {
      const k = r * cols + c, z = v[k];
      pos.set([origin_x + (c + 0.5) * resolution, origin_y + (r + 0.5) * resolution, Number.isFinite(z) ? z : 0], k * 3);
      colour('cividis', (z - lo) / Math.max(hi - lo, 1e-6), col, k * 3);
    }
  for (let r = 0; r + 1 < rows; ++r)  // two triangles per quad of observed cells
    for (let c = 0; c + 1 < cols; ++c) {
      const a = r * cols + c, b = a + 1, d = a + cols, e = d + 1;
      if ([a, b, d, e].every((i) => Number.isFinite(v[i]))) index.push(a, b, e, a, e, d);
    }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.setIndex(index);
  const mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide, transparent: true, opacity: 0.85 }));
  mesh.matrixAutoUpdate = false;  // truth's world frame -> the map's (estimate) frame
  mesh.matrix.set(...grid.transform);
  return { mesh, cells: index.length / 6 };
}

async function setGridLayer(grid, name) {
  if (layers.grid) { scene.remove(layers.grid); layers.grid.geometry.dispose(); }
  const { mesh, cells } = await heightField(grid, name);
  layers.grid = mesh;
  mesh.visible = document.getElementById('layer-grid').checked;
  scene.add(mesh);
  render();
  return cells;
}

async function main() {
  const meta = await (await fetch('/api/scene.json')).json();
  const lines = [meta.dir];
  const box = new THREE.Box3();
  if (meta.points) {
    pointData = new Float32Array(await (await fetch('/api/points.bin')).arrayBuffer());
    stride = meta.points.stride;
    pointCount = pointData.length / stride;
    const pos = new Float32Array(pointCount * 3);
    for (let i = 0; i < pointCount; ++i) pos.set(pointData.subarray(i * stride, i * stride + 3), i * 3);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(pointCount * 3), 3));
    layers.points = new THREE.Points(g, new THREE.PointsMaterial({ size: Math.max(meta.points.cell_m, 0.1) * 1.2, vertexColors: true }));
    scene.add(layers.points);
    colourPoints('trav');
    g.computeBoundingBox();
    box.union(g.boundingBox);
    lines.push(`${pointCount} of ${meta.points.total} voxels` + (pointCount < meta.points.total ? ` (1 per ${meta.points.cell_m.toFixed(2)} m cell)` : ''));
  }
  if (meta.trajectory) { layers.trajectory = path(meta.trajectory, 0xffffff); scene.add(layers.trajectory); lines.push(`${meta.trajectory.length} poses`); }
  if (meta.truth) { layers.truth = path(meta.truth, 0xff4040); scene.add(layers.truth); }
  const select = document.getElementById('grid-layer');
  if (meta.grid) {
    for (const name of meta.grid.layers) select.add(new Option(name, name));
    const cells = await setGridLayer(meta.grid, meta.grid.layers[0]);
    lines.push(`grid ${meta.grid.rows} x ${meta.grid.cols} at ${meta.grid.resolution} m, ${cells} quads`);
    if (box.isEmpty()) box.setFromObject(layers.grid);
    select.addEventListener('change', () => setGridLayer(meta.grid, select.value));
  }
  for (const [id, key] of [['layer-points', 'points'], ['layer-trajectory', 'trajectory'], ['layer-truth', 'truth'], ['layer-grid', 'grid']]) {
    const el = document.getElementById(id);
    if (!layers[key]) { el.disabled = true; el.checked = false; }
    el.addEventListener('change', () => { if (layers[key]) { layers[key].visible = el.checked; render(); } });
  }
  document.getElementById('colour-by').addEventListener('change', (e) => { colourPoints(e.target.value); render(); });
  const c = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3()).length() || 10;
  controls.target.copy(c);
  camera.position.set(c.x - 0.2 * size, c.y - 0.6 * size, c.z + 0.5 * size);
  camera.far = size * 10;
  camera.updateProjectionMatrix();
  controls.update();
  render();
  status.textContent = lines.join('\n');
  document.body.dataset.ready = '1';  // for the browser test
}

main().catch((e) => { status.textContent = 'error: ' + e.message; document.body.dataset.ready = 'error'; console.error(e); });
