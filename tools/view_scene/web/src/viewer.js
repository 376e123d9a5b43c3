// semslam view_scene page: reads window.SEMSLAM_SCENE (scene.js, written by the view_scene tool)
// and renders the mesh, points and trajectories with three.js. Classic script (IIFE bundle), so
// the page opens from file:// with no server.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

function decodeCloud(c) {
  const out = { n: c.n, positions: decode(c.positions, Float32Array) };
  if (c.colors) out.colors = decode(c.colors, Uint8Array);
  if (c.labels) out.labels = decode(c.labels, Uint16Array);
  if (c.confidences) out.confidences = decode(c.confidences, Uint8Array);
  if (c.instances) out.instances = decode(c.instances, Uint32Array);
  if (c.errors) out.errors = decode(c.errors, Float32Array);
  if (c.indices) out.indices = decode(c.indices, Uint32Array);
  return out;
}

function hashColor(id) {
  let h = (id * 2654435761) >>> 0;
  return [((h >>> 16) & 255) / 255, ((h >>> 8) & 255) / 255, (h & 255) / 255];
}

function heat(t) {  // t in [0,1]: blue -> cyan -> yellow -> red
  t = Math.min(1, Math.max(0, t));
  const r = Math.min(1, Math.max(0, 2 * t - 0.5)), g = Math.min(1, Math.max(0, t < 0.75 ? 2 * t : 4 - 4 * t));
  return [r, g, Math.min(1, Math.max(0, 1 - 2 * t))];
}

