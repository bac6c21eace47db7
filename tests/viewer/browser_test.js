// End-to-end test of a filled flexframe viewer page in headless Chromium: node browser_test.js PAGE.html SCREENSHOT.png [EMPTY_PAGE.html]
'use strict';

/*
 * PAGE.html is a page written by `flexframe view` (or by fill_page.js); EMPTY_PAGE.html, if
 * given, is the built page before filling, which must show its no-data message. The test opens
 * the page from file:// with every other request aborted (and fails if one was made), checks
 * that WebGL really runs (SwiftShader, no GPU needed), plays, steps and screenshots the
 * animation, and exits 1 with a message on the first failed check. It needs viewer/'s npm
 * packages (npm ci in viewer/) and Debian's chromium; FLEXFRAME_CHROMIUM names another binary.
 *
 * By hand, from the top of the source tree:
 *   (cd viewer && npm ci)
 *   cmake -DTEMPLATE=viewer/template.html -DVIEWER_JS=viewer/viewer.js \
 *     -DTHREE_JS=viewer/node_modules/three/build/three.module.js \
 *     -DOUT=/tmp/viewer_page.html -P cmake/make-viewer-page.cmake
 *   node tests/viewer/make_sample.js > /tmp/d.json
 *   node tests/viewer/fill_page.js /tmp/viewer_page.html /tmp/d.json /tmp/page.html
 *   node tests/viewer/browser_test.js /tmp/page.html /tmp/shot.png /tmp/viewer_page.html
 * (make_sample.js --frames 1 makes a single-frame data set.)
 */

const fs = require('fs');
const path = require('path');
const zlib = require('zlib');
const { pathToFileURL } = require('url');

const TIME_LIMIT_MS = 55000; // the whole test
const STEP_TIMEOUT_MS = 15000; // one wait inside it
const VIEWPORT = { width: 1024, height: 700 };
// WebGL without a GPU: ANGLE on SwiftShader, which Chromium no longer falls back to by itself.
const CHROMIUM_ARGS = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'];
// A pixel differs noticeably from another when a channel differs by more than this.
const NOTICEABLE = 32;
const MIN_NON_BACKGROUND = 0.01;
const MIN_FRAME_DIFFERENCE = 0.001;

class TestFailure extends Error {}

function check(condition, message) {
  if (!condition) throw new TestFailure(message);
}

// ---- PNG decoding (8-bit RGB or RGBA, not interlaced, as Chromium writes screenshots) --------

// Returns { width, height, rgb } with rgb holding 3 bytes per pixel, row by row.
function decodePng(png) {
  const signature = Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]);
  check(png.length > 8 && png.subarray(0, 8).equals(signature), 'the screenshot is not a PNG');
  let header = null;
  const data = [];
  for (let at = 8; at + 12 <= png.length;) {
    const length = png.readUInt32BE(at);
    const type = png.toString('latin1', at + 4, at + 8);
    const body = png.subarray(at + 8, at + 8 + length);
    check(body.length === length, 'the screenshot PNG is truncated');
    if (type === 'IHDR') {
      header = { width: body.readUInt32BE(0), height: body.readUInt32BE(4), depth: body[8],
        color: body[9], interlace: body[12] };
    } else if (type === 'IDAT') {
      data.push(body);
    } else if (type === 'IEND') {
      break;
    }
    at += 12 + length;
  }
  check(header !== null && data.length > 0, 'the screenshot PNG has no IHDR or IDAT chunk');
  const channels = { 2: 3, 6: 4 }[header.color];
  check(header.depth === 8 && channels !== undefined && header.interlace === 0,
    `the screenshot PNG is not 8-bit RGB(A) without interlacing (depth ${header.depth}, ` +
    `colour type ${header.color}, interlace ${header.interlace})`);
  const { width, height } = header;
  const stride = width * channels;
  const raw = zlib.inflateSync(Buffer.concat(data));
  check(raw.length === height * (stride + 1), 'the screenshot PNG has the wrong amount of data');

  const rgb = Buffer.alloc(width * height * 3);
  let previous = Buffer.alloc(stride);
  let line = Buffer.alloc(stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const row = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    check(filter <= 4, `the screenshot PNG has an unknown filter ${filter}`);
    for (let x = 0; x < stride; ++x) {
      const left = x >= channels ? line[x - channels] : 0;
      const above = previous[x];
      const corner = x >= channels ? previous[x - channels] : 0;
      let predictor = 0;
      if (filter === 1) predictor = left;
      else if (filter === 2) predictor = above;
      else if (filter === 3) predictor = (left + above) >> 1;
      else if (filter === 4) {
        const estimate = left + above - corner;
        const dl = Math.abs(estimate - left);
        const da = Math.abs(estimate - above);
        const dc = Math.abs(estimate - corner);
        predictor = dl <= da && dl <= dc ? left : da <= dc ? above : corner;
      }
      line[x] = (row[x] + predictor) & 255;
    }
    for (let x = 0; x < width; ++x) {
      line.copy(rgb, (y * width + x) * 3, x * channels, x * channels + 3);
    }
    [previous, line] = [line, previous];
  }
  return { width, height, rgb };
}

