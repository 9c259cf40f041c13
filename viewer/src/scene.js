// The 3D scene: the world (ground, trunks, walls, goals), the UAVs with their trails, and the
// selected UAV's neighbor estimates. Three.js with z up: the world frame W is ENU (x east, y north,
// z up), drawn as it is.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { poseAt, sampleAt, headingToWorld, indexAtOrBefore } from './data.js';

/** A distinct colour per UAV (golden-angle hues). */
export function uavColor(i) {
  return new THREE.Color().setHSL(((i * 0.618034) % 1 + 1) % 1, 0.75, 0.58);
}

const kBackground = 0x1b2027;

export class SwarmScene {
  constructor(container, run) {
    this.run = run;
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(kBackground);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.1, 5000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.raycaster = new THREE.Raycaster();
    this.trailSeconds = 30;
    this.selected = -1;
    this.frames = 0;
    this.scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x3a3020, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(30, -40, 80);
    this.scene.add(sun);
    this.buildWorld();
    this.buildUavs();
    this.buildNeighborMarkers();
    this.frameAll();
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  /** The box of everything that moves or stands: trajectories, goals, starts, obstacles. */
  bounds() {
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    for (const p of this.run.pos) for (let k = 0; k < p.length; k += 3) box.expandByPoint(v.set(p[k], p[k + 1], p[k + 2]));
    for (const g of this.run.world.goals ?? []) box.expandByPoint(v.set(g[0], g[1], g[2]));
    return box;
  }

  buildWorld() {
    const w = this.run.world;
    const moving = this.bounds();
    const box = moving.clone();
    for (const c of w.cylinders ?? []) box.expandByPoint(new THREE.Vector3(c.center[0], c.center[1], 0));
    for (const wall of w.walls ?? []) {
      box.expandByPoint(new THREE.Vector3(wall.from[0], wall.from[1], 0));
      box.expandByPoint(new THREE.Vector3(wall.to[0], wall.to[1], 0));
    }
    this.worldBox = box;
    // Obstacles are drawn up to a little above the highest UAV (they may be modelled as very tall).
    const topZ = Math.max(4, moving.max.z + 2);
    const size = box.getSize(new THREE.Vector3());
    const center = box.getCenter(new THREE.Vector3());
    const span = Math.ceil(Math.max(size.x, size.y, 10) / 10) * 10 + 20;
    const grid = new THREE.GridHelper(span, span / 2, 0x4a5563, 0x2e353f);
    grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; the ground is x-y
    grid.position.set(Math.round(center.x), Math.round(center.y), 0);
    this.scene.add(grid);
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(span, span),
      new THREE.MeshLambertMaterial({ color: 0x232a22 }));
    ground.position.set(grid.position.x, grid.position.y, -0.01);
    this.scene.add(ground);
    this.scene.add(new THREE.AxesHelper(2));

    const trunkMat = new THREE.MeshLambertMaterial({ color: 0x8a6a4a });
    this.obstacles = new THREE.Group();
    for (const c of w.cylinders ?? []) {
      const h = Math.min(c.height, topZ);
      const g = new THREE.CylinderGeometry(c.radius, c.radius, h, 20);
      g.rotateX(Math.PI / 2);  // three's cylinders stand along y; ours along z
      const m = new THREE.Mesh(g, trunkMat);
      m.position.set(c.center[0], c.center[1], h / 2);
      this.obstacles.add(m);
    }
    const wallMat = new THREE.MeshLambertMaterial({ color: 0x8d99a8, transparent: true, opacity: 0.85 });
    for (const wall of w.walls ?? []) {
      const dx = wall.to[0] - wall.from[0], dy = wall.to[1] - wall.from[1];
      const len = Math.hypot(dx, dy), h = Math.min(wall.height, topZ);
      const m = new THREE.Mesh(new THREE.BoxGeometry(len, Math.max(wall.thickness, 0.05), h), wallMat);
      m.position.set((wall.from[0] + wall.to[0]) / 2, (wall.from[1] + wall.to[1]) / 2, h / 2);
      m.rotation.z = Math.atan2(dy, dx);
      this.obstacles.add(m);
    }
    this.scene.add(this.obstacles);

    // Goals: a ring of goal_radius_m at the goal's height, a post down to the ground.
    const r = w.goal_radius_m ?? 1;
    (w.goals ?? []).forEach((g, k) => {
      const ring = new THREE.Mesh(new THREE.TorusGeometry(r, 0.06, 8, 48),
        new THREE.MeshBasicMaterial({ color: 0x7cff8a }));
      ring.position.set(g[0], g[1], g[2]);
      this.scene.add(ring);
      const post = new THREE.Line(new THREE.BufferGeometry().setFromPoints(
        [new THREE.Vector3(g[0], g[1], 0), new THREE.Vector3(g[0], g[1], g[2])]),
      new THREE.LineDashedMaterial({ color: 0x7cff8a, dashSize: 0.3, gapSize: 0.2 }));
      post.computeLineDistances();
      this.scene.add(post);
      this.scene.add(this.label(`goal ${k + 1}`, g[0], g[1], g[2] + r + 0.4, '#7cff8a'));
    });
  }

