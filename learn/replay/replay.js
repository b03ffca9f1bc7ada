// gaitlab replay page: draws the run described by the JSON in #gaitlab-data with three.js.
// World frame: z up (URDF and gaitlab); times in s. window.gaitlab exposes the state and a few
// controls for scripted checks (the browser test) and for the console.
(function () {
  'use strict';
  const D = JSON.parse(document.getElementById('gaitlab-data').textContent);

  function floats(b64) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }
  function bytesOf(b64) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return bytes;
  }

  // ---- data ------------------------------------------------------------------------------------
  const nf = D.frames.n, nb = D.bodies;
  const ft = floats(D.frames.t), fpose = floats(D.frames.pose);
  const ffeet = floats(D.frames.feet), fforce = floats(D.frames.force);
  const t0 = D.t0, duration = D.duration;
  const nlegs = D.legs.length;
  const events = D.events;  // [t, leg, 1 on / 0 off], in time order
  const legEvents = D.legs.map(() => []);
  for (const e of events) legEvents[e[1]].push(e);

  // ---- scene -----------------------------------------------------------------------------------
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xdfe6ee);
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 500);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 0.75));
  const sun = new THREE.DirectionalLight(0xffffff, 0.7);
  sun.position.set(3, -4, 8);
  scene.add(sun);

  // Ground: the height grid, textured with a 0.5 m chequer so that motion over it is visible.
  (function ground() {
    const g = D.ground, z = floats(g.z);
    const pos = new Float32Array(g.nx * g.ny * 3), uv = new Float32Array(g.nx * g.ny * 2);
    for (let iy = 0; iy < g.ny; ++iy)
      for (let ix = 0; ix < g.nx; ++ix) {
        const k = iy * g.nx + ix, x = g.x0 + ix * g.cell, y = g.y0 + iy * g.cell;
        pos[3 * k] = x; pos[3 * k + 1] = y; pos[3 * k + 2] = z[k];
        uv[2 * k] = x; uv[2 * k + 1] = y;  // one texture repeat per metre: 2 x 2 squares
      }
    const idx = new (g.nx * g.ny > 65535 ? Uint32Array : Uint16Array)(6 * (g.nx - 1) * (g.ny - 1));
    let n = 0;
    for (let iy = 0; iy + 1 < g.ny; ++iy)
      for (let ix = 0; ix + 1 < g.nx; ++ix) {
        const a = iy * g.nx + ix, b = a + 1, c = a + g.nx, d = c + 1;
        idx[n++] = a; idx[n++] = b; idx[n++] = d; idx[n++] = a; idx[n++] = d; idx[n++] = c;
      }
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    geo.setAttribute('uv', new THREE.BufferAttribute(uv, 2));
    geo.setIndex(new THREE.BufferAttribute(idx, 1));
    geo.computeVertexNormals();
    const tex = new THREE.DataTexture(new Uint8Array([205, 209, 196, 178, 182, 170, 178, 182, 170, 205, 209, 196]),
                                      2, 2, THREE.RGBFormat);
    tex.magFilter = THREE.NearestFilter;
    tex.wrapS = tex.wrapT = THREE.RepeatWrapping;
    tex.needsUpdate = true;
    const mesh = new THREE.Mesh(geo, new THREE.MeshLambertMaterial({map: tex}));
    mesh.name = 'ground';
    scene.add(mesh);
  })();

  // Robot: one group per moving body, posed every frame; one group per URDF link inside it.
  const palette = [0x546e7a, 0xd84315, 0x1565c0, 0x2e7d32, 0x6a1b9a];
  const bodyGroups = [];
  for (let b = 0; b < nb; ++b) {
    const g = new THREE.Group();
    g.name = 'body:' + b;
    scene.add(g);
    bodyGroups.push(g);
  }
  function poseOf(obj, p) {
    obj.position.set(p[0], p[1], p[2]);
    obj.quaternion.set(p[4], p[5], p[6], p[3]);  // gaitlab writes w, x, y, z
  }
  const daeManager = new THREE.LoadingManager();
  // A mesh's textures are not carried: every URL a loader asks for becomes a 1x1 white image.
  const WHITE = 'data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAQAAAC1HAwCAAAAC0lEQVR42mP8/x8AAwMCAO+ip1sAAAAASUVORK5CYII=';
  daeManager.setURLModifier(() => WHITE);
  const materials = {};
  function material(color, opacity) {  // one per colour: fewer programs and uploads
    const key = color.getHexString() + opacity;
    if (!materials[key])
      materials[key] = new THREE.MeshLambertMaterial({color, transparent: opacity < 1, opacity});
    return materials[key];
  }
  function ensureNormals(geo) {  // files may carry none, or zeros (many STL writers do)
    const n = geo.attributes.normal;
    let zero = true;
    if (n) for (let i = 0; i < n.array.length && zero; ++i) zero = n.array[i] === 0;
    if (zero) geo.computeVertexNormals();
    return geo;
  }
  function shapeObject(s, color) {
    const mat = material(s.rgba ? new THREE.Color(s.rgba[0], s.rgba[1], s.rgba[2]) : color, s.rgba ? s.rgba[3] : 1);
    let obj;
    if (s.kind === 'box') {
      obj = new THREE.Mesh(new THREE.BoxBufferGeometry(s.size[0], s.size[1], s.size[2]), mat);
    } else if (s.kind === 'sphere') {
      obj = new THREE.Mesh(new THREE.SphereBufferGeometry(s.size[0], 20, 14), mat);
    } else if (s.kind === 'cylinder' || s.kind === 'capsule') {
      const geo = new THREE.CylinderBufferGeometry(s.size[0], s.size[0], s.size[1], 20);
      geo.rotateX(Math.PI / 2);  // three's cylinders run along y, URDF's along z
      obj = new THREE.Group();
      obj.add(new THREE.Mesh(geo, mat));
      if (s.kind === 'capsule')
        for (const end of [-0.5, 0.5]) {
          const cap = new THREE.Mesh(new THREE.SphereBufferGeometry(s.size[0], 16, 10), mat);
          cap.position.z = end * s.size[1];
          obj.add(cap);
        }
    } else if (s.kind === 'mesh') {
      const bytes = bytesOf(D.meshes[s.mesh]);
      obj = new THREE.Group();
      if (s.format === 'stl') {
        obj.add(new THREE.Mesh(ensureNormals(new THREE.STLLoader().parse(bytes.buffer)), mat));
      } else {
        const dae = new THREE.ColladaLoader(daeManager).parse(new TextDecoder().decode(bytes), '');
        // The loader turns a Z_UP file to three's y-up (a -90 deg turn about x); the world here is
        // z-up, so turn back: a Z_UP file ends as written, a Y_UP one stands up.
        dae.scene.quaternion.premultiply(new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(1, 0, 0), Math.PI / 2));
        dae.scene.traverse(m => { if (m.isMesh) ensureNormals(m.geometry); });
        obj.add(dae.scene);
      }
      obj.scale.set(s.scale[0], s.scale[1], s.scale[2]);
    }
    poseOf(obj, s.pose);
    obj.userData.shape = s.kind;
    return obj;
  }
  const linkObjects = [];
  D.links.forEach((l, i) => {
    const g = new THREE.Group();
    g.name = 'link:' + l.name;
    g.userData.link = l.name;
    poseOf(g, l.X_BL);
    const color = new THREE.Color(palette[l.body === 0 ? 0 : 1 + (l.body % (palette.length - 1))]);
    for (const s of l.shapes) g.add(shapeObject(s, color));
    bodyGroups[l.body].add(g);
    linkObjects.push(g);
  });

  // Foot forces as arrows (length: the robot's whole weight = 1.5 standing heights).
  const groundZ = floats(D.ground.z);
  function groundHeightAt(x, y) {
    const g = D.ground, z = groundZ;
    const ix = Math.min(g.nx - 1, Math.max(0, Math.round((x - g.x0) / g.cell)));
    const iy = Math.min(g.ny - 1, Math.max(0, Math.round((y - g.y0) / g.cell)));
    return z[iy * g.nx + ix];
  }
  const h0 = Math.max(0.05, fpose[2] - groundHeightAt(fpose[0], fpose[1]));
  const forceScale = 1.5 * h0 / Math.max(1e-9, D.weight);
  const legColors = [0xc62828, 0x1565c0, 0xef6c00, 0x00838f];
  const arrows = [];
  for (let i = 0; i < nlegs; ++i) {
    const a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, legColors[i % 4]);
    a.name = 'force:' + D.legs[i];
    scene.add(a);
    arrows.push(a);
  }

  // Paths: each foot and the trunk, drawn up to the current frame.
  const paths = new THREE.Group();
  scene.add(paths);
  const pathLines = [];
  function pathLine(get, color) {
    const pos = new Float32Array(nf * 3);
    for (let f = 0; f < nf; ++f) pos.set(get(f), 3 * f);
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    const line = new THREE.Line(geo, new THREE.LineBasicMaterial({color}));
    line.frustumCulled = false;
    paths.add(line);
    pathLines.push(line);
  }
  for (let i = 0; i < nlegs; ++i)
    pathLine(f => [ffeet[(f * nlegs + i) * 3], ffeet[(f * nlegs + i) * 3 + 1], ffeet[(f * nlegs + i) * 3 + 2] + 0.002],
             legColors[i % 4]);
  pathLine(f => [fpose[f * nb * 7], fpose[f * nb * 7 + 1], fpose[f * nb * 7 + 2]], 0x37474f);

  // ---- camera ----------------------------------------------------------------------------------
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  const start = new THREE.Vector3(fpose[0], fpose[1], fpose[2]);
  const dist = Math.max(0.6, 6 * h0);
  function resetCamera() {  // behind and beside the trunk, looking at it
    const p = bodyGroups[0].position.lengthSq() > 0 ? bodyGroups[0].position : start;
    controls.target.copy(p);
    camera.position.set(p.x + 0.55 * dist, p.y - 0.85 * dist, p.z + 0.35 * dist);
    controls.update();
  }
  resetCamera();
  let follow = true;

  function resize() {
    const w = Math.max(1, view.clientWidth), h = Math.max(1, view.clientHeight);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    layoutPlots();
  }

  // ---- plots -----------------------------------------------------------------------------------
  const P = D.plots, pt = floats(P.t);
  const series = P.series.map(s => ({name: s.name, panel: s.panel, v: floats(s.data)}));
  // Each panel: a canvas drawn once (and on resize) and a cursor line over it that moves with t.
  const panels = P.panels.map((title, k) => {
    const box = document.createElement('div');
    box.style.position = 'relative';
    const c = document.createElement('canvas');
    c.title = title;
    const cursor = document.createElement('div');
    cursor.style.cssText = 'position:absolute;top:16px;bottom:2px;width:1px;background:#000;pointer-events:none';
    box.appendChild(c);
    box.appendChild(cursor);
    document.getElementById('plots').appendChild(box);
    return {title, canvas: c, cursor, series: series.filter(s => s.panel === k), base: null};
  });
  const lineColors = ['#c62828', '#1565c0', '#ef6c00', '#00838f', '#6a1b9a', '#2e7d32', '#5d4037', '#455a64',
                      '#ad1457', '#283593', '#9e9d24', '#00695c'];
  function layoutPlots() {
    for (const p of panels) {
      const w = Math.max(200, p.canvas.parentElement.clientWidth), h = p.title.startsWith('gait') ? 150 : 120;
      const r = window.devicePixelRatio || 1;
      p.canvas.width = w * r; p.canvas.height = h * r;
      p.canvas.style.height = h + 'px';
      p.base = drawPanel(p, r);
    }
  }
  const tMin = t0, tMax = t0 + duration;
  function drawPanel(p, r) {
    const c = p.canvas, g = c.getContext('2d'), W = c.width, H = c.height;
    const left = 44 * r, right = 6 * r, top = 16 * r;
    const stance = p.title.startsWith('gait');
    const bottom = (stance ? 14 + 9 * nlegs : 14) * r;
    g.fillStyle = '#fff'; g.fillRect(0, 0, W, H);
    let lo = Infinity, hi = -Infinity;
    for (const s of p.series) for (const v of s.v) { if (v < lo) lo = v; if (v > hi) hi = v; }
    if (!(hi > lo)) { lo -= 1; hi += 1; }
    const pad = 0.05 * (hi - lo); lo -= pad; hi += pad;
    const X = t => left + (W - left - right) * (t - tMin) / Math.max(1e-9, tMax - tMin);
    const Y = v => top + (H - top - bottom) * (hi - v) / (hi - lo);
    g.strokeStyle = '#ccc'; g.lineWidth = r; g.strokeRect(left, top, W - left - right, H - top - bottom);
    g.fillStyle = '#333'; g.font = (11 * r) + 'px sans-serif';
    g.fillText(p.title, left, 12 * r);
    g.fillText(hi.toPrecision(3), 2 * r, top + 9 * r);
    g.fillText(lo.toPrecision(3), 2 * r, H - bottom);
    let legendX = left + 6 * r;
    p.series.forEach((s, k) => {
      g.strokeStyle = lineColors[k % lineColors.length]; g.lineWidth = 1.2 * r; g.beginPath();
      for (let i = 0; i < s.v.length; ++i) {
        const x = X(pt[i]), y = Y(s.v[i]);
        if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
      }
      g.stroke();
      if (p.series.length <= 6) {
        g.fillStyle = g.strokeStyle;
        g.fillText(s.name, legendX, top + 11 * r);
        legendX += g.measureText(s.name).width + 10 * r;
      }
    });
    if (stance) {  // stance bars from the exact contact events
      for (let i = 0; i < nlegs; ++i) {
        const y = H - bottom + (6 + 9 * i) * r;
        g.fillStyle = '#333'; g.fillText(D.legs[i], 2 * r, y + 6 * r);
        g.fillStyle = lineColors[i];
        let on = null;
        for (const e of legEvents[i]) {
          if (e[2] === 1) on = e[0];
          else if (on !== null) { g.fillRect(X(on), y, Math.max(r, X(e[0]) - X(on)), 5 * r); on = null; }
        }
        if (on !== null) g.fillRect(X(on), y, Math.max(r, X(tMax) - X(on)), 5 * r);
      }
    }
    return {X, r};
  }
  function drawCursors(t) {
    for (const p of panels) if (p.base) p.cursor.style.left = (p.base.X(t) / p.base.r).toFixed(1) + 'px';
  }

  // ---- time ------------------------------------------------------------------------------------
  let t = t0, playing = false, rate = 1, ended = false, framesDrawn = 0, last = null;
  function frameAt(time) {  // index i and weight a of the frames around `time`
    let lo = 0, hi = nf - 1;
    if (time <= ft[0]) return [0, 0];
    if (time >= ft[nf - 1]) return [nf - 1, 0];
    while (hi - lo > 1) { const m = (lo + hi) >> 1; if (ft[m] <= time) lo = m; else hi = m; }
    return [lo, (time - ft[lo]) / Math.max(1e-12, ft[hi] - ft[lo])];
  }
  function inContact(leg, time) {
    let on = false;
    for (const e of legEvents[leg]) { if (e[0] > time) break; on = e[2] === 1; }
    return on;
  }
  const qa = new THREE.Quaternion(), qb = new THREE.Quaternion();
  const trunk = new THREE.Vector3(fpose[0], fpose[1], fpose[2]);
  function apply(time) {
    const [i, a] = frameAt(time), j = Math.min(nf - 1, i + 1);
    for (let b = 0; b < nb; ++b) {
      const o = (i * nb + b) * 7, o2 = (j * nb + b) * 7;
      const g = bodyGroups[b];
      g.position.set(fpose[o] + a * (fpose[o2] - fpose[o]), fpose[o + 1] + a * (fpose[o2 + 1] - fpose[o + 1]),
                     fpose[o + 2] + a * (fpose[o2 + 2] - fpose[o + 2]));
      qa.set(fpose[o + 4], fpose[o + 5], fpose[o + 6], fpose[o + 3]);
      qb.set(fpose[o2 + 4], fpose[o2 + 5], fpose[o2 + 6], fpose[o2 + 3]);
      THREE.Quaternion.slerp(qa, qb, g.quaternion, a);
    }
    for (let l = 0; l < nlegs; ++l) {
      const o = (i * nlegs + l) * 3, o2 = (j * nlegs + l) * 3;
      const F = new THREE.Vector3(fforce[o] + a * (fforce[o2] - fforce[o]), fforce[o + 1] + a * (fforce[o2 + 1] - fforce[o + 1]),
                                  fforce[o + 2] + a * (fforce[o2 + 2] - fforce[o + 2]));
      const len = F.length() * forceScale;
      const arrow = arrows[l];
      arrow.visible = forcesOn && inContact(l, time) && len > 1e-4;
      if (arrow.visible) {
        arrow.position.set(ffeet[o] + a * (ffeet[o2] - ffeet[o]), ffeet[o + 1] + a * (ffeet[o2 + 1] - ffeet[o + 1]),
                           ffeet[o + 2] + a * (ffeet[o2 + 2] - ffeet[o + 2]));
        arrow.setDirection(F.normalize());
        arrow.setLength(len, Math.min(0.3 * len, 0.2 * h0), Math.min(0.15 * len, 0.1 * h0));
      }
    }
    for (const line of pathLines) line.geometry.setDrawRange(0, i + 1);
    const before = trunk.clone();
    trunk.copy(bodyGroups[0].position);
    if (follow) {
      const d = trunk.clone().sub(before);
      camera.position.add(d);
      controls.target.add(d);
    }
  }
  let forcesOn = true;
  const slider = document.getElementById('slider'), clock = document.getElementById('clock');
  const playButton = document.getElementById('play');
  function show() {
    apply(t);
    controls.update();
    renderer.render(scene, camera);
    drawCursors(t);
    slider.value = String(Math.round(1000 * (t - t0) / Math.max(1e-9, duration)));
    clock.textContent = 't = ' + t.toFixed(3) + ' / ' + (t0 + duration).toFixed(2) + ' s';
    framesDrawn++;
  }
  function loop(now) {
    if (playing) {
      if (last !== null) t += rate * (now - last) / 1000;
      last = now;
      if (t >= t0 + duration) { t = t0 + duration; playing = false; ended = true; playButton.textContent = 'Play'; }
    }
    show();
    requestAnimationFrame(loop);
  }
  function play() {
    if (t >= t0 + duration) t = t0;
    playing = true; ended = false; last = null; playButton.textContent = 'Pause';
  }
  function pause() { playing = false; playButton.textContent = 'Play'; }
  playButton.onclick = () => (playing ? pause() : play());
  document.getElementById('rate').onchange = e => { rate = parseFloat(e.target.value); };
  slider.oninput = () => { t = t0 + duration * slider.value / 1000; ended = false; };
  document.getElementById('reset').onclick = () => { resetCamera(); show(); };
  document.getElementById('follow').onchange = e => { follow = e.target.checked; };
  document.getElementById('paths').onchange = e => { paths.visible = e.target.checked; };
  document.getElementById('forces').onchange = e => { forcesOn = e.target.checked; };

  // ---- text ------------------------------------------------------------------------------------
  document.getElementById('title').textContent = D.title;
  document.getElementById('facts').textContent = D.robot + ' · ' + D.links.length + ' links · ' +
      duration.toFixed(2) + ' s · ' + D.ground.describe;
  const table = document.getElementById('summary');
  for (const [k, v] of Object.entries(D.summary || {})) {
    if (typeof v === 'object') continue;
    const row = table.insertRow();
    row.insertCell().textContent = k;
    row.insertCell().textContent = typeof v === 'number' ? +v.toPrecision(4) : String(v);
  }
  if (D.notes.length) document.getElementById('notes').textContent = 'Drawn in place of missing geometry: ' + D.notes.join('; ');

  window.addEventListener('resize', resize);
  resize();
  show();
  requestAnimationFrame(loop);

  // ---- for scripted checks -----------------------------------------------------------------------
  function viewWhole() {  // a fixed camera, from the side, that sees the whole trunk path
    follow = false;
    document.getElementById('follow').checked = false;
    const box = new THREE.Box3();
    for (let f = 0; f < nf; ++f) box.expandByPoint(new THREE.Vector3(fpose[f * nb * 7], fpose[f * nb * 7 + 1], fpose[f * nb * 7 + 2]));
    box.expandByScalar(2 * h0);
    const c = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
    const span = Math.max(size.x, size.y, 1.5 * size.z);
    const d = 0.5 * span / Math.tan(camera.fov * Math.PI / 360) * Math.max(1, 1 / camera.aspect) + size.y / 2;
    controls.target.copy(c);
    camera.position.set(c.x, c.y - d, c.z + 0.35 * d);
    controls.update();
    show();
  }
  function screenBox() {  // the robot's bounding box on screen, in CSS pixels of the page
    const box = new THREE.Box3();
    for (const g of bodyGroups) box.expandByObject(g);
    const r = renderer.domElement.getBoundingClientRect();
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (let k = 0; k < 8; ++k) {
      const p = new THREE.Vector3(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y,
                                  k & 4 ? box.max.z : box.min.z).project(camera);
      const x = r.left + (p.x + 1) / 2 * r.width, y = r.top + (1 - p.y) / 2 * r.height;
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
    return [x0, y0, x1, y1];
  }
  window.gaitlab = {
    data: D, scene, camera, controls,
    ready: true,
    loadMs: performance.now(),
    meshShapes: () => {  // [vertices] of every mesh shape drawn
      const out = [];
      scene.traverse(o => {
        if (o.userData.shape !== 'mesh') return;
        let n = 0;
        o.traverse(m => { if (m.isMesh && m.geometry.attributes.position) n += m.geometry.attributes.position.count; });
        out.push(n);
      });
      return out;
    },
    linkNames: () => { const n = []; scene.traverse(o => { if (o.userData.link) n.push(o.userData.link); }); return n; },
    duration, t0,
    time: () => t,
    ended: () => ended,
    framesDrawn: () => framesDrawn,
    seek: time => { t = Math.min(t0 + duration, Math.max(t0, time)); ended = false; show(); },
    play, pause,
    setRate: r => { rate = r; },
    setFollow: f => { follow = f; document.getElementById('follow').checked = f; },
    viewWhole,
    resetCamera: () => { resetCamera(); show(); },
    screenBox,
  };
})();