// ---- Pixel statistics over the canvas, outside the page's panels -----------------------------

// The pixels not covered by a panel: a list of pixel indices.
function visiblePixels(image, panels) {
  const pixels = [];
  for (let y = 0; y < image.height; ++y) {
    for (let x = 0; x < image.width; ++x) {
      const covered = panels.some((r) => x >= r.left && x < r.right && y >= r.top && y < r.bottom);
      if (!covered) pixels.push(y * image.width + x);
    }
  }
  return pixels;
}

function differs(a, i, b, j) {
  return Math.abs(a[i * 3] - b[j * 3]) > NOTICEABLE ||
    Math.abs(a[i * 3 + 1] - b[j * 3 + 1]) > NOTICEABLE ||
    Math.abs(a[i * 3 + 2] - b[j * 3 + 2]) > NOTICEABLE;
}

// The fraction of the pixels that differ noticeably from the most common colour among them.
function nonBackgroundFraction(image, pixels) {
  const counts = new Map();
  for (const p of pixels) {
    const key = image.rgb.readUIntBE(p * 3, 3);
    counts.set(key, (counts.get(key) || 0) + 1);
  }
  let background = 0;
  let most = 0;
  for (const [key, count] of counts) {
    if (count > most) [background, most] = [key, count];
  }
  const reference = Buffer.alloc(3);
  reference.writeUIntBE(background, 0, 3);
  return pixels.filter((p) => differs(image.rgb, p, reference, 0)).length / pixels.length;
}

// The fraction of the pixels that differ noticeably between two images of the same size.
function differenceFraction(a, b, pixels) {
  return pixels.filter((p) => differs(a.rgb, p, b.rgb, p)).length / pixels.length;
}

// ---- The data --------------------------------------------------------------------------------

// The data object in a filled page, parsed from the page's text independently of the viewer.
function pageData(html, pagePath) {
  const match = /<script>window\.FLEXFRAME_DATA = ([\s\S]*?);<\/script>/.exec(html);
  check(match !== null, `${pagePath} has no window.FLEXFRAME_DATA script`);
  check(match[1] !== '/*FLEXFRAME_DATA*/null', `${pagePath} is the unfilled page: it has no data`);
  let data;
  try {
    data = JSON.parse(match[1]);
  } catch (e) {
    throw new TestFailure(`the data in ${pagePath} is not JSON: ${e.message}`);
  }
  check(data !== null, `${pagePath} has null data`);
  check(Array.isArray(data.times) && data.times.length >= 1, `${pagePath}: the data has no times`);
  return data;
}

// The time index whose positions differ most from those at index 0 (0 when nothing moves).
function mostMovedFrame(data) {
  const T = data.times.length;
  const series = [
    ...(data.beams || []).map((b) => [b.p, b.samples * 3]),
    ...(data.bodies || []).map((b) => [b.cm, 3]),
    ...(data.frames || []).map((f) => [f.p, 3]),
  ];
  let best = 0;
  let bestMove = 0;
  for (let i = 1; i < T; ++i) {
    let move = 0;
    for (const [values, n] of series) {
      for (let k = 0; k < n; ++k) move = Math.max(move, Math.abs(values[i * n + k] - values[k]));
    }
    if (move > bestMove) [best, bestMove] = [i, move];
  }
  return best;
}

// ---- The browser -----------------------------------------------------------------------------

// Opens url in a new page whose every other request is aborted and recorded in the set
// `blocked`; console errors and page errors go to the array `errors`.
async function openPage(context, url, blocked, errors) {
  const page = await context.newPage();
  page.setDefaultTimeout(STEP_TIMEOUT_MS);
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  page.on('request', (r) => {
    if (r.url() !== url) blocked.add(r.url());
  });
  await page.route('**/*', (route) => {
    if (route.request().url() === url) return route.continue();
    blocked.add(route.request().url());
    return route.abort();
  });
  await page.goto(url, { waitUntil: 'load' });
  return page;
}

