// flexframe 3-D viewer: animates the simulation in window.FLEXFRAME_DATA with three.js (the global THREE).
(function () {
  'use strict';

  const element = (id) => document.getElementById(id);

  // Shows text in a box in the middle of the page.
  function showMessage(text) {
    const box = element('message');
    box.textContent = text;
    box.hidden = false;
  }

  const data = window.FLEXFRAME_DATA;
  if (data === null || data === undefined) {
    showMessage('No simulation data in this page: it is the page template of the flexframe ' +
      'viewer. "flexframe view RESULTS --out page.html" writes a page with the data in it.');
    return;
  }
  try {
    readData(data);
  } catch (e) {
    showMessage('The simulation data in this page is invalid: ' + e.message);
    return;
  }
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: element('view'), antialias: true });
  } catch (e) {
    showMessage('This browser cannot show the scene: WebGL is not available (' + e.message + ').');
    return;
  }

  // ---- The data ---------------------------------------------------------------------------

  // Checks the data object's shape and replaces its number arrays, in place, by typed arrays:
  // half the memory, and the parsed arrays can be freed.
  function readData(d) {
    d.times = numbers(Float64Array, d.times, 'times');
    const T = d.times.length;
    if (T < 1) throw new Error('times is empty');
    for (let i = 1; i < T; ++i) {
      if (!(d.times[i] >= d.times[i - 1])) throw new Error('times do not increase');
    }
    d.beams = list(d.beams, 'beams');
    d.beams.forEach((b, k) => {
      const where = 'beams[' + k + ']';
      if (!Number.isInteger(b.samples) || b.samples < 2) {
        throw new Error(where + '.samples must be an integer >= 2');
      }
      b.width = checkedLength(b.width, where + '.width');
      b.height = checkedLength(b.height, where + '.height');
      for (const key of ['p', 'ey', 'ez']) {
        b[key] = numbers(Float32Array, b[key], where + '.' + key, T * b.samples * 3);
      }
    });
    d.bodies = list(d.bodies, 'bodies');
    d.bodies.forEach((b, k) => {
      const where = 'bodies[' + k + ']';
      b.radius = checkedLength(b.radius, where + '.radius');
      b.cm = numbers(Float32Array, b.cm, where + '.cm', T * 3);
      b.frame_a = numbers(Float32Array, b.frame_a, where + '.frame_a', T * 3);
    });
    d.frames = list(d.frames, 'frames');
    d.frames.forEach((f, k) => {
      const where = 'frames[' + k + ']';
      f.p = numbers(Float32Array, f.p, where + '.p', T * 3);
      f.R = numbers(Float32Array, f.R, where + '.R', T * 9);
    });
    if (!d.bounds) throw new Error('bounds are missing');
    d.bounds.min = numbers(Float64Array, d.bounds.min, 'bounds.min', 3);
    d.bounds.max = numbers(Float64Array, d.bounds.max, 'bounds.max', 3);
  }

  // An array of objects (missing means empty).
  function list(a, where) {
    if (a === undefined) return [];
    if (!Array.isArray(a)) throw new Error(where + ' is not an array');
    return a;
  }

  // A typed array of Type with the numbers of a, which must have `count` of them if given.
  function numbers(Type, a, where, count) {
    if (!Array.isArray(a)) throw new Error(where + ' is not an array');
    if (count !== undefined && a.length !== count) {
      throw new Error(where + ' has ' + a.length + ' numbers, expected ' + count);
    }
    const typed = Type.from(a);
    if (!typed.every(Number.isFinite)) throw new Error(where + ' has a number that is not finite');
    return typed;
  }

  // A length in metres: a finite number >= 0.
  function checkedLength(x, where) {
    if (typeof x !== 'number' || !(x >= 0) || !Number.isFinite(x)) {
      throw new Error(where + ' must be a number >= 0');
    }
    return x;
  }

  const times = data.times;
  const T = times.length;

  // The box of everything drawn; a degenerate one is widened so that the camera can be placed.
  const boxMin = new THREE.Vector3().fromArray(data.bounds.min);
  const boxMax = new THREE.Vector3().fromArray(data.bounds.max);
  const center = boxMin.clone().add(boxMax).multiplyScalar(0.5);
  if (!(boxMin.distanceTo(boxMax) > 0)) {
    boxMin.subScalar(0.5);
    boxMax.addScalar(0.5);
  }
  const diagonal = boxMin.distanceTo(boxMax);
  // Sizes below this are drawn at this size, so that a zero section or radius stays visible.
  const minimumSize = 0.002 * diagonal;

  // ---- The scene --------------------------------------------------------------------------

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf3f4f6);
  scene.add(new THREE.HemisphereLight(0xffffff, 0xaeb3bb, 1.8));

  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  scene.add(camera);
  // A head light: it moves with the camera, so the side of the model in view is always lit.
  const headLight = new THREE.DirectionalLight(0xffffff, 2.0);
  headLight.position.set(-0.3, 0.4, 1);
  camera.add(headLight);
  camera.add(headLight.target);

  const palette = [0x3b78b0, 0xe0803a, 0x3e9d5b, 0xc04848, 0x7f62ad, 0x2a9fa6, 0xc4a136,
    0x8a5a44, 0xd462a6, 0x6b7785];
  const colorOf = (k) => palette[k % palette.length];

  function material(color) {
    return new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.05,
      side: THREE.DoubleSide });
  }

  // A triad of lines along x (red), y (green) and z (blue), each `size` long.
  function triadGeometry(size) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(
      [0, 0, 0, size, 0, 0, 0, 0, 0, 0, size, 0, 0, 0, 0, 0, 0, size], 3));
    geometry.setAttribute('color', new THREE.Float32BufferAttribute(
      [1, 0, 0, 1, 0, 0, 0, 0.6, 0, 0, 0.6, 0, 0, 0, 1, 0, 0, 1], 3));
    return geometry;
  }
  const triadMaterial = new THREE.LineBasicMaterial({ vertexColors: true });

  // Corners of a section in its (y, z) axes, in units of half the height and half the width,
  // going round positively about the section's x axis; side k joins corner k to corner k + 1,
  // and its outward normal is NORMAL_Y[k] ey + NORMAL_Z[k] ez.
  const CORNER_Y = [-1, 1, 1, -1];
  const CORNER_Z = [-1, -1, 1, 1];
  const NORMAL_Y = [0, 1, 0, -1];
  const NORMAL_Z = [-1, 0, 1, 0];

  // A beam: a closed rectangular tube through its samples and its centre line. Each side has
  // its own two vertices per sample (flat shading across the corners), each end cap four.
  function makeBeam(beam, color) {
    const S = beam.samples;
    const halfHeight = Math.max(beam.height, minimumSize) / 2;
    const halfWidth = Math.max(beam.width, minimumSize) / 2;
    const startCap = 8 * S;
    const endCap = startCap + 4;
    const vertexCount = endCap + 4;

    const positions = new THREE.BufferAttribute(new Float32Array(vertexCount * 3), 3);
    const normals = new THREE.BufferAttribute(new Float32Array(vertexCount * 3), 3);
    positions.setUsage(THREE.DynamicDrawUsage);
    normals.setUsage(THREE.DynamicDrawUsage);
    const index = [];
    for (let k = 0; k < 4; ++k) {
      for (let j = 0; j + 1 < S; ++j) {
        const a = (j * 4 + k) * 2;
        const d = ((j + 1) * 4 + k) * 2;
        index.push(a, a + 1, d + 1, a, d + 1, d);
      }
    }
    index.push(startCap, startCap + 2, startCap + 1, startCap, startCap + 3, startCap + 2);
    index.push(endCap, endCap + 1, endCap + 2, endCap, endCap + 2, endCap + 3);
    const tube = new THREE.BufferGeometry();
    tube.setAttribute('position', positions);
    tube.setAttribute('normal', normals);
    tube.setIndex(index);
    const mesh = new THREE.Mesh(tube, material(color));
    mesh.frustumCulled = false;

    // The centre line is drawn over the tube, so that it shows where the samples are.
    const linePositions = new THREE.BufferAttribute(new Float32Array(S * 3), 3);
    linePositions.setUsage(THREE.DynamicDrawUsage);
    const lineGeometry = new THREE.BufferGeometry();
    lineGeometry.setAttribute('position', linePositions);
    const line = new THREE.Line(lineGeometry,
      new THREE.LineBasicMaterial({ color: 0x1f2933, depthTest: false }));
    line.frustumCulled = false;
    line.renderOrder = 1;
    scene.add(mesh, line);

    const pos = positions.array;
    const nor = normals.array;
    const corners = new Float32Array(12);

    // Writes vertex v at corner c of `corners` with normal (nx, ny, nz).
    function vertex(v, c, nx, ny, nz) {
      pos[v * 3] = corners[c * 3];
      pos[v * 3 + 1] = corners[c * 3 + 1];
      pos[v * 3 + 2] = corners[c * 3 + 2];
      nor[v * 3] = nx;
      nor[v * 3 + 1] = ny;
      nor[v * 3 + 2] = nz;
    }

    // Moves the tube and the line to time index i.
    function update(i) {
      const p = beam.p;
      const ey = beam.ey;
      const ez = beam.ez;
      for (let j = 0; j < S; ++j) {
        const o = (i * S + j) * 3;
        const yx = ey[o], yy = ey[o + 1], yz = ey[o + 2];
        const zx = ez[o], zy = ez[o + 1], zz = ez[o + 2];
        for (let c = 0; c < 4; ++c) {
          const y = CORNER_Y[c] * halfHeight;
          const z = CORNER_Z[c] * halfWidth;
          corners[c * 3] = p[o] + yx * y + zx * z;
          corners[c * 3 + 1] = p[o + 1] + yy * y + zy * z;
          corners[c * 3 + 2] = p[o + 2] + yz * y + zz * z;
        }
        for (let k = 0; k < 4; ++k) {
          const nx = yx * NORMAL_Y[k] + zx * NORMAL_Z[k];
          const ny = yy * NORMAL_Y[k] + zy * NORMAL_Z[k];
          const nz = yz * NORMAL_Y[k] + zz * NORMAL_Z[k];
          vertex((j * 4 + k) * 2, k, nx, ny, nz);
          vertex((j * 4 + k) * 2 + 1, (k + 1) & 3, nx, ny, nz);
        }
        if (j === 0 || j === S - 1) {
          // The section's x axis, ey × ez, is the end cap's outward normal at the far end.
          const sign = j === 0 ? -1 : 1;
          const xx = sign * (yy * zz - yz * zy);
          const xy = sign * (yz * zx - yx * zz);
          const xz = sign * (yx * zy - yy * zx);
          const cap = j === 0 ? startCap : endCap;
          for (let c = 0; c < 4; ++c) vertex(cap + c, c, xx, xy, xz);
        }
        linePositions.array[j * 3] = p[o];
        linePositions.array[j * 3 + 1] = p[o + 1];
        linePositions.array[j * 3 + 2] = p[o + 2];
      }
      positions.needsUpdate = true;
      normals.needsUpdate = true;
      linePositions.needsUpdate = true;
    }
    return update;
  }

  // A body: a sphere at its centre of mass and a thin rod from its frame_a to it.
  const unitRod = new THREE.CylinderGeometry(1, 1, 1, 16); // along y, centred at the origin
  const rodAxis = new THREE.Vector3(0, 1, 0);
  const rodDirection = new THREE.Vector3();
  function makeBody(body, color) {
    const radius = Math.max(body.radius, minimumSize);
    const look = material(color);
    const sphere = new THREE.Mesh(new THREE.SphereGeometry(radius, 32, 16), look);
    const rod = new THREE.Mesh(unitRod, look);
    const rodRadius = Math.max(0.25 * radius, minimumSize);
    sphere.frustumCulled = false;
    rod.frustumCulled = false;
    scene.add(sphere, rod);

    // Moves the sphere and the rod to time index i.
    function update(i) {
      const o = i * 3;
      const cm = body.cm;
      const a = body.frame_a;
      sphere.position.set(cm[o], cm[o + 1], cm[o + 2]);
      rodDirection.set(cm[o] - a[o], cm[o + 1] - a[o + 1], cm[o + 2] - a[o + 2]);
      const rodLength = rodDirection.length();
      rod.visible = rodLength > 1e-9 * diagonal;
      if (!rod.visible) return;
      rod.position.set(a[o], a[o + 1], a[o + 2]).addScaledVector(rodDirection, 0.5);
      rod.quaternion.setFromUnitVectors(rodAxis, rodDirection.divideScalar(rodLength));
      rod.scale.set(rodRadius, rodLength, rodRadius);
    }
    return update;
  }

  // A frame: a small triad at its origin, its axes being the rows of R.
  const frameTriad = triadGeometry(0.03 * diagonal);
  function makeFrame(frame) {
    const triad = new THREE.LineSegments(frameTriad, triadMaterial);
    triad.matrixAutoUpdate = false;
    triad.frustumCulled = false;
    scene.add(triad);
    const m = triad.matrix.elements; // column-major: columns are the axes, then the origin

    // Moves the triad to time index i.
    function update(i) {
      const R = frame.R;
      const p = frame.p;
      const r = i * 9;
      const o = i * 3;
      m[0] = R[r]; m[1] = R[r + 1]; m[2] = R[r + 2];
      m[4] = R[r + 3]; m[5] = R[r + 4]; m[6] = R[r + 5];
      m[8] = R[r + 6]; m[9] = R[r + 7]; m[10] = R[r + 8];
      m[12] = p[o]; m[13] = p[o + 1]; m[14] = p[o + 2];
      triad.matrixWorldNeedsUpdate = true;
    }
    return update;
  }

  scene.add(new THREE.LineSegments(triadGeometry(0.15 * diagonal), triadMaterial));
  const updaters = [
    ...data.beams.map((b, k) => makeBeam(b, colorOf(k))),
    ...data.bodies.map((b, k) => makeBody(b, colorOf(data.beams.length + k))),
    ...data.frames.map(makeFrame),
  ];

  // ---- The camera and the mouse -----------------------------------------------------------

  // The camera looks at view.target from the direction given by azimuth (about y, from +z
  // towards +x) and elevation, from view.distance away.
  const START_AZIMUTH = 0.4;
  const START_ELEVATION = 0.25;
  // fitted: the view is the reset one, refitted when the window changes shape.
  const view = { target: new THREE.Vector3(), azimuth: 0, elevation: 0, distance: 1,
    fitted: false };
  const right = new THREE.Vector3();
  const up = new THREE.Vector3();
  const back = new THREE.Vector3();
  const corner = new THREE.Vector3();

  // Sets right, up and back to the camera's axes in world coordinates.
  function cameraAxes() {
    const sa = Math.sin(view.azimuth), ca = Math.cos(view.azimuth);
    const se = Math.sin(view.elevation), ce = Math.cos(view.elevation);
    right.set(ca, 0, -sa);
    up.set(-se * sa, ce, -se * ca);
    back.set(ce * sa, se, ce * ca);
  }

  function placeCamera() {
    cameraAxes();
    camera.position.copy(view.target).addScaledVector(back, view.distance);
    camera.up.copy(up);
    camera.lookAt(view.target);
    camera.near = view.distance / 100;
    camera.far = view.distance + 10 * diagonal;
    camera.updateProjectionMatrix();
    requestRender();
  }

  // The distance at which the whole bounding box is in view, with a margin for the panels.
  function fittingDistance() {
    const tanVertical = Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2);
    const tanHorizontal = tanVertical * camera.aspect;
    let distance = 0;
    for (let c = 0; c < 8; ++c) {
      corner.set(c & 1 ? boxMax.x : boxMin.x, c & 2 ? boxMax.y : boxMin.y,
        c & 4 ? boxMax.z : boxMin.z).sub(center);
      const depth = corner.dot(back);
      distance = Math.max(distance, depth + Math.abs(corner.dot(right)) / tanHorizontal,
        depth + Math.abs(corner.dot(up)) / tanVertical);
    }
    return 1.2 * distance;
  }

  function resetView() {
    view.target.copy(center);
    view.azimuth = START_AZIMUTH;
    view.elevation = START_ELEVATION;
    cameraAxes();
    view.distance = fittingDistance();
    view.fitted = true;
    placeCamera();
  }

  function resize() {
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.setSize(window.innerWidth, window.innerHeight, false);
    camera.aspect = window.innerWidth / Math.max(window.innerHeight, 1);
    camera.updateProjectionMatrix();
    if (view.fitted) resetView();
    requestRender();
  }

  // Drag rotates about the target, right- or middle-drag (or shift-drag) pans, wheel zooms.
  function setUpMouse(canvas) {
    let drag = null;
    canvas.addEventListener('pointerdown', (e) => {
      drag = { pan: e.button !== 0 || e.shiftKey, x: e.clientX, y: e.clientY };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x;
      const dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      view.fitted = false;
      if (drag.pan) {
        // World length of one pixel at the target's depth.
        const pixel = 2 * view.distance * Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2) /
          Math.max(canvas.clientHeight, 1);
        view.target.addScaledVector(right, -dx * pixel).addScaledVector(up, dy * pixel);
      } else {
        const limit = Math.PI / 2 - 0.01;
        view.azimuth -= dx * 0.008;
        view.elevation = Math.min(limit, Math.max(-limit, view.elevation + dy * 0.008));
      }
      placeCamera();
    });
    const endDrag = () => { drag = null; };
    canvas.addEventListener('pointerup', endDrag);
    canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      const pixels = e.deltaY * (e.deltaMode === 1 ? 33 : e.deltaMode === 2 ? 800 : 1);
      view.fitted = false;
      view.distance = Math.min(100 * diagonal,
        Math.max(0.01 * diagonal, view.distance * Math.exp(pixels * 0.0015)));
      placeCamera();
    }, { passive: false });
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
    canvas.addEventListener('dblclick', resetView);
  }

  // ---- Playback ---------------------------------------------------------------------------

  const playButton = element('play');
  const slider = element('slider');
  const timeLabel = element('time');
  const frameLabel = element('frame');
  const speedSelect = element('speed');
  const t0 = times[0];
  const duration = times[T - 1] - t0;

  let frame = -1; // the time index shown
  let playing = false;
  let playTime = t0; // the simulated time reached when playing in real time
  let speed = 'every'; // 'every' (one time index per displayed frame) or a real-time factor
  let needsRender = true;
  let rendered = 0;
  let lastTick = null;

  function requestRender() {
    needsRender = true;
  }

  // The last time index whose time is <= t (binary search).
  function indexAt(t) {
    let lo = 0;
    let hi = T - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  function showFrame(i) {
    if (i === frame) return;
    frame = i;
    for (const update of updaters) update(i);
    slider.value = String(i);
    timeLabel.textContent = 't = ' + times[i].toFixed(4) + ' s';
    frameLabel.textContent = 'frame ' + (i + 1) + ' / ' + T;
    requestRender();
  }

  function setFrame(i) {
    const index = Math.min(T - 1, Math.max(0, Math.round(Number(i))));
    if (Number.isNaN(index)) return;
    playTime = times[index];
    showFrame(index);
  }

  function play() {
    if (T < 2 || playing) return;
    playing = true;
    playButton.textContent = '❚❚ Pause';
  }

  function pause() {
    playing = false;
    playButton.textContent = '▶ Play';
  }

  // Moves playback on by dt seconds of wall-clock time, looping at the end.
  function advance(dt) {
    if (speed === 'every' || !(duration > 0)) {
      setFrame((frame + 1) % T);
      return;
    }
    playTime += dt * speed;
    if (playTime > t0 + duration) playTime = t0 + (playTime - t0 - duration) % duration;
    showFrame(indexAt(playTime));
  }

  function tick(now) {
    requestAnimationFrame(tick);
    if (playing) advance(lastTick === null ? 0 : Math.min((now - lastTick) / 1000, 0.1));
    lastTick = now;
    if (needsRender) {
      renderer.render(scene, camera);
      ++rendered;
      needsRender = false;
    }
  }

  // ---- The page ---------------------------------------------------------------------------

  function swatch(color) {
    const box = document.createElement('span');
    box.className = 'swatch';
    box.style.background = color;
    return box;
  }

  // A legend line: a colour swatch, a name and, greyed, what it is.
  function legendItem(color, name, what) {
    const note = document.createElement('span');
    note.className = 'note';
    note.textContent = what;
    const item = document.createElement('li');
    item.append(swatch(color), name, ' ', note);
    element('legend').append(item);
  }

  function setUpPage() {
    const title = String(data.title || 'simulation');
    document.title = title + ' – flexframe viewer';
    element('title').textContent = title;
    element('source').textContent = (data.source ? data.source + ', ' : '') +
      (T === 1 ? '1 frame, t = ' + t0.toFixed(4) + ' s' : T + ' frames, t = ' + t0.toFixed(4) +
        ' … ' + times[T - 1].toFixed(4) + ' s');
    const hex = (c) => '#' + c.toString(16).padStart(6, '0');
    const lengthText = (x) => Number(x.toPrecision(3)) + ' m';
    data.beams.forEach((b, k) => legendItem(hex(colorOf(k)), String(b.name),
      'beam, ' + lengthText(b.width) + ' wide × ' + lengthText(b.height) + ' high'));
    data.bodies.forEach((b, k) => legendItem(hex(colorOf(data.beams.length + k)),
      String(b.name), 'body, radius ' + lengthText(b.radius)));
    const axes = 'linear-gradient(90deg, #e00 33%, #090 33% 67%, #00f 67%)';
    if (data.frames.length > 0) {
      legendItem(axes, data.frames.length + (data.frames.length === 1 ? ' frame' : ' frames'),
        'x red, y green, z blue');
    }
    legendItem(axes, 'world axes', 'at the origin');
    if (typeof data.scale === 'number') {
      element('scale').textContent = 'deformation ×' + data.scale;
    }
    slider.max = String(T - 1);

    // The default speed: the fastest real-time factor that plays for at least 2 s, else
    // every frame.
    const factor = [1, 0.25, 0.1].find((s) => duration / s >= 2);
    speed = factor === undefined ? 'every' : factor;
    speedSelect.value = String(speed);

    if (T < 2) {
      playButton.disabled = true;
      slider.disabled = true;
      speedSelect.disabled = true;
    }
    playButton.addEventListener('click', () => {
      if (playing) pause();
      else play();
      playButton.blur(); // so that space and the arrows go on working on the page
    });
    slider.addEventListener('input', () => {
      pause();
      setFrame(slider.valueAsNumber);
    });
    speedSelect.addEventListener('change', () => {
      speed = speedSelect.value === 'every' ? 'every' : Number(speedSelect.value);
      playTime = times[frame];
      speedSelect.blur();
    });
    document.addEventListener('keydown', (e) => {
      const control = e.target.tagName;
      if (control === 'SELECT' || e.altKey || e.ctrlKey || e.metaKey) return;
      if (e.code === 'Space') {
        if (control === 'BUTTON') return; // its own click toggles
        e.preventDefault();
        if (playing) pause();
        else play();
      } else if (e.code === 'ArrowLeft' || e.code === 'ArrowRight') {
        if (control === 'INPUT') return; // the slider steps itself
        e.preventDefault();
        pause();
        setFrame(frame + (e.code === 'ArrowRight' ? 1 : -1));
      }
    });
    window.addEventListener('resize', resize);
    element('info').hidden = false;
    element('controls').hidden = false;
  }

  setUpPage();
  setUpMouse(renderer.domElement);
  resize();
  resetView();
  setFrame(0);
  requestAnimationFrame(tick);

  window.flexframeViewer = {
    frame: () => frame,
    frames: T,
    playing: () => playing,
    play,
    pause,
    setFrame,
    rendered: () => rendered,
  };
})();
