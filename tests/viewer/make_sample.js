// Writes a sample viewer data object (a vibrating cantilever) as JSON to stdout: node make_sample.js [--frames T]
'use strict';

// A 1 m cantilever along x, clamped at the origin, of 10 elements sampled 8 times each
// (S = 81), bending in y with its static tip-load shape times a cosine in time: tip amplitude
// 0.1 m, one period over 0.05 s, T = 60 frames (T = 1 gives a single frame at t = 0). The
// sections turn with the slope. A body hangs off the tip; three frames: the world's at the
// origin, the beam's at the tip and the body's at its centre of mass.

const args = process.argv.slice(2);
let T = 60;
if (args.length === 2 && args[0] === '--frames' && /^[1-9][0-9]*$/.test(args[1])) {
  T = Number(args[1]);
} else if (args.length !== 0) {
  process.stderr.write('usage: node make_sample.js [--frames T]\n');
  process.exit(2);
}

const LENGTH = 1;
const SAMPLES = 10 * 8 + 1;
const AMPLITUDE = 0.1;
const PERIOD = 0.05;
const WIDTH = 0.05; // along the section's z axis
const HEIGHT = 0.03; // along the section's y axis
const ROD = 0.15; // tip to the body's centre of mass, along the tip tangent
const RADIUS = 0.04;

// Rounds to 7 significant digits, which keeps the JSON short.
const round = (x) => Number(x.toPrecision(7));

const times = [];
const beam = {
  name: 'beam', width: WIDTH, height: HEIGHT, samples: SAMPLES, p: [], ey: [], ez: [],
};
const body = { name: 'body', radius: RADIUS, cm: [], frame_a: [] };
const frames = ['world.frame_b', 'beam.frame_b', 'body.frame_cm']
  .map((name) => ({ name, p: [], R: [] }));
const min = [Infinity, Infinity, Infinity];
const max = [-Infinity, -Infinity, -Infinity];

// Widens the bounds by the point (x, y, z) give or take r in every direction.
function include(x, y, z, r) {
  [x, y, z].forEach((v, c) => {
    min[c] = Math.min(min[c], v - r);
    max[c] = Math.max(max[c], v + r);
  });
}

for (let i = 0; i < T; ++i) {
  const t = T === 1 ? 0 : (PERIOD * i) / (T - 1);
  times.push(round(t));
  const tip = AMPLITUDE * Math.cos((2 * Math.PI * t) / PERIOD);
  let tipPoint = null;
  let tipAxes = null;
  for (let j = 0; j < SAMPLES; ++j) {
    const xi = j / (SAMPLES - 1);
    const x = xi * LENGTH;
    const y = (tip * (3 * xi * xi - xi * xi * xi)) / 2;
    const slope = (tip * (6 * xi - 3 * xi * xi)) / (2 * LENGTH);
    const n = Math.hypot(1, slope);
    const ex = [1 / n, slope / n, 0];
    const ey = [-slope / n, 1 / n, 0];
    const ez = [0, 0, 1];
    beam.p.push(round(x), round(y), 0);
    beam.ey.push(...ey.map(round));
    beam.ez.push(...ez);
    // The section's corners lie within half its diagonal of the centre line.
    include(x, y, 0, Math.hypot(WIDTH, HEIGHT) / 2);
    if (j === SAMPLES - 1) {
      tipPoint = [x, y, 0];
      tipAxes = [ex, ey, ez];
    }
  }
  const cm = tipPoint.map((v, c) => v + ROD * tipAxes[0][c]);
  body.frame_a.push(...tipPoint.map(round));
  body.cm.push(...cm.map(round));
  include(cm[0], cm[1], cm[2], RADIUS);

  const R = tipAxes.flat().map(round); // rows are the frame's axes
  frames[0].p.push(0, 0, 0);
  frames[0].R.push(1, 0, 0, 0, 1, 0, 0, 0, 1);
  frames[1].p.push(...tipPoint.map(round));
  frames[1].R.push(...R);
  frames[2].p.push(...cm.map(round));
  frames[2].R.push(...R);
}

const sample = {
  title: 'CantileverSample',
  source: 'make_sample.js',
  scale: 50,
  times,
  beams: [beam],
  bodies: [body],
  frames,
  bounds: { min: min.map(round), max: max.map(round) },
};
process.stdout.write(JSON.stringify(sample) + '\n');