  label(text, x, y, z, color = '#ffffff') {
    const c = document.createElement('canvas');
    c.width = 256; c.height = 64;
    const g = c.getContext('2d');
    g.font = 'bold 36px sans-serif';
    g.fillStyle = color;
    g.textAlign = 'center';
    g.textBaseline = 'middle';
    g.fillText(text, 128, 32);
    // A constant size on screen (sizeAttenuation off: the scale is a fraction of the view's height).
    const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false, sizeAttenuation: false }));
    s.scale.set(0.08, 0.02, 1);
    s.position.set(x, y, z);
    return s;
  }

  buildUavs() {
    const r = Math.max(0.15, this.run.world.body_radius_m ?? 0.3);
    this.uavs = [];
    this.pickables = [];
    const nt = this.run.times.length;
    for (let i = 0; i < this.run.count; i++) {
      const color = uavColor(i);
      const body = new THREE.Group();
      const disc = new THREE.Mesh(new THREE.CylinderGeometry(r, r, 0.25 * r, 24).rotateX(Math.PI / 2),
        new THREE.MeshLambertMaterial({ color }));
      body.add(disc);
      // The heading: a cone along the body's x.
      const nose = new THREE.Mesh(new THREE.ConeGeometry(0.35 * r, 0.9 * r, 12).rotateZ(-Math.PI / 2),
        new THREE.MeshLambertMaterial({ color: 0xffffff }));
      nose.position.x = 1.05 * r;
      body.add(nose);
      // Picking: an invisible sphere larger than the body, so that a small UAV is easy to click.
      const pick = new THREE.Mesh(new THREE.SphereGeometry(Math.max(1.0, 2.5 * r), 8, 6),
        new THREE.MeshBasicMaterial({ visible: false }));
      pick.userData.agent = i;
      body.add(pick);
      this.pickables.push(pick);
      const ring = new THREE.Mesh(new THREE.TorusGeometry(1.8 * r, 0.05, 6, 32),
        new THREE.MeshBasicMaterial({ color: 0xffffff }));
      ring.visible = false;
      body.add(ring);
      const tag = this.label(`${i}`, 0, 0, 1.6 * r + 0.35, `#${color.getHexString()}`);
      tag.center.set(0.5, 0);
      body.add(tag);
      this.scene.add(body);

      const geo = new THREE.BufferGeometry();
      geo.setAttribute('position', new THREE.BufferAttribute(this.run.pos[i], 3));
      const trail = new THREE.Line(geo, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.8 }));
      trail.frustumCulled = false;
      geo.setDrawRange(0, 0);
      this.scene.add(trail);
      this.uavs.push({ body, ring, trail, nt });
    }
  }

  buildNeighborMarkers() {
    // Up to 64 estimates of the selected UAV: an octahedron at the estimate, a ring at the truth, a
    // line between them; pooled, so selecting or scrubbing allocates nothing.
    this.nbGroup = new THREE.Group();
    this.nbPool = [];
    const oct = new THREE.OctahedronGeometry(0.25);
    const ringGeo = new THREE.TorusGeometry(0.35, 0.04, 6, 24);
    for (let k = 0; k < 64; k++) {
      const est = new THREE.Mesh(oct, new THREE.MeshBasicMaterial({ color: 0xffffff, wireframe: false }));
      const truth = new THREE.Mesh(ringGeo, new THREE.MeshBasicMaterial({ color: 0xaaaaaa }));
      const lineGeo = new THREE.BufferGeometry();
      lineGeo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3));
      const err = new THREE.Line(lineGeo, new THREE.LineBasicMaterial({ color: 0xff5252 }));
      const ray = new THREE.Line(lineGeo.clone(), new THREE.LineDashedMaterial({ color: 0xffffff, dashSize: 0.25, gapSize: 0.25, transparent: true, opacity: 0.35 }));
      for (const o of [est, truth, err, ray]) { o.visible = false; o.frustumCulled = false; this.nbGroup.add(o); }
      this.nbPool.push({ est, truth, err, ray });
    }
    this.scene.add(this.nbGroup);
    this.nbShown = 0;
  }

  /** Puts the camera where it sees the whole run, from the south-east and above. */
  frameAll() {
    const box = this.bounds();
    const c = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const radius = Math.max(8, 0.5 * Math.hypot(size.x, size.y, size.z));
    const dist = radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2)) * 0.9;
    this.controls.target.copy(c);
    this.camera.position.set(c.x + 0.35 * dist, c.y - 0.75 * dist, c.z + 0.6 * dist);
    this.camera.lookAt(c);
    this.controls.update();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    if (this.renderer.domElement.width === Math.floor(w * this.renderer.getPixelRatio()) &&
        this.renderer.domElement.height === Math.floor(h * this.renderer.getPixelRatio())) return;
    this.renderer.setSize(w, h, false);  // clears the drawing buffer: draw again at once
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  setTrailSeconds(s) { this.trailSeconds = s; }

  select(i) {
    this.selected = i;
    this.uavs.forEach((u, k) => { u.ring.visible = k === i; });
  }

  /** Moves everything to time t; returns the neighbor sample shown (or null). */
  update(t, follow) {
    const run = this.run;
    const k = Math.max(0, indexAtOrBefore(run.times, t));
    const dtSample = run.times.length > 1 ? (run.times[run.times.length - 1] - run.times[0]) / (run.times.length - 1) : 0.1;
    const keep = Number.isFinite(this.trailSeconds) ? Math.round(this.trailSeconds / dtSample) : k;
    const pose = { x: 0, y: 0, z: 0, yaw: 0 };
    for (let i = 0; i < this.uavs.length; i++) {
      const u = this.uavs[i];
      poseAt(run, i, t, pose);
      u.body.position.set(pose.x, pose.y, pose.z);
      u.body.rotation.z = pose.yaw;
      const from = Math.max(0, k - keep);
      u.trail.geometry.setDrawRange(from, k - from + 1);
    }
    if (follow && this.selected >= 0) {
      const p = this.uavs[this.selected].body.position;
      const d = p.clone().sub(this.controls.target);
      this.controls.target.add(d);
      this.camera.position.add(d);
      this.controls.update();
    }
    return this.updateNeighbors(t);
  }

  updateNeighbors(t) {
    for (let k = 0; k < this.nbShown; k++) for (const o of Object.values(this.nbPool[k])) o.visible = false;
    this.nbShown = 0;
    const run = this.run;
    if (this.selected < 0 || !run.neighbors) return null;
    const s = sampleAt(run.neighborIndex, this.selected, t);
    if (!s) return null;
    const nb = run.neighbors;
    const [agent, x, y, z, tx, ty, tz] = ['agent', 'x_H_m', 'y_H_m', 'z_H_m', 'true_x_H_m', 'true_y_H_m', 'true_z_H_m'].map((c) => nb.col(c));
    // The estimate is in the observer's H; it is placed in W with the observer's true pose of the
    // sample's instant (docs/viewer.md).
    const pose = poseAt(run, this.selected, s.t);
    const rows = [];
    for (let r = s.start; r < s.end && this.nbShown < this.nbPool.length; r++) {
      const m = this.nbPool[this.nbShown++];
      const e = headingToWorld(pose, x[r], y[r], z[r]);
      const hasTruth = Number.isFinite(tx[r]);
      const tr = hasTruth ? headingToWorld(pose, tx[r], ty[r], tz[r]) : e;
      const color = agent[r] >= 0 ? uavColor(agent[r]) : new THREE.Color(0xffffff);
      m.est.material.color.copy(color);
      m.est.position.set(e[0], e[1], e[2]);
      m.truth.position.set(tr[0], tr[1], tr[2]);
      m.truth.material.color.copy(color);
      const a = m.err.geometry.attributes.position;
      a.array.set([e[0], e[1], e[2], tr[0], tr[1], tr[2]]);
      a.needsUpdate = true;
      const b = m.ray.geometry.attributes.position;
      b.array.set([pose.x, pose.y, pose.z, e[0], e[1], e[2]]);
      b.needsUpdate = true;
      m.ray.computeLineDistances();
      m.est.visible = m.ray.visible = true;
      m.truth.visible = m.err.visible = hasTruth;
      rows.push({ agent: agent[r], error: hasTruth ? Math.hypot(e[0] - tr[0], e[1] - tr[1], e[2] - tr[2]) : NaN });
    }
    return { t: s.t, rows };
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.frames++;
  }

  /** The UAV under a click at client coordinates, or -1. */
  pick(clientX, clientY) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const hits = this.raycaster.intersectObjects(this.pickables, false);
    return hits.length ? hits[0].object.userData.agent : -1;
  }

  /** Where UAV i is on the page (client pixels), and whether it is inside the view. */
  screenPosition(i) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const p = this.uavs[i].body.position.clone().project(this.camera);
    return {
      x: rect.left + (p.x + 1) / 2 * rect.width,
      y: rect.top + (1 - p.y) / 2 * rect.height,
      inView: Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1 && p.z >= -1 && p.z <= 1,
    };
  }
}
