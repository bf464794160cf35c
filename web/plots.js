// Live plots on every page (uPlot, served from /assets/uplot): base height, roll and pitch, and
// the four foot forces over the last 20 s of robot time, from the state stream (app.js
// re-dispatches each state as a `pawlink-state` event). Redrawn at most 10 times a second.
import uPlot from '/assets/uplot/uPlot.esm.js';

const WINDOW_S = 20;
const REDRAW_MS = 100;
const DEG = 180 / Math.PI;

const series = { t: [], height: [], roll: [], pitch: [], fr: [], fl: [], rr: [], rl: [] };
const handle = { points: 0, lastT: null, plots: 0 };
window.pawlinkPlots = handle;

function make(id, title, lines, range) {
  const box = document.getElementById(id);
  if (!box) return null;
  const width = () => Math.max(240, box.clientWidth);
  const options = {
    title,
    width: width(),
    height: 200,
    scales: { x: { time: false }, y: range ? { range } : {} },
    axes: [{ stroke: '#b8bdc7', grid: { stroke: '#2b2f38' } }, { stroke: '#b8bdc7', grid: { stroke: '#2b2f38' } }],
    legend: { live: false },
    series: [{ label: 't (s)' }, ...lines.map(([label, stroke]) => ({ label, stroke, width: 2 }))],
  };
  const plot = new uPlot(options, [[], ...lines.map(() => [])], box);
  new ResizeObserver(() => plot.setSize({ width: width(), height: 200 })).observe(box);
  handle.plots++;
  return plot;
}

const plots = [
  [make('plot-height', 'Base height (m)', [['height', '#ffb020']], [0, 0.4]), ['height']],
  [make('plot-attitude', 'Roll and pitch (°)', [['roll', '#6cb6ff'], ['pitch', '#3ddc84']]), ['roll', 'pitch']],
  [make('plot-forces', 'Foot forces (N)', [['FR', '#ff4d4d'], ['FL', '#ffb020'], ['RR', '#6cb6ff'], ['RL', '#3ddc84']]), ['fr', 'fl', 'rr', 'rl']],
].filter(([plot]) => plot);

function push(state) {
  const last = series.t.at(-1);
  if (last !== undefined && state.t < last - 1) for (const key of Object.keys(series)) series[key].length = 0; // a restarted robot clock
  if (last !== undefined && state.t <= last) return;
  series.t.push(state.t);
  series.height.push(state.base.pos[2]);
  series.roll.push(state.base.rpy[0] * DEG);
  series.pitch.push(state.base.rpy[1] * DEG);
  ['fr', 'fl', 'rr', 'rl'].forEach((leg, i) => series[leg].push(state.foot_force[i]));
  while (series.t.length && series.t[0] < state.t - WINDOW_S) for (const key of Object.keys(series)) series[key].shift();
  handle.points = series.t.length;
  handle.lastT = state.t;
}

let dirty = false;
window.addEventListener('pawlink-state', (e) => {
  try {
    push(e.detail.state);
    dirty = true;
  } catch {
    // A state without the fields plotted is skipped.
  }
});

setInterval(() => {
  if (!dirty) return;
  dirty = false;
  for (const [plot, keys] of plots) plot.setData([series.t, ...keys.map((k) => series[k])]);
}, REDRAW_MS);
