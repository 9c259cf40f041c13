// Loading a run directory (served under /run/ by `uvswarm view`) into typed arrays, and lookups by
// time. Formats: docs/ARCHITECTURE.md §8; what the viewer uses of them: docs/viewer.md.

/** Fetches /run/NAME; null for a file the run does not have (404), an Error for anything else. */
async function fetchText(name, optional) {
  const res = await fetch(`/run/${name}`, { cache: 'no-store' });
  if (res.status === 404 && optional) return null;
  if (!res.ok) throw new Error(`/run/${name}: HTTP ${res.status}`);
  return res.text();
}

/**
 * A CSV file with a header line, as columns: { n, header, col(name) -> Float64Array }.
 * Empty cells are NaN. Plain numbers only (the run files quote nothing).
 */
export function parseCsv(text, name = 'csv') {
  let end = text.indexOf('\n');
  if (end < 0) end = text.length;
  const header = text.slice(0, end).trim().split(',');
  const w = header.length;
  // Count rows first, so that the columns are allocated once.
  let rows = 0;
  for (let i = end + 1; i < text.length; ) {
    let j = text.indexOf('\n', i);
    if (j < 0) j = text.length;
    if (j > i) rows++;
    i = j + 1;
  }
  const cols = header.map(() => new Float64Array(rows));
  let r = 0;
  for (let i = end + 1; i < text.length; ) {
    let j = text.indexOf('\n', i);
    if (j < 0) j = text.length;
    if (j > i) {
      let c = 0, s = i;
      for (let k = i; k <= j; k++) {
        if (k === j || text.charCodeAt(k) === 44 /* , */) {
          if (c < w) cols[c][r] = k > s ? Number(text.slice(s, k)) : NaN;
          c++;
          s = k + 1;
        }
      }
      if (c !== w) throw new Error(`${name}: line ${r + 2} has ${c} cells, the header ${w}`);
      r++;
    }
    i = j + 1;
  }
  const byName = new Map(header.map((h, k) => [h, cols[k]]));
  return {
    n: rows,
    header,
    col(h) {
      const c = byName.get(h);
      if (!c) throw new Error(`${name}: no column '${h}'`);
      return c;
    },
  };
}

/** Largest index k with times[k] <= t (times ascending), or -1. */
export function indexAtOrBefore(times, t) {
  let lo = 0, hi = times.length - 1, ans = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t + 1e-9) { ans = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return ans;
}

/**
 * Rows grouped by (time, key), for files written in blocks per time and per key (neighbors.csv by
 * observer, uv.csv by observer): per key, the sample times and each sample's row range.
 */
function groupByKeyAndTime(table, keyName, keys) {
  const t = table.col('t_s'), key = table.col(keyName);
  const groups = Array.from({ length: keys }, () => ({ times: [], start: [], end: [] }));
  for (let r = 0; r < table.n; ) {
    const k = key[r], tt = t[r];
    let e = r + 1;
    while (e < table.n && key[e] === k && t[e] === tt) e++;
    const g = groups[k];
    if (g) {
      const last = g.times.length - 1;
      if (last >= 0 && g.times[last] === tt) g.end[last] = e;  // same block continued
      else { g.times.push(tt); g.start.push(r); g.end.push(e); }
    }
    r = e;
  }
  return groups.map((g) => ({ times: Float64Array.from(g.times), start: g.start, end: g.end }));
}