function checkClean(what, blocked, errors) {
  check(blocked.size === 0,
    `${what} requested other resources (aborted): ${[...blocked].join(', ')}`);
  check(errors.length === 0, `${what} reported errors:\n  ${errors.join('\n  ')}`);
}

// Shows time index i, waits until it has been rendered and composited, and screenshots it.
async function screenshotAt(page, i) {
  const [frame, rendered] = await page.evaluate(
    () => [window.flexframeViewer.frame(), window.flexframeViewer.rendered()]);
  await page.evaluate((index) => window.flexframeViewer.setFrame(index), i);
  if (frame !== i) {
    await page.waitForFunction((n) => window.flexframeViewer.rendered() > n, rendered,
      { polling: 'raf' });
  }
  await page.evaluate(() => new Promise((done) =>
    requestAnimationFrame(() => requestAnimationFrame(done))));
  return page.screenshot();
}

// The page's panels as pixel rectangles, widened by 2 px.
async function panelRectangles(page) {
  return page.evaluate(() => ['info', 'controls', 'message']
    .map((id) => document.getElementById(id))
    .filter((e) => !e.hidden)
    .map((e) => {
      const r = e.getBoundingClientRect();
      const s = window.devicePixelRatio;
      return { left: Math.floor((r.left - 2) * s), top: Math.floor((r.top - 2) * s),
        right: Math.ceil((r.right + 2) * s), bottom: Math.ceil((r.bottom + 2) * s) };
    }));
}

async function testPage(browser, pagePath, screenshotPath) {
  const html = fs.readFileSync(pagePath, 'utf8');
  const data = pageData(html, pagePath);
  const T = data.times.length;
  const url = pathToFileURL(path.resolve(pagePath)).href;
  const context = await browser.newContext({ viewport: VIEWPORT, deviceScaleFactor: 1 });
  const blocked = new Set();
  const errors = [];
  const page = await openPage(context, url, blocked, errors);

  const webgl = await page.evaluate(() => {
    const gl = document.getElementById('view').getContext('webgl2');
    if (!gl) return null;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    return gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER);
  });
  check(webgl !== null, 'the page has no WebGL 2 context (is SwiftShader missing?)');
  await page.waitForFunction(() => window.flexframeViewer && window.flexframeViewer.rendered() > 0)
    .catch(async () => {
      const message = await page.evaluate(() => document.getElementById('message').textContent);
      throw new TestFailure(`the viewer did not start (page message: "${message}"; ` +
        `${errors.join('; ') || 'no errors reported'})`);
    });
  const viewer = (expression) => page.evaluate(`window.flexframeViewer.${expression}`);
  check(await viewer('frames') === T, `flexframeViewer.frames is ${await viewer('frames')}, ` +
    `the data has ${T} times`);
  check(await viewer('frame()') === 0, 'the viewer does not start at frame 0');

  const summary = [`${T} ${T === 1 ? 'frame' : 'frames'}`];
  if (T > 1) {
    const rendered = await viewer('rendered()');
    await viewer('play()');
    check(await viewer('playing()') === true, 'playing() is not true after play()');
    const needed = Math.min(2, T - 1);
    await page.waitForFunction((n) => window.flexframeViewer.frame() >= n, needed,
      { polling: 'raf' }).catch(() => {
      throw new TestFailure(`playback did not reach frame ${needed} within ${STEP_TIMEOUT_MS} ms`);
    });
    await page.waitForTimeout(300);
    await viewer('pause()');
    const reached = await viewer('frame()');
    check(await viewer('playing()') === false, 'playing() is not false after pause()');
    const renders = (await viewer('rendered()')) - rendered;
    check(renders >= needed, `only ${renders} renders while playing past ${needed} frames`);
    summary.push(`advanced 0 -> ${reached}`);
  } else {
    await viewer('play()');
    await page.waitForTimeout(300);
    check(await viewer('playing()') === false && await viewer('frame()') === 0,
      'play() with a single frame started playback or moved the frame');
    check(await page.evaluate(() => document.getElementById('slider').disabled),
      'the slider is not disabled with a single frame');
    summary.push('play does nothing');
  }

  const last = T - 1;
  await viewer(`setFrame(${last})`);
  check(await viewer('frame()') === last,
    `setFrame(${last}) left frame() at ${await viewer('frame()')}`);
  await viewer(`setFrame(${T + 5})`);
  check(await viewer('frame()') === last, `setFrame(${T + 5}) did not clamp to ${last}`);
  const middle = Math.floor(T / 2);
  await viewer(`setFrame(${middle})`);
  const label = await page.evaluate(() => document.getElementById('time').textContent);
  const expected = `t = ${data.times[middle].toFixed(4)} s`;
  check(label === expected,
    `the time label at frame ${middle} is "${label}", expected "${expected}"`);

  const panels = await panelRectangles(page);
  const first = await screenshotAt(page, 0);
  fs.writeFileSync(screenshotPath, first);
  const image = decodePng(first);
  const pixels = visiblePixels(image, panels);
  check(pixels.length > 0.5 * image.width * image.height, 'the panels cover most of the page');
  const drawn = nonBackgroundFraction(image, pixels);
  check(drawn >= MIN_NON_BACKGROUND, `the screenshot is blank: only ${percent(drawn)} of the ` +
    `pixels outside the panels differ from the background (need ${percent(MIN_NON_BACKGROUND)})`);
  summary.push(`${percent(drawn)} non-background pixels`);

  const moved = mostMovedFrame(data);
  if (moved > 0) {
    const other = decodePng(await screenshotAt(page, moved));
    const change = differenceFraction(image, other, pixels);
    check(change >= MIN_FRAME_DIFFERENCE, `frames 0 and ${moved} look the same: ` +
      `${percent(change)} of the pixels differ (need ${percent(MIN_FRAME_DIFFERENCE)})`);
    summary.push(`frames 0 and ${moved} differ in ${percent(change)} of pixels`);
  } else if (T > 1) {
    summary.push('nothing moves in the data: no frames compared');
  }
  checkClean(pagePath, blocked, errors);
  await context.close();
  return summary.join(', ');
}

