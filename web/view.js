// lieplan's 3D view of a plan or a scan (issue 14), drawn with three.js. build.rs copies this
// file into the crate's build output and src/report/view3d/page.rs inlines it into
// report.html with three.js itself, so the page works from file:// with no network.
//
// The data (src/report/view3d/mod.rs, `ViewData`) is in mm, s and deg; the viewer does no
// kinematics: the arm is drawn between the link points computed in Rust.
import * as THREE from 'three';
import { OrbitControls } from './OrbitControls.js';

const AXIS_COLOURS = [0xd62728, 0x2ca02c, 0x1f77b4];
const PHASE_COLOURS = { scan: '#1f77b4', retract: '#ff7f0e', transit: '#7f7f7f', approach: '#2ca02c' };

function vec(a, i) {
  return new THREE.Vector3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
}

function quat(a, i) {
  return new THREE.Quaternion(a[4 * i], a[4 * i + 1], a[4 * i + 2], a[4 * i + 3]);
}

// Red (fast) to blue (slow).
function speedColour(v, vmax) {
  const x = vmax > 0 ? Math.min(Math.max(v / vmax, 0), 1) : 0;
  return new THREE.Color().setHSL(0.66 * (1 - x), 0.9, 0.45);
}

function line(points, colour, colours) {
  const g = new THREE.BufferGeometry().setFromPoints(points);
  if (colours) {
    g.setAttribute('color', new THREE.Float32BufferAttribute(colours, 3));
  }
  const m = new THREE.LineBasicMaterial(colours ? { vertexColors: true } : { color: colour });
  return new THREE.Line(g, m);
}

// Triads (x red, y green, z blue; or all in one colour) at frames `every` apart.
function triads(data, qs, every, size, colour) {
  const pos = [];
  const col = [];
  const n = data.frames.k.length;
  const c = new THREE.Color();
  for (let i = 0; i < n; i += every) {
    const p = vec(data.frames.p_mm, i);
    const q = quat(qs, i);
    for (let a = 0; a < 3; a++) {
      const d = new THREE.Vector3(a === 0 ? 1 : 0, a === 1 ? 1 : 0, a === 2 ? 1 : 0)
        .applyQuaternion(q).multiplyScalar(size);
      pos.push(p.x, p.y, p.z, p.x + d.x, p.y + d.y, p.z + d.z);
      c.set(colour !== undefined ? colour : AXIS_COLOURS[a]);
      col.push(c.r, c.g, c.b, c.r, c.g, c.b);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  return new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: true }));
}

// A cylinder of unit height along y, placed between two points by `between`.
function link(radius, colour) {
  const m = new THREE.Mesh(
    new THREE.CylinderGeometry(radius, radius, 1, 16),
    new THREE.MeshStandardMaterial({ color: colour, metalness: 0.1, roughness: 0.6 }),
  );
  return m;
}

const UP = new THREE.Vector3(0, 1, 0);

function between(mesh, a, b) {
  const d = new THREE.Vector3().subVectors(b, a);
  const len = d.length();
  mesh.visible = len > 1e-6;
  if (!mesh.visible) return;
  mesh.position.copy(a).addScaledVector(d, 0.5);
  mesh.quaternion.setFromUnitVectors(UP, d.divideScalar(len));
  mesh.scale.set(1, len, 1);
}

function surfaceMesh(s) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(s.p_mm, 3));
  const idx = [];
  for (let r = 0; r + 1 < s.rows; r++) {
    for (let c = 0; c + 1 < s.columns; c++) {
      const a = r * s.columns + c;
      const b = a + s.columns;
      idx.push(a, b, a + 1, a + 1, b, b + 1);
    }
  }
  g.setIndex(idx);
  g.computeVertexNormals();
  return new THREE.Mesh(g, new THREE.MeshStandardMaterial({
    color: 0xb8c4d6, metalness: 0.2, roughness: 0.7, side: THREE.DoubleSide,
    transparent: true, opacity: 0.85,
  }));
}

function toggle(box, label, initial, onChange) {
  const l = document.createElement('label');
  const i = document.createElement('input');
  i.type = 'checkbox';
  i.checked = initial;
  i.addEventListener('change', () => onChange(i.checked));
  l.appendChild(i);
  l.appendChild(document.createTextNode(' ' + label));
  box.appendChild(l);
  return i;
}

