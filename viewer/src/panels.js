// The side panel's 2D drawings: the selected UAV's UV camera views (uv.csv) and the metric curves
// (metrics.csv) with a cursor at the slider's time.
import { sampleAt, indexAtOrBefore } from './data.js';
import { uavColor } from './scene.js';

const css = (c) => `#${c.getHexString()}`;

/** One canvas per camera of the selected UAV, drawn in image pixels (752x480, x right, y down). */
export class CameraPanel {
  constructor(container, run) {
    this.run = run;
    this.container = container;
    this.views = run.cameras.map((name) => {
      const fig = document.createElement('figure');
      fig.className = 'camera';
      const canvas = document.createElement('canvas');
      canvas.width = run.image.w;
      canvas.height = run.image.h;
      canvas.dataset.camera = name;
      const cap = document.createElement('figcaption');
      fig.append(canvas, cap);
      container.append(fig);
      return { name, canvas, cap, g: canvas.getContext('2d') };
    });
    // The UAV with each code (for colours); a code shared by several UAVs gets none.
    this.agentOfId = new Map();
    (run.world.uvdar?.ids ?? []).forEach((id, a) => this.agentOfId.set(id, this.agentOfId.has(id) ? -1 : a));
    this.stats = { t: NaN, truth: 0, lit: 0, held: 0, decoded: 0 };
  }

  colorOfId(id) {
    const a = this.agentOfId.get(id);
    return a !== undefined && a >= 0 ? css(uavColor(a)) : '#ffd54a';
  }

  /** Draws UAV `observer`'s cameras at the uv.csv sample nearest at or before t; returns counts. */
  draw(observer, t) {
    const run = this.run;
    const s = observer >= 0 ? sampleAt(run.uvIndex, observer, t) : null;
    const stats = { t: s ? s.t : NaN, truth: 0, lit: 0, held: 0, decoded: 0 };
    const { w, h } = run.image;
    for (const v of this.views) {
      const g = v.g;
      g.fillStyle = '#05060a';
      g.fillRect(0, 0, w, h);
      g.strokeStyle = '#222a35';
      g.lineWidth = 1;
      for (let x = 0; x <= w; x += 94) { g.beginPath(); g.moveTo(x, 0); g.lineTo(x, h); g.stroke(); }
      for (let y = 0; y <= h; y += 96) { g.beginPath(); g.moveTo(0, y); g.lineTo(w, y); g.stroke(); }
      v.cap.textContent = s ? `${v.name} camera, sample t = ${s.t.toFixed(2)} s` : `${v.name} camera: no sample at or before this time`;
    }
    if (s) {
      const uv = run.uv;
      const [cam, kind, xs, ys, ids] = ['camera', 'kind', 'x_px', 'y_px', 'id'].map((c) => uv.col(c));
      // Truth first (hollow circles), then the decoder's markers (filled dots) on top. One label per
      // camera, kind and ID (a UAV shows several markers side by side).
      const labelled = new Set();
      for (const pass of [1, 2, 0]) {
        for (let r = s.start; r < s.end; r++) {
          if (kind[r] !== pass) continue;
          const v = this.views[cam[r]];
          if (!v) continue;
          const g = v.g, id = ids[r];
          g.font = 'bold 30px sans-serif';
          if (pass === 1) {
            stats.truth++;
            g.strokeStyle = this.colorOfId(id);
            g.lineWidth = 3;
            g.beginPath(); g.arc(xs[r], ys[r], 14, 0, 2 * Math.PI); g.stroke();
            g.fillStyle = g.strokeStyle;
            if (!labelled.has(`${cam[r]}:1:${id}`)) g.fillText(`${id}`, xs[r] - 8, ys[r] + 44);
            labelled.add(`${cam[r]}:1:${id}`);
          } else {
            if (pass === 0) stats.lit++; else stats.held++;
            if (id >= 0) stats.decoded++;
            g.fillStyle = pass === 0 ? '#4cf0ff' : '#2a7f8a';
            g.beginPath(); g.arc(xs[r], ys[r], 8, 0, 2 * Math.PI); g.fill();
            g.fillStyle = '#e8fbff';
            const key = `${cam[r]}:0:${id}`;
            if (id < 0 || !labelled.has(key)) g.fillText(id >= 0 ? `${id}` : '?', xs[r] - 8, ys[r] - 16);
            labelled.add(key);
          }
        }
      }
    }
    this.stats = stats;
    return stats;
  }
}

const kSeries = [
  { col: 'min_uav_distance_m', name: 'min UAV distance', color: '#ff6b6b' },
  { col: 'mean_uav_distance_m', name: 'mean UAV distance', color: '#4dabf7' },
  { col: 'min_obstacle_distance_m', name: 'min obstacle distance', color: '#ffd43b' },
];