function main() {
  const scene0 = window.SEMSLAM_SCENE;
  if (!scene0) throw new Error('scene.js did not define SEMSLAM_SCENE');
  const errorMax = scene0.error_max_m || 0.05;
  const classes = new Map();  // id -> {name, rgb}
  for (const c of scene0.classes || []) classes.set(c.id, c);
  const mesh = scene0.mesh ? decodeCloud(scene0.mesh) : null;
  // The moving-camera stand-in (view_scene --moving_faces): drawn while the camera moves, the
  // full mesh once the view has been still for kStillMs.
  const moving = scene0.moving_mesh ? decodeCloud(scene0.moving_mesh) : null;
  const kStillMs = 150;
  const points = scene0.points ? decodeCloud(scene0.points) : null;

  const container = document.getElementById('view');
  // No multisampling (3x the frame time in software WebGL, docs/tools/view_scene.md "Frame rate");
  // the screenshot renders and reads the canvas in one task, so the buffer need not be preserved.
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: false });
  renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
  renderer.setSize(container.clientWidth, container.clientHeight);
  renderer.setClearColor(0x202020);
  container.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  // Lighting is baked into the vertex colours (one fixed sun, two-sided), so the meshes draw with an
  // unlit material: per-pixel lighting costs a fifth of the frame time in software WebGL.
  const sun = new THREE.Vector3(1, 2, 3).normalize();
  const kAmbient = 0.45, kDiffuse = 0.55;
  const camera = new THREE.PerspectiveCamera(50, container.clientWidth / container.clientHeight, 0.01, 1000);
  const up = new THREE.Vector3(...(scene0.up || [0, 0, 1])).normalize();
  camera.up.copy(up);  // before the controls: they orbit about the camera's up at construction
  const controls = new OrbitControls(camera, renderer.domElement);

  function colorOf(c, i, mode) {
    if (mode === 'class' && c.labels) {
      const k = classes.get(c.labels[i]);
      return k ? k.rgb.map((v) => v / 255) : hashColor(c.labels[i]);
    }
    if (mode === 'error' && c.errors) return heat(c.errors[i] / errorMax);
    if (mode === 'confidence' && c.confidences) return heat(c.confidences[i] / 255);
    if (mode === 'instance' && c.instances) return c.instances[i] === 0 ? [0.5, 0.5, 0.5] : hashColor(c.instances[i] + 7);
    if (c.colors) return [c.colors[3 * i] / 255, c.colors[3 * i + 1] / 255, c.colors[3 * i + 2] / 255];
    return [0.7, 0.7, 0.7];
  }
  function fillColors(c, attr, mode, normals) {
    for (let i = 0; i < c.n; ++i) {
      const rgb = colorOf(c, i, mode);
      const shade = normals
        ? kAmbient + kDiffuse * Math.abs(normals.getX(i) * sun.x + normals.getY(i) * sun.y + normals.getZ(i) * sun.z) : 1;
      attr.setXYZ(i, shade * rgb[0], shade * rgb[1], shade * rgb[2]);
    }
    attr.needsUpdate = true;
  }
  function fillMeshColors(object, c, mode) {
    const g = object.geometry;
    fillColors(c, g.getAttribute('color'), mode, g.getAttribute('normal'));
  }

  const hidden = new Set();
  let meshObject = null, movingObject = null, pointsObject = null;
  function addMesh(c) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(c.positions, 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * c.n), 3));
    g.setIndex(new THREE.BufferAttribute(c.indices.slice(), 1));
    g.computeVertexNormals();
    const object = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide }));
    scene.add(object);
    return object;
  }
  if (mesh) meshObject = addMesh(mesh);
  if (mesh && moving) {
    movingObject = addMesh(moving);
    movingObject.visible = false;
  }
  if (points) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(points.positions, 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * points.n), 3));
    pointsObject = new THREE.Points(g, new THREE.PointsMaterial({ size: 3, sizeAttenuation: false, vertexColors: true }));
    scene.add(pointsObject);
  }
  function hideFaces(object, c) {  // a face goes with its first vertex's class
    if (!object || !c.labels) return;
    const src = c.indices, keep = [];
    for (let f = 0; f < src.length; f += 3)
      if (!hidden.has(c.labels[src[f]])) keep.push(src[f], src[f + 1], src[f + 2]);
    object.geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(keep), 1));
  }
  function applyVisibility() {  // faces (and points) of hidden classes are left out
    hideFaces(meshObject, mesh);
    hideFaces(movingObject, moving);
    if (pointsObject && points.labels) {
      const keep = [];
      for (let i = 0; i < points.n; ++i) if (!hidden.has(points.labels[i])) keep.push(i);
      pointsObject.geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(keep), 1));
    }
    render();
  }
  function setMode(mode) {
    const summary = document.getElementById('summary');
    summary.textContent = mode === 'error' ? (mesh && mesh.errors
      ? `error to GT: blue 0 -> red ${(errorMax * 1000).toFixed(0)} mm (eval_completeness)` : 'no --eval given') : '';
    if (meshObject) fillMeshColors(meshObject, mesh, mode);
    if (movingObject) fillMeshColors(movingObject, moving, mode);
    if (pointsObject) fillColors(points, pointsObject.geometry.getAttribute('color'), mode);
    render();
  }

  for (const t of scene0.trajectories || []) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(t.positions), 3));
    scene.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: t.color })));
  }

  // Bounds and camera presets.
  const box = new THREE.Box3();
  for (const o of [meshObject, pointsObject]) if (o) box.expandByObject(o);
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  const center = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
  const radius = Math.max(size.length() / 2, 1e-3);

  // Camera frustums along each trajectory (the poses scene.js samples): a pyramid from the camera
  // centre to a 4:3 rectangle 1/25 of the scene's radius ahead (camera z forward, y down).
  for (const t of scene0.trajectories || []) {
    const d = radius / 25, w = 0.66 * d, h = 0.5 * d, v = [];
    for (const f of t.frustums || []) {
      const c = new THREE.Vector3(f[0], f[1], f[2]);
      const q = new THREE.Quaternion(f[4], f[5], f[6], f[3]);
      const k = [[-w, -h, d], [w, -h, d], [w, h, d], [-w, h, d]].map((p) => new THREE.Vector3(...p).applyQuaternion(q).add(c));
      for (let i = 0; i < 4; ++i) v.push(c, k[i], k[i], k[(i + 1) % 4]);
    }
    if (v.length === 0) continue;
    const g = new THREE.BufferGeometry().setFromPoints(v);
    scene.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: t.color })));
  }

  // Object boxes (objects.json): edges in the class colour, listed beside the classes.
  const objectList = document.getElementById('objects');
  for (const o of scene0.objects || []) {
    const rgb = o.rgb ? o.rgb.map((x) => x / 255) : hashColor(o.id + 11);
    const cy = Math.cos(o.yaw), sy = Math.sin(o.yaw), corners = [];
    for (const [a, b, z] of [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]) {
      const x = 0.5 * a * o.size[0], y = 0.5 * b * o.size[1];
      corners.push(new THREE.Vector3(o.center[0] + cy * x - sy * y, o.center[1] + sy * x + cy * y, o.center[2] + 0.5 * z * o.size[2]));
    }
    const edges = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]];
    const g = new THREE.BufferGeometry().setFromPoints(edges.flatMap(([i, j]) => [corners[i], corners[j]]));
    scene.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: new THREE.Color(...rgb) })));
    const row = document.createElement('div');
    row.className = 'row';
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = `rgb(${rgb.map((x) => Math.round(255 * x)).join(',')})`;
    row.append(sw, document.createTextNode(` ${o.id}: ${o.class} ${o.score.toFixed(2)}${o.dynamic ? ' (dynamic)' : ''}`));
    objectList.appendChild(row);
  }
  if (!(scene0.objects || []).length) objectList.textContent = 'no --objects';
  camera.near = radius / 100;
  camera.far = radius * 100;
  function preset(name) {
    const dist = radius / Math.tan((camera.fov * Math.PI) / 360) * 1.1;
    let dir;
    if (name === 'top') {
      dir = up.clone();
      const north = new THREE.Vector3(0, 1, 0).projectOnPlane(up);  // image up when looking down
      camera.up.copy(north.lengthSq() > 1e-6 ? north.normalize() : new THREE.Vector3(1, 0, 0));
    } else {
      camera.up.copy(up);
      const front = Math.abs(up.z) > 0.5 ? new THREE.Vector3(0, -1, 0) : new THREE.Vector3(0, 0, 1);
      dir = name === 'front' ? front : front.clone().add(up.clone().multiplyScalar(0.6)).normalize();
    }
    camera.position.copy(center).addScaledVector(dir, dist);
    controls.target.copy(center);
    camera.updateProjectionMatrix();
    controls.update();
    render();
  }

  // Legend: colour, name, count and a visibility toggle per class.
  const legend = document.getElementById('legend');
  const counts = new Map();
  const labelled = mesh && mesh.labels ? mesh : points && points.labels ? points : null;
  if (labelled) for (let i = 0; i < labelled.n; ++i) counts.set(labelled.labels[i], (counts.get(labelled.labels[i]) || 0) + 1);
  for (const id of [...counts.keys()].sort((a, b) => a - b)) {
    const k = classes.get(id);
    const rgb = k ? k.rgb : hashColor(id).map((v) => Math.round(v * 255));
    const row = document.createElement('label');
    row.className = 'row';
    const box2 = document.createElement('input');
    box2.type = 'checkbox';
    box2.checked = true;
    box2.dataset.classId = String(id);
    box2.addEventListener('change', () => { if (box2.checked) hidden.delete(id); else hidden.add(id); applyVisibility(); });
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = `rgb(${rgb[0]},${rgb[1]},${rgb[2]})`;
    row.append(box2, sw, document.createTextNode(` ${k ? k.name : 'class ' + id} (${id}): ${counts.get(id)}`));
    legend.appendChild(row);
  }
  if (!labelled) legend.textContent = 'no class labels';

  // Picking: the nearest vertex of the clicked face (or the clicked point).
  const raycaster = new THREE.Raycaster();
  raycaster.params.Points.threshold = radius / 200;
  const info = document.getElementById('info');
  let measureFrom = null, measureLine = null;
  function measure(p) {  // shift-click: the first point, then the distance to the second
    if (!measureFrom) { measureFrom = p.clone(); info.textContent = 'distance: shift-click the second point'; return; }
    if (measureLine) scene.remove(measureLine);
    measureLine = new THREE.Line(new THREE.BufferGeometry().setFromPoints([measureFrom, p]),
      new THREE.LineBasicMaterial({ color: 0xffffff, depthTest: false }));
    scene.add(measureLine);
    info.textContent = `distance ${measureFrom.distanceTo(p).toFixed(3)} m`;
    measureFrom = null;
    render();
  }
  renderer.domElement.addEventListener('click', (ev) => {
    const r = renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hits = raycaster.intersectObjects([meshObject, pointsObject].filter((o) => o));
    if (hits.length === 0) { info.textContent = 'nothing under the cursor'; return; }
    const h = hits[0];
    if (ev.shiftKey) { measure(h.point); return; }
    let c, v;
    if (h.object === meshObject) {
      c = mesh;
      v = h.face.a;
      let best = Infinity;
      for (const k of [h.face.a, h.face.b, h.face.c]) {
        const d = new THREE.Vector3().fromBufferAttribute(meshObject.geometry.getAttribute('position'), k).distanceTo(h.point);
        if (d < best) { best = d; v = k; }
      }
    } else { c = points; v = h.index; }
    const p = h.point;
    const parts = [`x ${p.x.toFixed(3)} y ${p.y.toFixed(3)} z ${p.z.toFixed(3)} m`];
    if (c.labels) { const k = classes.get(c.labels[v]); parts.push(`class ${k ? k.name : ''} (${c.labels[v]})`); }
    if (c.confidences) parts.push(`confidence ${(c.confidences[v] / 255).toFixed(2)}`);
    if (c.instances) parts.push(`instance ${c.instances[v]}`);
    if (c.errors) parts.push(`error ${(c.errors[v] * 1000).toFixed(1)} mm`);
    info.textContent = parts.join(' | ');
  });

  // While the camera moves (the controls' start .. end, and kStillMs after) the stand-in is drawn.
  let cameraMoving = false, stillTimer = null;
  function render() {
    if (movingObject) {
      movingObject.visible = cameraMoving;
      meshObject.visible = !cameraMoving;
    }
    renderer.render(scene, camera);
  }
  controls.addEventListener('start', () => { clearTimeout(stillTimer); cameraMoving = true; });
  controls.addEventListener('change', render);
  controls.addEventListener('end', () => {
    clearTimeout(stillTimer);
    stillTimer = setTimeout(() => { cameraMoving = false; render(); }, kStillMs);
  });
  window.addEventListener('resize', () => {
    camera.aspect = container.clientWidth / container.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(container.clientWidth, container.clientHeight);
    render();
  });
  const modeSelect = document.getElementById('mode');
  modeSelect.addEventListener('change', () => setMode(modeSelect.value));
  for (const name of ['top', 'front', 'oblique'])
    document.getElementById('preset-' + name).addEventListener('click', () => preset(name));
  document.getElementById('screenshot').addEventListener('click', () => {
    render();
    const a = document.createElement('a');
    a.href = renderer.domElement.toDataURL('image/png');
    a.download = 'view_scene.png';
    a.click();
  });
  window.addEventListener('keydown', (ev) => {
    if (ev.key === 't') preset('top');
    else if (ev.key === 'f') preset('front');
    else if (ev.key === 'r') preset('oblique');
  });

  // URL hash parameters (links, tests): #mode=class&preset=top&hide=1,2&moving
  const params = new URLSearchParams(window.location.hash.slice(1));
  const mode = params.get('mode') || (labelled ? 'class' : 'rgb');
  for (const id of (params.get('hide') || '').split(',').filter((x) => x !== '')) {
    hidden.add(Number(id));
    const box3 = legend.querySelector(`input[data-class-id="${Number(id)}"]`);
    if (box3) box3.checked = false;
  }
  if (hidden.size > 0) applyVisibility();
  setMode(mode);
  modeSelect.value = mode;
  cameraMoving = params.has('moving');  // #moving: the view as drawn during a drag (tests, comparisons)
  preset(params.get('preset') || 'oblique');
  window.SEMSLAM_VIEW = { setMode, preset, hidden, applyVisibility, render, measure };
  document.title = 'view_scene: ready';
  // #bench=N: N frames orbiting the view as a drag does (the moving-camera mesh), then N of the still
  // view (the full mesh), each waited for (a 1-pixel readPixels, which blocks until the frame is
  // drawn; gl.finish does not in every implementation), timed with performance.now(); the frame
  // rates go into the title and the info bar (docs/tools/view_scene.md, "Frame rate").
  const benchFrames = Number(params.get('bench') || 0);
  if (benchFrames > 0) {
    const gl = renderer.getContext(), pixel = new Uint8Array(4);
    const framesPerSecond = (isMoving) => {
      cameraMoving = isMoving;
      for (let i = 0; i < 3; ++i) {  // untimed: the first frames compile shaders and upload buffers
        render();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      }
      const t0 = performance.now();
      for (let i = 0; i < benchFrames; ++i) {
        camera.position.sub(center).applyAxisAngle(up, (2 * Math.PI) / benchFrames).add(center);
        camera.lookAt(center);
        render();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      }
      return (1000 * benchFrames) / (performance.now() - t0);
    };
    const faces = (object) => (object ? object.geometry.index.count / 3 : 0);
    const movingFps = framesPerSecond(true), stillFps = framesPerSecond(false);
    const movingFaces = faces(movingObject || meshObject), stillFaces = faces(meshObject);
    document.title = `view_scene: fps moving ${movingFps.toFixed(1)} (${movingFaces} faces), still ` +
      `${stillFps.toFixed(1)} (${stillFaces} faces)`;
    info.textContent = `${benchFrames} frames each: ${movingFps.toFixed(1)} frames per second moving ` +
      `(${movingFaces} faces), ${stillFps.toFixed(1)} still (${stillFaces} faces)`;
    render();
  }
}

try {
  main();
} catch (e) {
  document.title = 'view_scene: error';
  const info = document.getElementById('info');
  if (info) info.textContent = 'error: ' + e.message;
  console.error(e);
}