export function start(data) {
  const root = document.getElementById('view3d');
  const box = root.querySelector('.v3-canvas');
  const f = data.frames;
  const n = f.k.length;
  const width = box.clientWidth || 1000;
  const height = Math.round(Math.min(600, Math.max(360, width * 0.56)));
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setSize(width, height);
  box.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf6f7f9);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x556070, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, -1, 2);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, width / height, 1, 1e7);
  camera.up.set(0, 0, 1);

  // the part frame turns with the rotary; the cell frame holds the arm and the track
  const part = new THREE.Group();
  part.matrixAutoUpdate = false;
  scene.add(part);
  const cell = new THREE.Group();
  scene.add(cell);

  const bounds = new THREE.Box3();
  const grow = (a) => { for (let i = 0; 3 * i < a.length; i++) bounds.expandByPoint(vec(a, i)); };
  grow(data.path.p_mm);
  grow(data.curve_mm);
  grow(data.points_mm);
  if (data.surface) grow(data.surface.p_mm);
  if (f.arm_mm) grow(f.arm_mm);
  const size = Math.max(bounds.getSize(new THREE.Vector3()).length(), 1);
  const centre = bounds.getCenter(new THREE.Vector3());
  const triadSize = size * 0.03;

  // the scene
  if (data.curve_mm.length) {
    const pts = [];
    for (let i = 0; 3 * i < data.curve_mm.length; i++) pts.push(vec(data.curve_mm, i));
    part.add(line(pts, 0x999999));
  }
  let measured = null;
  if (data.points_mm.length) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(data.points_mm, 3));
    measured = new THREE.Points(g, new THREE.PointsMaterial({ color: 0x333333, size: 2.5, sizeAttenuation: false }));
    part.add(measured);
  }
  if (data.surface) part.add(surfaceMesh(data.surface));
  {
    const pts = [];
    const col = [];
    for (let i = 0; 3 * i < data.path.p_mm.length; i++) {
      pts.push(vec(data.path.p_mm, i));
      const c = speedColour(data.path.v_mm_s[i], data.speed_max_mm_s);
      col.push(c.r, c.g, c.b);
    }
    part.add(line(pts, 0, col));
  }
  const every = Math.max(1, Math.round(n / 40));
  const frames = triads(data, f.q_xyzw, every, triadSize);
  part.add(frames);
  const rivals = f.rivals_q_xyzw.map((qs, i) => {
    const t = triads(data, qs, every, triadSize * 1.2, data.method_colours[i + 1] || '#ff7f0e');
    part.add(t);
    return t;
  });

  // the tool now: a triad, a ball and the beam
  const tool = new THREE.Group();
  for (let a = 0; a < 3; a++) {
    const d = new THREE.Vector3(a === 0 ? 1 : 0, a === 1 ? 1 : 0, a === 2 ? 1 : 0);
    tool.add(line([new THREE.Vector3(), d.multiplyScalar(triadSize * 2.5)], AXIS_COLOURS[a]));
  }
  tool.add(new THREE.Mesh(new THREE.SphereGeometry(triadSize * 0.3, 16, 12),
    new THREE.MeshStandardMaterial({ color: 0x111111 })));
  if (data.standoff_mm) {
    const beam = line([new THREE.Vector3(), new THREE.Vector3(0, 0, data.standoff_mm)], 0xe6007e);
    tool.add(beam);
  }
  part.add(tool);

  // the rotary: a disc on its axis that turns with the blade
  if (data.rotary) {
    const a = new THREE.Vector3(...data.rotary.axis).normalize();
    const c = new THREE.Vector3(...data.rotary.point_mm);
    const disc = new THREE.Mesh(new THREE.CylinderGeometry(size * 0.12, size * 0.12, size * 0.015, 32),
      new THREE.MeshStandardMaterial({ color: 0x8c6d46 }));
    disc.quaternion.setFromUnitVectors(UP, a);
    disc.position.copy(c);
    part.add(disc);
    cell.add(line([c.clone().addScaledVector(a, -size * 0.3), c.clone().addScaledVector(a, size * 0.3)], 0x8c6d46));
  }

  // the arm
  const arm = [];
  let carriage = null;
  if (f.arm_mm) {
    const r = size * 0.012;
    const radii = [2.2, 1.8, 1.6, 1.3, 1.3, 0.9, 0.5];
    const colours = [0x444444, 0xf08c00, 0xf08c00, 0xf08c00, 0xf08c00, 0x777777, 0x333333];
    for (let i = 0; i < 7; i++) {
      const m = link(r * radii[i], colours[i]);
      cell.add(m);
      arm.push(m);
    }
    const joints = [1, 2, 3, 5].map(() => {
      const b = new THREE.Mesh(new THREE.BoxGeometry(r * 4, r * 4, r * 4),
        new THREE.MeshStandardMaterial({ color: 0x555555 }));
      cell.add(b);
      return b;
    });
    arm.joints = joints;
    carriage = new THREE.Mesh(new THREE.BoxGeometry(r * 8, r * 8, r * 2),
      new THREE.MeshStandardMaterial({ color: 0x2f4f6f }));
    cell.add(carriage);
    if (data.track && f.track_mm) {
      const d = new THREE.Vector3(...data.track.direction).normalize();
      const zero = vec(f.arm_mm, 0).addScaledVector(d, -f.track_mm[0]);
      cell.add(line([zero.clone().addScaledVector(d, data.track.limits_mm[0]),
        zero.clone().addScaledVector(d, data.track.limits_mm[1])], 0x2f4f6f));
    }
  }

  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  camera.position.copy(centre).add(new THREE.Vector3(0.55, -0.95, 0.6).multiplyScalar(size));
  camera.near = size / 1000;
  camera.far = size * 100;
  camera.updateProjectionMatrix();
  controls.update();

  const render = () => renderer.render(scene, camera);
  controls.addEventListener('change', render);

  // the controls
  const slider = root.querySelector('.v3-slider');
  const play = root.querySelector('.v3-play');
  const speed = root.querySelector('.v3-speed');
  const readout = root.querySelector('.v3-readout');
  const toggles = root.querySelector('.v3-toggles');
  slider.max = String(Math.max(0, n - 1));
  if (measured) toggle(toggles, 'measured points', true, (on) => { measured.visible = on; render(); });
  toggle(toggles, `tool frames (${data.methods[0]})`, true, (on) => { frames.visible = on; render(); });
  rivals.forEach((t, i) => toggle(toggles, `${data.methods[i + 1]} frames`, true, (on) => { t.visible = on; render(); }));
  if (arm.length) toggle(toggles, 'arm', true, (on) => { arm.forEach((m) => { m.visible = on; }); arm.joints.forEach((m) => { m.visible = on; }); carriage.visible = on; render(); });

  const rotaryMatrix = (deg) => {
    if (!data.rotary) return new THREE.Matrix4();
    const a = new THREE.Vector3(...data.rotary.axis).normalize();
    const c = new THREE.Vector3(...data.rotary.point_mm);
    const m = new THREE.Matrix4().makeTranslation(c.x, c.y, c.z);
    m.multiply(new THREE.Matrix4().makeRotationAxis(a, (deg * Math.PI) / 180));
    m.multiply(new THREE.Matrix4().makeTranslation(-c.x, -c.y, -c.z));
    return m;
  };

  let current = 0;
  const fmt = (x, d) => Number(x).toFixed(d);
  function setFrame(i) {
    i = Math.max(0, Math.min(n - 1, Math.round(i)));
    current = i;
    slider.value = String(i);
    part.matrix.copy(rotaryMatrix(f.rotary_deg ? f.rotary_deg[i] : 0));
    part.matrixWorldNeedsUpdate = true;
    tool.position.copy(vec(f.p_mm, i));
    tool.quaternion.copy(quat(f.q_xyzw, i));
    if (arm.length) {
      const p = (j) => new THREE.Vector3(f.arm_mm[24 * i + 3 * j], f.arm_mm[24 * i + 3 * j + 1], f.arm_mm[24 * i + 3 * j + 2]);
      for (let j = 0; j < 7; j++) between(arm[j], p(j), p(j + 1));
      [1, 2, 3, 5].forEach((j, b) => { arm.joints[b].position.copy(p(j)); });
      carriage.position.copy(p(0));
    }
    let text = `tick ${f.k[i]} of ${data.ticks - 1} · t = ${fmt(f.t_s[i], 3)} s · ${fmt(f.v_mm_s[i], 1)} mm/s`;
    if (f.phase) text += ` · phase ${data.phases[f.phase[i]]} · line ${f.line[i]} (section ${f.section[i]})`;
    if (f.track_mm) text += ` · track ${fmt(f.track_mm[i], 1)} mm`;
    if (f.rotary_deg) text += ` · rotary ${fmt(f.rotary_deg[i], 2)}°`;
    if (f.joints_deg) {
      const q = f.joints_deg.slice(6 * i, 6 * i + 6).map((x, j) => `J${j + 1} ${fmt(x, 1)}°`);
      text += '\n' + q.join('  ');
    }
    readout.textContent = text;
    if (f.phase) readout.style.borderColor = PHASE_COLOURS[data.phases[f.phase[i]]] || '#ccc';
    render();
  }
  slider.addEventListener('input', () => { stop(); setFrame(Number(slider.value)); });

  // play: real time (×1) or ten times faster, on the frames' own times
  let playing = false;
  let clock = 0;
  let last = 0;
  function stop() { playing = false; play.textContent = '▶ play'; }
  function tick(now) {
    if (!playing) return;
    const dt = last ? (now - last) / 1000 : 0;
    last = now;
    clock += dt * Number(speed.value || 1);
    let i = current;
    while (i + 1 < n && f.t_s[i + 1] <= clock) i++;
    setFrame(i);
    if (i >= n - 1) { stop(); return; }
    requestAnimationFrame(tick);
  }
  play.addEventListener('click', () => {
    if (playing) { stop(); return; }
    if (current >= n - 1) setFrame(0);
    playing = true;
    play.textContent = '❚❚ pause';
    clock = f.t_s[current];
    last = 0;
    requestAnimationFrame(tick);
  });

  setFrame(0);
  window.lieplanView = { frames: n, setFrame, render, canvas: renderer.domElement };
  root.dataset.ready = '1';
  document.dispatchEvent(new Event('lieplan-view-ready'));
}