async function testEmptyPage(browser, pagePath) {
  const url = pathToFileURL(path.resolve(pagePath)).href;
  const context = await browser.newContext({ viewport: VIEWPORT });
  const blocked = new Set();
  const errors = [];
  const page = await openPage(context, url, blocked, errors);
  const [shown, text, viewer] = await page.evaluate(() => {
    const message = document.getElementById('message');
    return [!message.hidden, message.textContent, typeof window.flexframeViewer];
  });
  check(shown && text.includes('No simulation data'),
    `${pagePath} does not show the no-data message (message: "${text}")`);
  check(viewer === 'undefined', `${pagePath} has a flexframeViewer without data`);
  checkClean(pagePath, blocked, errors);
  await context.close();
}

function percent(fraction) {
  return (100 * fraction).toFixed(fraction < 0.01 ? 2 : 1) + '%';
}

async function main() {
  const args = process.argv.slice(2);
  if (args.length < 2 || args.length > 3) {
    process.stderr.write(
      'usage: node browser_test.js PAGE.html SCREENSHOT.png [EMPTY_PAGE.html]\n');
    process.exit(2);
  }
  const [pagePath, screenshotPath, emptyPagePath] = args;
  const started = Date.now();
  const timer = setTimeout(() => {
    process.stderr.write(`viewer test FAILED: not done within ${TIME_LIMIT_MS / 1000} s\n`);
    process.exit(1);
  }, TIME_LIMIT_MS);
  timer.unref();

  const executablePath = process.env.FLEXFRAME_CHROMIUM || '/usr/bin/chromium';
  let browser = null;
  try {
    check(fs.existsSync(executablePath),
      `no Chromium at ${executablePath} (set FLEXFRAME_CHROMIUM)`);
    const modules = path.join(__dirname, '../../viewer/node_modules/playwright-core');
    check(fs.existsSync(modules), `no playwright-core at ${modules}: run npm ci in viewer/`);
    const { chromium } = require(modules);
    browser = await chromium.launch({ executablePath, headless: true, args: CHROMIUM_ARGS,
      timeout: STEP_TIMEOUT_MS });
    const summary = await testPage(browser, pagePath, screenshotPath);
    if (emptyPagePath !== undefined) await testEmptyPage(browser, emptyPagePath);
    const seconds = ((Date.now() - started) / 1000).toFixed(1);
    process.stdout.write(`viewer ok: ${summary} (${seconds} s)\n`);
  } catch (e) {
    process.stderr.write(`viewer test FAILED: ${e instanceof TestFailure ? e.message : e.stack}\n`);
    process.exitCode = 1;
  } finally {
    if (browser) await browser.close();
  }
}

main();