/** The whole run: world, per-UAV trajectories, metrics, neighbor estimates, UV samples. */
export async function loadRun() {
  const [worldText, summaryText, trajText, metricsText, nbText, uvText] = await Promise.all([
    fetchText('world.json'), fetchText('summary.json', true), fetchText('trajectories.csv'),
    fetchText('metrics.csv', true), fetchText('neighbors.csv', true), fetchText('uv.csv', true),
  ]);
  const world = JSON.parse(worldText);
  const summary = summaryText ? JSON.parse(summaryText) : null;

  // trajectories.csv: one row per UAV per trajectory tick, in time order.
  const tr = parseCsv(trajText, 'trajectories.csv');
  const ta = tr.col('agent'), tt = tr.col('t_s');
  let count = 0;
  for (let r = 0; r < tr.n; r++) count = Math.max(count, ta[r] + 1);
  const timesList = [];
  for (let r = 0; r < tr.n; r++) if (r === 0 || tt[r] !== tt[r - 1]) timesList.push(tt[r]);
  const times = Float64Array.from(timesList);
  const nt = times.length;
  const pos = Array.from({ length: count }, () => new Float32Array(3 * nt));
  const yaw = Array.from({ length: count }, () => new Float32Array(nt));
  const [x, y, z, h] = ['x_m', 'y_m', 'z_m', 'yaw_rad'].map((c) => tr.col(c));
  for (let r = 0, k = -1; r < tr.n; r++) {
    if (r === 0 || tt[r] !== tt[r - 1]) k++;
    const a = ta[r];
    pos[a][3 * k] = x[r]; pos[a][3 * k + 1] = y[r]; pos[a][3 * k + 2] = z[r];
    yaw[a][k] = h[r];
  }

  const metrics = metricsText ? parseCsv(metricsText, 'metrics.csv') : null;
  const neighbors = nbText ? parseCsv(nbText, 'neighbors.csv') : null;
  const uv = uvText ? parseCsv(uvText, 'uv.csv') : null;
  let cameras = world.uvdar?.cameras?.map((c) => c.name) ?? [];
  if (uv && cameras.length === 0) {  // a run recorded before world.json named them
    let m = 0;
    const c = uv.col('camera');
    for (let r = 0; r < uv.n; r++) m = Math.max(m, c[r] + 1);
    cameras = Array.from({ length: m }, (_, k) => `camera ${k}`);
  }
  return {
    world, summary, count, times, pos, yaw, metrics,
    neighbors, neighborIndex: neighbors ? groupByKeyAndTime(neighbors, 'observer', count) : null,
    uv, uvIndex: uv ? groupByKeyAndTime(uv, 'observer', count) : null,
    cameras,
    image: { w: world.uvdar?.image_width_px ?? 752, h: world.uvdar?.image_height_px ?? 480 },
    t0: times[0] ?? 0,
    t1: times[nt - 1] ?? 0,
  };
}

/** The UAV's true pose at time t (linear between trajectory samples; yaw the short way). */
export function poseAt(run, agent, t, out = { x: 0, y: 0, z: 0, yaw: 0 }) {
  const { times, pos, yaw } = run;
  let k = indexAtOrBefore(times, t);
  if (k < 0) k = 0;
  const p = pos[agent], h = yaw[agent];
  if (k >= times.length - 1) {
    out.x = p[3 * k]; out.y = p[3 * k + 1]; out.z = p[3 * k + 2]; out.yaw = h[k];
    return out;
  }
  const f = Math.min(1, Math.max(0, (t - times[k]) / (times[k + 1] - times[k])));
  out.x = p[3 * k] + f * (p[3 * k + 3] - p[3 * k]);
  out.y = p[3 * k + 1] + f * (p[3 * k + 4] - p[3 * k + 1]);
  out.z = p[3 * k + 2] + f * (p[3 * k + 5] - p[3 * k + 2]);
  let d = h[k + 1] - h[k];
  d = Math.atan2(Math.sin(d), Math.cos(d));
  out.yaw = h[k] + f * d;
  return out;
}

/** The observer's sample (neighbors.csv or uv.csv, via its index) nearest at or before t. */
export function sampleAt(index, observer, t) {
  const g = index?.[observer];
  if (!g) return null;
  const k = indexAtOrBefore(g.times, t);
  if (k < 0) return null;
  return { t: g.times[k], start: g.start[k], end: g.end[k] };
}

/** Turns a vector in a UAV's heading frame H (x along its yaw, z up) into the world frame W. */
export function headingToWorld(pose, xh, yh, zh) {
  const c = Math.cos(pose.yaw), s = Math.sin(pose.yaw);
  return [pose.x + c * xh - s * yh, pose.y + s * xh + c * yh, pose.z + zh];
}