/** The metric curves over the whole run, with a cursor; click to seek. */
export class MetricsChart {
  constructor(canvas, valuesDiv, run, onSeek) {
    this.canvas = canvas;
    this.valuesDiv = valuesDiv;
    this.run = run;
    this.g = canvas.getContext('2d');
    this.m = run.metrics;
    this.pad = { l: 46, r: 10, t: 26, b: 28 };
    if (!this.m) { valuesDiv.textContent = 'no metrics.csv in this run'; return; }
    this.t = this.m.col('t_s');
    this.series = kSeries.filter((s) => this.m.header.includes(s.col)).map((s) => ({ ...s, v: this.m.col(s.col) }));
    let ymax = 1;
    for (const s of this.series) for (const v of s.v) if (Number.isFinite(v)) ymax = Math.max(ymax, v);
    this.ymax = Math.ceil(ymax * 1.05);
    this.tmin = this.t[0] ?? 0;
    this.tmax = Math.max(this.tmin + 1e-6, this.t[this.m.n - 1] ?? 1);
    // The curves are drawn once into an offscreen canvas; each update only copies it and adds the cursor.
    this.base = document.createElement('canvas');
    this.base.width = canvas.width;
    this.base.height = canvas.height;
    this.drawBase(this.base.getContext('2d'));
    canvas.addEventListener('click', (e) => {
      const rect = canvas.getBoundingClientRect();
      const x = (e.clientX - rect.left) / rect.width * canvas.width;
      onSeek(this.tmin + (x - this.pad.l) / (canvas.width - this.pad.l - this.pad.r) * (this.tmax - this.tmin));
    });
  }

  xOf(t) { return this.pad.l + (t - this.tmin) / (this.tmax - this.tmin) * (this.canvas.width - this.pad.l - this.pad.r); }
  yOf(v) { return this.canvas.height - this.pad.b - v / this.ymax * (this.canvas.height - this.pad.t - this.pad.b); }

  drawBase(g) {
    const W = this.canvas.width, H = this.canvas.height;
    g.fillStyle = '#111418';
    g.fillRect(0, 0, W, H);
    g.font = '12px sans-serif';
    g.strokeStyle = '#2c333c';
    g.fillStyle = '#8b96a3';
    const ystep = this.ymax > 20 ? 5 : this.ymax > 8 ? 2 : 1;
    for (let v = 0; v <= this.ymax; v += ystep) {
      const y = this.yOf(v);
      g.beginPath(); g.moveTo(this.pad.l, y); g.lineTo(W - this.pad.r, y); g.stroke();
      g.fillText(`${v}`, 8, y + 4);
    }
    const span = this.tmax - this.tmin;
    const tstep = [1, 2, 5, 10, 20, 25, 50, 100].find((s) => span / s <= 10) ?? 200;
    for (let t = Math.ceil(this.tmin / tstep) * tstep; t <= this.tmax; t += tstep) {
      const x = this.xOf(t);
      g.beginPath(); g.moveTo(x, this.pad.t); g.lineTo(x, H - this.pad.b); g.stroke();
      g.fillText(`${t}`, x - 8, H - 10);
    }
    g.fillText('m', 8, this.pad.t - 10);
    g.fillText('t [s]', 8, H - 10);
    // Contact between two bodies: the distance of two body radii.
    const contact = 2 * (this.run.world.body_radius_m ?? 0);
    if (contact > 0 && contact < this.ymax) {
      g.setLineDash([4, 4]);
      g.strokeStyle = '#ff6b6b88';
      g.beginPath(); g.moveTo(this.pad.l, this.yOf(contact)); g.lineTo(W - this.pad.r, this.yOf(contact)); g.stroke();
      g.setLineDash([]);
    }
    let lx = this.pad.l;
    for (const s of this.series) {
      g.strokeStyle = s.color;
      g.lineWidth = 1.5;
      g.beginPath();
      let pen = false;
      for (let r = 0; r < this.m.n; r++) {
        const v = s.v[r];
        if (!Number.isFinite(v)) { pen = false; continue; }
        const x = this.xOf(this.t[r]), y = this.yOf(v);
        if (pen) g.lineTo(x, y); else g.moveTo(x, y);
        pen = true;
      }
      g.stroke();
      g.fillStyle = s.color;
      g.fillText(s.name, lx, 14);
      lx += g.measureText(s.name).width + 16;
    }
    g.lineWidth = 1;
  }

  /** The curves with the cursor at t, and the values of the row at or before t. */
  draw(t) {
    if (!this.m) return;
    const g = this.g;
    g.drawImage(this.base, 0, 0);
    const x = this.xOf(Math.min(Math.max(t, this.tmin), this.tmax));
    g.strokeStyle = '#ffffff';
    g.beginPath(); g.moveTo(x, this.pad.t); g.lineTo(x, this.canvas.height - this.pad.b); g.stroke();
    const r = indexAtOrBefore(this.t, t);
    if (r < 0) { this.valuesDiv.textContent = ''; return; }
    const fmt = (v) => (Number.isFinite(v) ? `${v.toFixed(2)} m` : 'none');
    this.valuesDiv.textContent = `t = ${this.t[r].toFixed(1)} s: ` +
      this.series.map((s) => `${s.name} ${fmt(s.v[r])}`).join(', ');
  }
}
