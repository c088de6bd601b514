// The replay page's script: reads the scene JSON embedded in the page (the format is
// documented in crates/replay/src/scene.rs), builds the three.js scene, and runs the
// controls and the displacement panel. No network: everything is in the page.
'use strict';

(function () {
  const data = JSON.parse(document.getElementById('scene').textContent);
  if (data.format !== 'multipoint-replay/1') {
    throw new Error('replay: unknown scene format ' + data.format);
  }

  // Colours (sRGB). The browser tests look for the robot's and the obstacles' colours at
  // the pixels where the camera projects them: keep them far apart in hue.
  const COLOR = {
    robot: 0xe07b39,
    collision: 0x2faa55,
    obstacle: 0x3a6fd8,
    point: 0xd0206a,
    pointMarker: 0x80103c,
    target: 0x555555,
    object: 0x7a4fc9,
    force: 0xc0392b,
    contact: 0xd4a017,
    revolute: 0xe8c000,
    prismatic: 0x00a0c0,
    background: 0xf4f4f2,
  };

  // ---- decoding ------------------------------------------------------------------
  function bytes(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }
  const f32 = (b64) => { const b = bytes(b64); return new Float32Array(b.buffer, 0, b.length / 4); };
  const u32 = (b64) => { const b = bytes(b64); return new Uint32Array(b.buffer, 0, b.length / 4); };

  function meshGeometry(m) {
    const q = bytes(m.positions);
    const u = new Uint16Array(q.buffer, 0, q.length / 2);
    const pos = new Float32Array(u.length);
    for (let i = 0; i < u.length; i++) {
      const k = i % 3;
      pos[i] = m.min[k] + (m.max[k] - m.min[k]) * (u[i] / 65535);
    }
    const ib = bytes(m.indices);
    const index = m.index_bytes === 2
      ? new Uint16Array(ib.buffer, 0, ib.length / 2)
      : new Uint32Array(ib.buffer, 0, ib.length / 4);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setIndex(new THREE.BufferAttribute(index, 1));
    return g;
  }

  const meshes = data.meshes.map(meshGeometry);
  const times = f32(data.frames.time);
  const poses = f32(data.frames.poses);
  const frameCount = data.frames.count;
  const extent = data.scales.extent;

  // ---- the three.js scene ----------------------------------------------------------
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: false });
  renderer.setPixelRatio(1);
  renderer.setClearColor(COLOR.background);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x808080, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(1, -2, 3);
  scene.add(sun);

  const camera = new THREE.PerspectiveCamera(40, 1, extent / 100, extent * 100);
  camera.up.set(0, 0, 1);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);

  function material(color, options) {
    return new THREE.MeshLambertMaterial(Object.assign({ color, flatShading: true }, options));
  }
  const robotMaterial = material(COLOR.robot);
  // Collision shapes are opaque (transparent ones cost a blended, sorted pass), and
  // pulled a little toward the camera so that they win over a visual shape they
  // coincide with (a link drawn from its collision shapes).
  const collisionMaterial = material(COLOR.collision, { polygonOffset: true, polygonOffsetFactor: -1, polygonOffsetUnits: -4 });
  const obstacleMaterial = material(COLOR.obstacle);

  function setPose(object, p, offset) {
    const i = offset || 0;
    object.position.set(p[i], p[i + 1], p[i + 2]);
    object.quaternion.set(p[i + 3], p[i + 4], p[i + 5], p[i + 6]);
  }

  // A shape as a mesh, in URDF conventions (cylinders and capsules along z).
  function shapeMesh(s, mat) {
    let g;
    switch (s.kind) {
      case 'box': g = new THREE.BoxGeometry(s.size[0], s.size[1], s.size[2]); break;
      case 'sphere': g = new THREE.SphereGeometry(s.radius, 24, 16); break;
      case 'cylinder': g = new THREE.CylinderGeometry(s.radius, s.radius, s.length, 24).rotateX(Math.PI / 2); break;
      case 'capsule': g = new THREE.CapsuleGeometry(s.radius, s.length, 8, 16).rotateX(Math.PI / 2); break;
      case 'mesh': g = meshes[s.mesh]; break;
      default: throw new Error('replay: unknown shape ' + s.kind);
    }
    const m = new THREE.Mesh(g, mat);
    setPose(m, s.origin);
    return m;
  }

  // A point surely covered by the shape when nothing else is in front of it: a
  // primitive's centre; a mesh's bounding-box centre (inside links that are not hollow).
  function shapeProbe(s) {
    const c = new THREE.Vector3();
    if (s.kind === 'mesh') {
      const m = data.meshes[s.mesh];
      c.set((m.min[0] + m.max[0]) / 2, (m.min[1] + m.max[1]) / 2, (m.min[2] + m.max[2]) / 2);
    }
    const o = s.origin;
    return c.applyQuaternion(new THREE.Quaternion(o[3], o[4], o[5], o[6])).add(new THREE.Vector3(o[0], o[1], o[2]));
  }

  // Frames, axes, the chosen points and their ellipsoids sit inside the links: drawn
  // over everything (after the opaque scene, in `order`) so that they show.
  function onTop(object, order) {
    object.traverse((o) => {
      if (o.material) { o.material.depthTest = false; o.material.transparent = true; }
      o.renderOrder = order || 10;
    });
    return object;
  }

  const layers = { meshes: [], collision: [], frames: [], ellipsoids: [], obstacles: [] };
  const links = data.links.map((link) => {
    const group = new THREE.Group();
    const visual = new THREE.Group();
    link.visual.forEach((s) => visual.add(shapeMesh(s, robotMaterial)));
    const collision = new THREE.Group();
    link.collision.forEach((s) => collision.add(shapeMesh(s, collisionMaterial)));
    const frame = onTop(new THREE.AxesHelper(extent * 0.08));
    group.add(visual, collision, frame);
    layers.meshes.push(visual);
    layers.collision.push(collision);
    layers.frames.push(frame);
    scene.add(group);
    return { group, probes: link.visual.map(shapeProbe) };
  });

  const obstacles = data.obstacles.map((o) => {
    const m = shapeMesh(o.shape, obstacleMaterial);
    scene.add(m);
    layers.obstacles.push(m);
    return m;
  });

  // A sweep's samples: per targeted point a cloud of its positions at every shown
  // sample's configuration, coloured by the selected metric (colours from the scene,
  // sRGB: the same map as the sweep's heatmaps). Unlit, fixed-size points.
  // sRGB bytes to the linear floats three.js works in (vertex colours are linear; the
  // renderer encodes its output back to sRGB): the sRGB transfer function, inverted.
  function linear(srgb) {
    const out = new Float32Array(srgb.length);
    for (let i = 0; i < srgb.length; i++) {
      const c = srgb[i] / 255;
      out[i] = c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
    }
    return out;
  }
  let cloud = null;
  if (data.cloud) {
    const c = data.cloud;
    const colors = c.metrics.map((m) => ({ bytes: bytes(m.colors), linear: null }));
    const material = new THREE.PointsMaterial({ size: 5, sizeAttenuation: false, vertexColors: true });
    const tracks = c.tracks.map((t) => {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(f32(t.positions), 3));
      g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * c.shown), 3));
      const points = new THREE.Points(g, material);
      scene.add(points);
      return { name: t.name, points };
    });
    layers.samples = tracks.map((t) => t.points);
    cloud = { data: c, colors, tracks, selected: -1, pointSize: material.size };
  }
  function selectMetric(k) {
    if (!cloud || k < 0 || k >= cloud.colors.length) return;
    const col = cloud.colors[k];
    if (!col.linear) col.linear = linear(col.bytes);
    cloud.tracks.forEach((t) => {
      const a = t.points.geometry.getAttribute('color');
      a.array.set(col.linear);
      a.needsUpdate = true;
    });
    cloud.selected = k;
    showCloudLegend();
    invalidate();
  }

  // The plane of a planar scenario, or the floor of a spatial one: a grid on z = 0.
  const cell = Math.pow(10, Math.floor(Math.log10(extent / 2)));
  const grid = new THREE.GridHelper(cell * 40, 40, 0x999999, 0xd4d4d4);
  grid.rotateX(Math.PI / 2);
  // Drawn first and without depth, so that it never hides what lies in its plane (a
  // planar sweep's samples) or below it.
  grid.material.depthWrite = false;
  grid.renderOrder = -1;
  scene.add(grid);

  // Joint axes (multipoint view), drawn with the frames.
  data.joints.forEach((j) => {
    const dir = new THREE.Vector3(j.axis[0], j.axis[1], j.axis[2]);
    const origin = new THREE.Vector3(j.origin[0], j.origin[1], j.origin[2]);
    const arrow = onTop(new THREE.ArrowHelper(dir, origin, extent * 0.15, COLOR[j.motion], extent * 0.03, extent * 0.015));
    scene.add(arrow);
    layers.frames.push(arrow);
  });

  // The chosen points: a dark marker, the C_true ellipsoid (translucent, over the
  // marker) and the target's (its principal ellipses), all drawn over the links (they sit
  // on or in them).
  const unitSphere = new THREE.SphereGeometry(1, 24, 12);
  // The target's ellipsoid as its three principal ellipses (a wire sphere costs
  // SwiftShader a thousand lines a frame).
  const unitCircle = new THREE.BufferGeometry().setFromPoints(
    Array.from({ length: 64 }, (_, k) => new THREE.Vector3(Math.cos(k * Math.PI / 32), Math.sin(k * Math.PI / 32), 0)));
  function principalEllipses(material) {
    const g = new THREE.Group();
    [[0, 0, 0], [Math.PI / 2, 0, 0], [0, Math.PI / 2, 0]].forEach((r) => {
      const loop = new THREE.LineLoop(unitCircle, material);
      loop.rotation.set(r[0], r[1], r[2]);
      g.add(loop);
    });
    return g;
  }
  const marker = new THREE.SphereGeometry(extent * 0.006, 16, 8);
  const objectMarker = new THREE.SphereGeometry(extent * 0.012, 16, 8);
  const POINT_STRIDE = 18;
  const points = data.points.map((p) => {
    const frames = f32(p.frames);
    const dot = onTop(new THREE.Mesh(marker, new THREE.MeshBasicMaterial({ color: COLOR.pointMarker })), 11);
    const truth = onTop(new THREE.Mesh(unitSphere, material(COLOR.point, { opacity: 0.5, depthWrite: false })), 12);
    const target = onTop(principalEllipses(new THREE.LineBasicMaterial({ color: COLOR.target })), 13);
    scene.add(dot, truth, target);
    layers.ellipsoids.push(truth, target);
    return { name: p.name, frames, dot, truth, target };
  });
  // A flat ellipsoid (a planar point, an untargeted axis) is drawn as a thin disc.
  const flat = extent * 1e-3;
  function placeEllipsoid(mesh, f, i, at) {
    if (Number.isNaN(f[i])) { mesh.visible = false; return; }
    mesh.visible = true;
    mesh.position.copy(at);
    mesh.quaternion.set(f[i], f[i + 1], f[i + 2], f[i + 3]);
    mesh.scale.set(Math.max(f[i + 4], flat), Math.max(f[i + 5], flat), Math.max(f[i + 6], flat));
  }

  // The object: its spring's rest frame, the contact point and the object's force on it.
  let object = null;
  if (data.object) {
    const rest = new THREE.AxesHelper(extent * 0.1);
    setPose(rest, data.object.rest);
    const contact = new THREE.Mesh(objectMarker, new THREE.MeshBasicMaterial({ color: COLOR.object }));
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 1, COLOR.object);
    scene.add(rest, contact, arrow);
    object = { contact, arrow, at: f32(data.object.contact), force: f32(data.object.force) };
  }

  // The obstacles' contact forces: a pool of arrows, as many shown as the frame has.
  let contacts = null;
  if (data.contacts) {
    contacts = { offsets: u32(data.contacts.offsets), arrows: f32(data.contacts.arrows), pool: [] };
  }
  function placeArrow(arrow, at, force) {
    const length = force.length() * data.scales.arrow_per_newton;
    if (!(length > 0)) { arrow.visible = false; return; }
    arrow.visible = true;
    arrow.position.copy(at);
    arrow.setDirection(force.clone().normalize());
    arrow.setLength(length, Math.min(length * 0.3, extent * 0.04), Math.min(length * 0.15, extent * 0.02));
  }

  // ---- frames ----------------------------------------------------------------------
  const slider = document.getElementById('time');
  const clock = document.getElementById('clock');
  slider.max = String(frameCount - 1);
  let current = 0;

  function showFrame(k) {
    current = Math.max(0, Math.min(frameCount - 1, k));
    const base = current * links.length * 7;
    links.forEach((l, i) => setPose(l.group, poses, base + 7 * i));
    const v = new THREE.Vector3();
    points.forEach((p) => {
      const i = current * POINT_STRIDE;
      const present = p.frames[i] > 0;
      p.dot.visible = present;
      p.truth.visible = present;
      p.target.visible = present;
      if (!present) return;
      v.set(p.frames[i + 1], p.frames[i + 2], p.frames[i + 3]);
      p.dot.position.copy(v);
      placeEllipsoid(p.truth, p.frames, i + 4, v);
      placeEllipsoid(p.target, p.frames, i + 11, v);
    });
    if (object) {
      const at = new THREE.Vector3().fromArray(object.at, 3 * current);
      object.contact.position.copy(at);
      placeArrow(object.arrow, at, new THREE.Vector3().fromArray(object.force, 3 * current));
    }
    if (contacts) {
      const from = contacts.offsets[current];
      const to = contacts.offsets[current + 1];
      while (contacts.pool.length < to - from) {
        const a = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 1, COLOR.contact);
        scene.add(a);
        contacts.pool.push(a);
      }
      contacts.pool.forEach((a, j) => {
        if (j < to - from) {
          const k = 6 * (from + j);
          placeArrow(a, new THREE.Vector3().fromArray(contacts.arrows, k), new THREE.Vector3().fromArray(contacts.arrows, k + 3));
        } else {
          a.visible = false;
        }
      });
    }
    slider.value = String(current);
    clock.textContent = 't = ' + times[current].toFixed(3) + ' s';
    updatePanel();
    applyToggles();
  }

  // The view is drawn only when something in it changed (a frame, a toggle, the camera,
  // the canvas's size, a sweep's metric): a paused page costs nothing. Set before the
  // first showFrame below.
  let dirty = true;
  function invalidate() { dirty = true; }

  // ---- the panel -------------------------------------------------------------------
  const panel = document.getElementById('panel');
  const panelRows = [];
  data.panel.forEach((p) => {
    const d = f32(p.displacement);
    const t = f32(p.target);
    const head = panel.insertRow();
    const th = document.createElement('th');
    th.className = 'name';
    th.colSpan = 3;
    th.textContent = p.name;
    head.appendChild(th);
    const cols = panel.insertRow();
    ['row', 'displacement', 'target C* f'].forEach((c) => {
      const h = document.createElement('th');
      h.textContent = c;
      cols.appendChild(h);
    });
    p.rows.forEach((r, j) => {
      const row = panel.insertRow();
      row.insertCell().textContent = r + (r.startsWith('r') ? ' [mrad]' : ' [mm]');
      panelRows.push({ d, t, j, n: p.rows.length, cells: [row.insertCell(), row.insertCell()] });
    });
  });
  function updatePanel() {
    panelRows.forEach((r) => {
      const i = current * r.n + r.j;
      r.cells[0].textContent = (1000 * r.d[i]).toFixed(3);
      r.cells[1].textContent = (1000 * r.t[i]).toFixed(3);
    });
  }

  const legend = document.getElementById('legend');
  function swatch(color, text) {
    const s = document.createElement('div');
    const c = document.createElement('span');
    c.className = 'swatch';
    c.style.background = '#' + color.toString(16).padStart(6, '0');
    s.append(c, text);
    legend.appendChild(s);
  }
  if (points.length) {
    swatch(COLOR.point, 'chosen point (dark dot); translucent: C_true ellipsoid, grey rings: target C*; ' +
      'both {C f : |f| = ' + data.scales.ellipsoid_force.toPrecision(3) + ' N}, drawn over the links');
  }
  if (object) swatch(COLOR.object, 'object: rest frame, contact point, force on the contact');
  if (contacts) swatch(COLOR.contact, 'obstacle contact forces on the links');
  if (object || contacts) {
    legend.append('arrows: 1 N = ' + (1000 * data.scales.arrow_per_newton).toPrecision(3) + ' mm');
  }
  if (data.joints.length) {
    swatch(COLOR.revolute, 'revolute joint axes');
    swatch(COLOR.prismatic, 'prismatic joint axes');
  }
  // The sweep's legend: the metric selector, the colour bar and what the points are.
  const cloudLegend = document.createElement('div');
  cloudLegend.id = 'cloud-legend';
  const css = (c) => 'rgb(' + c[0] + ',' + c[1] + ',' + c[2] + ')';
  const fmt = (v) => (Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(3) : v.toPrecision(4));
  function showCloudLegend() {
    const c = cloud.data;
    const m = c.metrics[cloud.selected];
    cloudLegend.querySelector('#cloud-bar').style.background =
      'linear-gradient(to right, ' + c.colormap.map(css).join(', ') + ')';
    let lo = '';
    let hi = '';
    if (m.flag) { lo = 'no'; hi = 'yes'; } else if (m.range) { lo = fmt(m.range[0]); hi = fmt(m.range[1]); }
    cloudLegend.querySelector('#cloud-lo').textContent = lo;
    cloudLegend.querySelector('#cloud-hi').textContent = hi;
    cloudLegend.querySelector('#cloud-missing').textContent = m.missing
      ? m.missing + ' of ' + c.shown + ' samples have no value (grey)'
      : (m.range || m.flag ? '' : 'no sample has a value');
  }
  if (cloud) {
    const c = cloud.data;
    const label = document.createElement('label');
    label.textContent = 'colour by ';
    const select = document.createElement('select');
    select.id = 'metric';
    c.metrics.forEach((m, k) => {
      const o = document.createElement('option');
      o.value = String(k);
      o.textContent = m.name;
      select.appendChild(o);
    });
    select.value = String(c.selected);
    select.addEventListener('change', () => selectMetric(Number(select.value)));
    label.appendChild(select);
    const bar = document.createElement('div');
    bar.id = 'cloud-bar';
    const ends = document.createElement('div');
    ends.className = 'cloud-ends';
    const lo = document.createElement('span');
    lo.id = 'cloud-lo';
    const hi = document.createElement('span');
    hi.id = 'cloud-hi';
    ends.append(lo, hi);
    const missing = document.createElement('div');
    missing.id = 'cloud-missing';
    const what = document.createElement('div');
    what.textContent = (c.stride > 1 ? c.shown + ' of ' + c.samples + ' samples (1 in ' + c.stride + ')' : c.samples + ' samples') +
      ': ' + c.tracks.map((t) => t.name).join(', ') + ' at each sample\'s configuration; the robot at ' + c.robot_at + '.';
    cloudLegend.append(label, bar, ends, missing, what);
    legend.appendChild(cloudLegend);
    // The "samples" toggle, beside the page's others.
    const toggle = document.createElement('label');
    const check = document.createElement('input');
    check.type = 'checkbox';
    check.id = 'show-samples';
    check.checked = true;
    toggle.append(check, ' samples');
    document.getElementById('toggles').appendChild(toggle);
    selectMetric(c.selected);
  }
  const warnings = document.getElementById('warnings');
  data.warnings.forEach((w) => { const li = document.createElement('li'); li.textContent = w; warnings.appendChild(li); });

  // ---- controls ----------------------------------------------------------------------
  const toggles = {};
  Object.keys(layers).forEach((name) => {
    toggles[name] = document.getElementById('show-' + name);
    toggles[name].addEventListener('change', applyToggles);
  });
  const isView = data.joints.length > 0;
  if (isView) { toggles.collision.checked = true; toggles.frames.checked = true; }
  function applyToggles() {
    invalidate();
    Object.keys(layers).forEach((name) => {
      layers[name].forEach((o) => {
        if (name === 'ellipsoids') {
          o.visible = o.visible && toggles[name].checked;
        } else {
          o.visible = toggles[name].checked;
        }
      });
    });
  }
  toggles.ellipsoids.addEventListener('change', () => showFrame(current));

  const playButton = document.getElementById('play');
  const speed = document.getElementById('speed');
  let playing = false;
  let simTime = 0;
  function play() {
    if (current >= frameCount - 1) showFrame(0);
    simTime = times[current];
    playing = true;
    playButton.textContent = 'Pause';
  }
  function pause() { playing = false; playButton.textContent = 'Play'; }
  playButton.addEventListener('click', () => (playing ? pause() : play()));
  slider.addEventListener('input', () => { pause(); showFrame(Number(slider.value)); });

  // ---- camera ------------------------------------------------------------------------
  // Everything drawn at the first frame, in view.
  showFrame(0);
  const box = new THREE.Box3();
  links.forEach((l) => box.expandByObject(l.group));
  obstacles.forEach((o) => box.expandByObject(o));
  if (cloud) cloud.tracks.forEach((t) => box.expandByObject(t.points));
  const centre = box.getCenter(new THREE.Vector3());
  const size = Math.max(box.getSize(new THREE.Vector3()).length(), extent * 0.2);
  controls.target.copy(centre);
  if (data.space === 'planar') {
    camera.position.set(centre.x, centre.y - 0.35 * size, centre.z + 1.6 * size);
  } else {
    camera.position.set(centre.x + 1.1 * size, centre.y - 1.3 * size, centre.z + 0.8 * size);
  }
  controls.update();
  controls.addEventListener('change', invalidate);

  function resize() {
    const w = view.clientWidth;
    const h = view.clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    invalidate();
  }
  window.addEventListener('resize', resize);
  resize();

  // ---- the loop and the frame counter --------------------------------------------------
  // `rendered` counts the frames drawn, `stamps` their times in the last second.
  const fpsLabel = document.getElementById('fps');
  let rendered = 0;
  const stamps = [];
  let last = performance.now();
  function loop(now) {
    const dt = (now - last) / 1000;
    last = now;
    if (playing) {
      simTime += dt * Number(speed.value);
      let k = current;
      while (k + 1 < frameCount && times[k + 1] <= simTime) k++;
      if (k !== current) showFrame(k);
      if (k >= frameCount - 1) pause();
    }
    controls.update();
    if (dirty) {
      dirty = false;
      renderer.render(scene, camera);
      rendered++;
      stamps.push(now);
      if (rendered % 30 === 0) fpsLabel.textContent = stamps.length + ' frames/s';
    }
    while (stamps.length && stamps[0] < now - 1000) stamps.shift();
    requestAnimationFrame(loop);
  }

  requestAnimationFrame(loop);

  // For the browser tests and for scripting from the console.
  window.replay = {
    data,
    frameCount,
    frame: () => current,
    setFrame: showFrame,
    play,
    pause,
    playing: () => playing,
    // Turns the camera about the scene, or stops it (the orbit controls' auto-rotation).
    spin: (on) => { controls.autoRotate = on; },
    // Frames drawn in the last second, counted by the loop above.
    fps: () => stamps.length,
    rendered: () => rendered,
    // The camera's matrices (column-major) and the canvas's size in CSS pixels.
    camera: () => {
      camera.updateMatrixWorld();
      const r = renderer.domElement.getBoundingClientRect();
      return {
        projection: camera.projectionMatrix.elements.slice(),
        view: camera.matrixWorldInverse.elements.slice(),
        left: r.left, top: r.top, width: r.width, height: r.height,
      };
    },
    // World points that the robot's visual shapes (at the current frame) and the
    // obstacles cover.
    probes: () => (scene.updateMatrixWorld(), {
      robot: links.flatMap((l) => l.probes.map((p) => p.clone().applyMatrix4(l.group.matrixWorld).toArray())),
      obstacles: data.obstacles.map((o) => shapeProbe(o.shape).toArray()),
      // The chosen points shown at the current frame, and the largest semi-axis of
      // their C_true ellipsoids [m].
      points: points.filter((p) => p.dot.visible).map((p) => ({
        at: p.dot.position.toArray(),
        semiAxis: p.truth.visible ? Math.max(p.truth.scale.x, p.truth.scale.y, p.truth.scale.z) : 0,
      })),
    }),
    colors: COLOR,
    // A sweep's page: the metrics, the one shown, and per track the shown samples'
    // positions [m] with their colours (sRGB bytes) under the selected metric.
    cloud: cloud && {
      metrics: () => cloud.data.metrics.map((m) => m.name),
      selected: () => cloud.selected,
      select: (k) => { document.getElementById('metric').value = String(k); selectMetric(k); },
      pointSize: cloud.pointSize,
      tracks: () => cloud.tracks.map((t) => ({
        name: t.name,
        positions: Array.from(t.points.geometry.getAttribute('position').array),
        colors: Array.from(cloud.colors[cloud.selected].bytes),
      })),
    },
  };
  links.forEach((l) => l.group.updateMatrixWorld());
})();
