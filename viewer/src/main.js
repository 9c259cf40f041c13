// The replay page: loads the run served under /run/, builds the scene and the panels, and drives
// them from the time slider, play/pause and the speed selector (docs/viewer.md).
import { loadRun } from './data.js';
import { SwarmScene, uavColor } from './scene.js';
import { CameraPanel, MetricsChart } from './panels.js';

const $ = (id) => document.getElementById(id);
const overlay = $('overlay');

function fail(err) {
  console.error(err);
  overlay.textContent = `Cannot show this run:\n${err.message ?? err}`;
  overlay.className = 'error';
  window.uvswarmViewer = { ready: false, error: String(err.message ?? err) };
}

async function start() {
  const run = await loadRun();
  if (run.count === 0) throw new Error('trajectories.csv holds no UAV');
  const scene = new SwarmScene($('scene'), run);
  const cameras = new CameraPanel($('cameras'), run);
  const state = { t: run.t0, playing: false, speed: 1, selected: -1, lastWall: null, dirty: true, nb: null, cam: null };
  const chart = new MetricsChart($('metrics'), $('metrics-values'), run, (t) => seek(t));

  const slider = $('slider'), playBtn = $('play');
  slider.min = run.t0;
  slider.max = run.t1;
  slider.step = Math.max(0.01, (run.t1 - run.t0) / 5000).toFixed(3);
  const s = run.summary;
  $('run-info').textContent = s
    ? `${s.scenario} · seed ${s.seed} · ${s.agents} UAVs · neighbors ${s.perception?.neighbors} · obstacles ` +
      `${s.perception?.obstacles} · flight ${s.flight} · collisions ${s.collisions?.uav_uav}/${s.collisions?.uav_obstacle}`
    : `${run.count} UAVs`;

  // The UAV list.
  const buttons = [];
  for (let i = 0; i < run.count; i++) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = `${i}`;
    b.dataset.agent = `${i}`;
    b.style.background = `#${uavColor(i).getHexString()}`;
    const id = run.world.uvdar?.ids?.[i];
    b.title = id !== undefined ? `UAV ${i} (blink code ${id})` : `UAV ${i}`;
    b.addEventListener('click', () => select(state.selected === i ? -1 : i));
    $('uav-list').append(b);
    buttons.push(b);
  }

  function select(i) {
    state.selected = i;
    scene.select(i);
    buttons.forEach((b, k) => b.classList.toggle('selected', k === i));
    const id = run.world.uvdar?.ids?.[i];
    $('sel-title').textContent = i < 0 ? 'No UAV selected' : `UAV ${i}${id !== undefined ? ` (blink code ${id})` : ''}`;
    $('cameras').hidden = i < 0;
    $('cam-legend').hidden = i < 0 || run.cameras.length === 0;
    $('nb-legend').hidden = i < 0 || !run.neighbors;
    state.dirty = true;
  }

  function seek(t) {
    state.t = Math.min(Math.max(t, run.t0), run.t1);
    state.dirty = true;
  }

  function setPlaying(p) {
    if (p && state.t >= run.t1) state.t = run.t0;  // play again from the start
    state.playing = p;
    state.lastWall = null;
    playBtn.innerHTML = p ? '&#10074;&#10074; Pause' : '&#9654; Play';
  }

  playBtn.addEventListener('click', () => setPlaying(!state.playing));
  slider.addEventListener('input', () => seek(Number(slider.value)));
  $('speed').addEventListener('change', (e) => { state.speed = Number(e.target.value); });
  $('trail').addEventListener('change', (e) => { scene.setTrailSeconds(Number(e.target.value)); state.dirty = true; });
  $('follow').addEventListener('change', () => { state.dirty = true; });
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target.tagName !== 'SELECT' && e.target.tagName !== 'INPUT') {
      e.preventDefault();
      setPlaying(!state.playing);
    }
  });
  // A click (not a drag of the view) on a UAV's body selects it.
  let down = null;
  const canvas = scene.renderer.domElement;
  canvas.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY }; });
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4) return;
    const i = scene.pick(e.clientX, e.clientY);
    if (i >= 0) select(i);
  });
  scene.controls.addEventListener('change', () => { state.dirty = true; });

  function update() {
    slider.value = state.t;
    $('time').textContent = `t = ${state.t.toFixed(2)} s / ${run.t1.toFixed(1)} s`;
    state.nb = scene.update(state.t, $('follow').checked);
    chart.draw(state.t);
    if (state.selected >= 0) {
      state.cam = cameras.draw(state.selected, state.t);
      const p = scene.uavs[state.selected].body.position;
      let text = `x ${p.x.toFixed(2)}  y ${p.y.toFixed(2)}  z ${p.z.toFixed(2)} m`;
      if (state.nb) {
        const errs = state.nb.rows.map((r) => r.error).filter(Number.isFinite);
        const mean = errs.length ? errs.reduce((a, b) => a + b, 0) / errs.length : NaN;
        text += `\n${state.nb.rows.length} neighbor estimates at t = ${state.nb.t.toFixed(2)} s` +
          (errs.length ? `, mean error ${mean.toFixed(2)} m` : '');
      } else if (run.neighbors) {
        text += '\nno neighbor estimate at or before this time';
      }
      if (run.cameras.length === 0) text += '\nno UV cameras in this run (neighbors: ' + (s?.perception?.neighbors ?? '?') + ')';
      $('sel-state').textContent = text;
    } else {
      state.cam = null;
      $('sel-state').textContent = '';
    }
  }

  function frame(now) {
    if (state.playing) {
      if (state.lastWall !== null) {
        state.t += (now - state.lastWall) / 1000 * state.speed;
        if (state.t >= run.t1) { state.t = run.t1; setPlaying(false); }
      }
      state.lastWall = now;
      state.dirty = true;
    }
    if (state.dirty) {
      update();
      scene.render();
      state.dirty = false;
    }
    requestAnimationFrame(frame);
  }

  select(-1);
  update();
  scene.render();
  requestAnimationFrame(frame);
  overlay.className = 'hidden';

  // The browser test's hook (tests/viewer/browser_test.mjs); also handy from the console.
  window.uvswarmViewer = {
    ready: true,
    time: () => state.t,
    duration: () => [run.t0, run.t1],
    playing: () => state.playing,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    seek: (t) => { seek(t); update(); scene.render(); },
    setSpeed: (v) => { state.speed = v; $('speed').value = `${v}`; },
    uavCount: () => scene.uavs.length,
    uavsInView: () => scene.uavs.filter((_, i) => scene.screenPosition(i).inView).length,
    screenPosition: (i) => scene.screenPosition(i),
    select: (i) => { select(i); update(); scene.render(); },
    selected: () => state.selected,
    cameraNames: () => run.cameras.slice(),
    cameraStats: () => state.cam,
    neighborStats: () => state.nb,
    world: () => ({ cylinders: scene.obstacles.children.length, goals: (run.world.goals ?? []).length }),
    framesRendered: () => scene.frames,
  };
}

start().catch(fail);
