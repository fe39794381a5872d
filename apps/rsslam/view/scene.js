// The 3D view of the report: three.js (WebGL) with OrbitControls. Everything of a run is
// already in the aligned frame (data.js); this file only builds the objects and moves the
// replayed cameras. It renders on demand (a change of view, a control, the slider), not in a
// loop, so an idle report costs nothing.
window.RsslamScene = (function () {
  'use strict';
  const LOD_POINTS = 150000;  // drawn while the view is being dragged

  function decode(b64, Type) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  function bounds(arrays) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const a of arrays) {
      for (let i = 0; i + 2 < a.length; i += 3) {
        for (let k = 0; k < 3; ++k) {
          if (!isFinite(a[i + k])) continue;
          lo[k] = Math.min(lo[k], a[i + k]);
          hi[k] = Math.max(hi[k], a[i + k]);
        }
      }
    }
    return isFinite(lo[0]) ? {lo: lo, hi: hi} : null;
  }

  // Corners of the image plane at depth d in the camera (x right, y down, z forward).
  function frustumCorners(cam, d) {
    const w = cam ? cam.width : 640, h = cam ? cam.height : 480;
    const fx = cam ? cam.fx : 500, fy = cam ? cam.fy : 500;
    const cx = cam ? cam.cx : w / 2, cy = cam ? cam.cy : h / 2;
    return [[0, 0], [w, 0], [w, h], [0, h]].map(
        uv => new THREE.Vector3((uv[0] - cx) / fx * d, (uv[1] - cy) / fy * d, d));
  }

  // 8 segments (apex to corners, the image rectangle) of the camera at pose k of `poses`.
  function writeFrustum(out, offset, poses, k, corners) {
    const p = new THREE.Vector3(poses.p[3 * k], poses.p[3 * k + 1], poses.p[3 * k + 2]);
    const q = new THREE.Quaternion(poses.q[4 * k], poses.q[4 * k + 1], poses.q[4 * k + 2],
                                   poses.q[4 * k + 3]);
    const c = corners.map(v => v.clone().applyQuaternion(q).add(p));
    const segs = [p, c[0], p, c[1], p, c[2], p, c[3], c[0], c[1], c[1], c[2], c[2], c[3], c[3], c[0]];
    for (let i = 0; i < 16; ++i) {
      out[offset + 3 * i] = segs[i].x;
      out[offset + 3 * i + 1] = segs[i].y;
      out[offset + 3 * i + 2] = segs[i].z;
    }
  }

  function lineObject(positions, color, segments) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    const m = new THREE.LineBasicMaterial({color: color});
    return segments ? new THREE.LineSegments(g, m) : new THREE.Line(g, m);
  }

  function keyframeColour(k, out) {
    // Golden-angle hues: neighbouring keyframes get distinct colours.
    return out.setHSL(((k * 0.618033988749895) % 1 + 1) % 1, 0.75, 0.55);
  }

  function Scene(canvas, report, colors) {
    this.report = report;
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true});
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x15191c);
    this.layers = [];
    this.pointSize = 2;
    this.budget = 1;
    this.colourMode = 'grey';
    this.dragging = false;
    this.lastInfo = null;
    this.measure();
    report.runs.forEach((run, i) => this.layers.push(this.buildRun(run, colors[i % colors.length])));
    this.gt = null;
    if (report.gt) {
      this.gt = lineObject(new Float32Array(report.gt.p), 0xffffff, false);
      this.gt.renderOrder = 1;
      this.scene.add(this.gt);
    }
    this.setupCamera();
    this.resize();
    window.addEventListener('resize', () => { this.resize(); this.requestRender(); });
    this.render();
  }

  // Per-axis 5 % and 95 % quantiles of a prefix of the points (the order is shuffled, so a
  // prefix is a uniform sample): the map's extent without its far outliers.
  function robustBounds(xyzs) {
    const axes = [[], [], []];
    for (const xyz of xyzs) {
      const n = Math.min(xyz.length / 3, 20000);
      for (let i = 0; i < n; ++i) for (let k = 0; k < 3; ++k) axes[k].push(xyz[3 * i + k]);
    }
    if (axes[0].length < 20) return null;
    const q = (a, f) => a[Math.floor(f * (a.length - 1))];
    const lo = [], hi = [];
    for (const a of axes) {
      a.sort((x, y) => x - y);
      lo.push(q(a, 0.05));
      hi.push(q(a, 0.95));
    }
    return {lo: lo, hi: hi};
  }

  function union(a, b) {
    if (!a) return b;
    if (!b) return a;
    return {lo: a.lo.map((v, k) => Math.min(v, b.lo[k])), hi: a.hi.map((v, k) => Math.max(v, b.hi[k]))};
  }

  const diagonal = b => Math.hypot(b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]);

  // The view covers the trajectories and the bulk of the map; frusta scale with the paths.
  Scene.prototype.measure = function () {
    const arrays = [];
    for (const run of this.report.runs) arrays.push(run.trajectory.p, run.keyframes.p);
    if (this.report.gt) arrays.push(this.report.gt.p);
    this.xyz = this.report.runs.map(r => (r.points.embedded > 0 ? decode(r.points.xyz, Float32Array)
                                                                 : new Float32Array(0)));
    const paths = bounds(arrays);
    let b = union(paths, robustBounds(this.xyz));
    if (!b) b = {lo: [-1, -1, -1], hi: [1, 1, 1]};
    const centre = x => new THREE.Vector3((x.lo[0] + x.hi[0]) / 2, (x.lo[1] + x.hi[1]) / 2,
                                          (x.lo[2] + x.hi[2]) / 2);
    // Looked at: between the paths and the map, nearer the paths (the path is what moved).
    this.centre = paths ? centre(paths).lerp(centre(b), 0.3) : centre(b);
    this.size = Math.max(diagonal(b), 1e-3);
    const pathSize = paths ? diagonal(paths) : 0;
    // Visible in the first view even when the path is short beside the map.
    this.frustumDepth = Math.max(0.06 * pathSize, 0.03 * this.size);
  };

  Scene.prototype.buildRun = function (run, color) {
    const layer = {run: run, color: new THREE.Color(color)};
    const pts = run.points;
    const g = new THREE.BufferGeometry();
    const xyz = this.xyz[this.layers.length];
    g.setAttribute('position', new THREE.BufferAttribute(xyz, 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(xyz.length), 3));
    layer.grey = pts.embedded > 0 ? decode(pts.grey, Uint8Array) : new Uint8Array(0);
    layer.kf = pts.keyframe && pts.embedded > 0 ? decode(pts.keyframe, Uint16Array) : null;
    layer.points = new THREE.Points(g, new THREE.PointsMaterial(
        {size: this.pointSize, sizeAttenuation: false, vertexColors: THREE.VertexColors}));
    this.scene.add(layer.points);
    layer.trajectory = lineObject(new Float32Array(run.trajectory.p), color, false);
    this.scene.add(layer.trajectory);
    layer.corners = frustumCorners(run.camera, this.frustumDepth);
    const nk = run.keyframes.t.length;
    const fr = new Float32Array(48 * nk);
    for (let k = 0; k < nk; ++k) writeFrustum(fr, 48 * k, run.keyframes, k, layer.corners);
    layer.frusta = lineObject(fr, color, true);
    this.scene.add(layer.frusta);
    layer.active = lineObject(new Float32Array(48), 0xffeb3b, true);
    layer.active.visible = false;
    this.scene.add(layer.active);
    const big = frustumCorners(run.camera, 1.6 * this.frustumDepth);
    layer.bigCorners = big;
    layer.current = lineObject(new Float32Array(48), color, true);
    layer.current.visible = false;
    this.scene.add(layer.current);
    layer.frameIndex = -1;
    this.prepareFrames(layer);
    this.colourPoints(layer);
    return layer;
  };

  // Frames of the replay; a run without frames.csv replays its trajectory.
  Scene.prototype.prepareFrames = function (layer) {
    const run = layer.run;
    let f = run.frames;
    if (!f || f.t.length === 0) {
      const n = run.trajectory.t.length;
      f = {t: run.trajectory.t, state: new Array(n).fill(0), keyframe: new Array(n).fill(-1),
           good: new Array(n).fill(NaN), pose: Array.from({length: n}, (_, i) => i)};
    }
    layer.frames = f;
    layer.lastPose = [];
    let last = -1;
    for (let i = 0; i < f.t.length; ++i) {
      if (f.pose[i] >= 0) last = f.pose[i];
      layer.lastPose.push(last);
    }
  };

  Scene.prototype.colourPoints = function (layer) {
    const col = layer.points.geometry.attributes.color;
    const a = col.array, c = new THREE.Color();
    const byKeyframe = this.colourMode === 'keyframe' && layer.kf;
    for (let i = 0; i < layer.grey.length; ++i) {
      if (byKeyframe && layer.kf[i] !== 65535) {
        keyframeColour(layer.kf[i], c);
        a[3 * i] = c.r; a[3 * i + 1] = c.g; a[3 * i + 2] = c.b;
      } else {
        a[3 * i] = a[3 * i + 1] = a[3 * i + 2] = layer.grey[i] / 255;
      }
    }
    col.needsUpdate = true;
  };

  Scene.prototype.setupCamera = function () {
    const up = new THREE.Vector3().fromArray(this.report.up || [0, 0, 1]).normalize();
    // Look the way the cameras mostly looked, from behind and above them.
    const view = new THREE.Vector3();
    for (const run of this.report.runs) {
      const q = run.trajectory.q;
      for (let k = 0; k + 3 < q.length; k += 4) {
        view.add(new THREE.Vector3(0, 0, 1).applyQuaternion(
            new THREE.Quaternion(q[k], q[k + 1], q[k + 2], q[k + 3])));
      }
    }
    view.addScaledVector(up, -view.dot(up));
    if (view.length() < 1e-6) view.set(1, 0, 0).addScaledVector(up, -up.x);
    view.normalize();
    this.camera = new THREE.PerspectiveCamera(50, 1, this.size * 1e-3, this.size * 100);
    this.camera.up.copy(up);
    this.home = {
      target: this.centre.clone(),
      eye: this.centre.clone().addScaledVector(view, -0.35 * this.size).addScaledVector(up, 0.45 * this.size),
    };
    this.controls = new THREE.OrbitControls(this.camera, this.canvas);
    this.controls.screenSpacePanning = true;
    this.controls.addEventListener('change', () => this.requestRender());
    this.controls.addEventListener('start', () => { this.dragging = true; this.applyBudget(); });
    this.controls.addEventListener('end', () => { this.dragging = false; this.applyBudget(); this.requestRender(); });
    this.resetView();
  };

  Scene.prototype.resetView = function () {
    this.camera.position.copy(this.home.eye);
    this.controls.target.copy(this.home.target);
    this.controls.update();
    this.requestRender();
  };

  Scene.prototype.resize = function () {
    const w = Math.max(this.canvas.clientWidth, 1), h = Math.max(this.canvas.clientHeight, 1);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  };

  Scene.prototype.render = function () {
    this.renderer.render(this.scene, this.camera);
    const r = this.renderer.info.render;
    this.lastInfo = {calls: r.calls, points: r.points, lines: r.lines};
  };

  Scene.prototype.requestRender = function () {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.render(); });
  };

  Scene.prototype.applyBudget = function () {
    for (const layer of this.layers) {
      const n = layer.grey.length;
      let count = Math.round(this.budget * n);
      if (this.dragging) count = Math.min(count, LOD_POINTS);
      layer.points.geometry.setDrawRange(0, count);
    }
  };

  Scene.prototype.setPointSize = function (px) {
    this.pointSize = px;
    for (const layer of this.layers) layer.points.material.size = px;
    this.requestRender();
  };

  Scene.prototype.setPointBudget = function (fraction) {
    this.budget = fraction;
    this.applyBudget();
    this.requestRender();
  };

  Scene.prototype.setColourMode = function (mode) {
    this.colourMode = mode;
    for (const layer of this.layers) this.colourPoints(layer);
    this.requestRender();
  };

  // The last frame of each run at or before time t: its camera, and the keyframe it used.
  Scene.prototype.setTime = function (t) {
    for (const layer of this.layers) {
      const f = layer.frames;
      let lo = 0, hi = f.t.length - 1, i = -1;
      while (lo <= hi) {
        const mid = (lo + hi) >> 1;
        if (f.t[mid] <= t + 1e-9) { i = mid; lo = mid + 1; } else { hi = mid - 1; }
      }
      layer.frameIndex = i;
      const pose = i >= 0 ? layer.lastPose[i] : -1;
      layer.current.visible = pose >= 0 && layer.trajectory.visible;
      if (pose >= 0) {
        writeFrustum(layer.current.geometry.attributes.position.array, 0, layer.run.trajectory,
                     pose, layer.bigCorners);
        layer.current.geometry.attributes.position.needsUpdate = true;
        layer.current.geometry.computeBoundingSphere();
        layer.current.material.color.set(f.state[i] === 1 || f.state[i] === 4 ? 0xff1744 : layer.color);
      }
      const kf = i >= 0 ? f.keyframe[i] : -1;
      layer.active.visible = kf >= 0 && kf < layer.run.keyframes.t.length && layer.frusta.visible;
      if (layer.active.visible) {
        writeFrustum(layer.active.geometry.attributes.position.array, 0, layer.run.keyframes, kf,
                     layer.corners);
        layer.active.geometry.attributes.position.needsUpdate = true;
        layer.active.geometry.computeBoundingSphere();
      }
    }
    this.requestRender();
  };

  Scene.prototype.follow = function (layerIndex) {
    const layer = this.layers[layerIndex];
    if (!layer || !layer.current.visible) return;
    const a = layer.current.geometry.attributes.position.array;
    const apex = new THREE.Vector3(a[0], a[1], a[2]);
    const shift = apex.clone().sub(this.controls.target);
    this.controls.target.add(shift);
    this.camera.position.add(shift);
    this.controls.update();
  };

  // The drawn apex of run i's replayed camera (what the slider moves), or null.
  Scene.prototype.currentCamera = function (i) {
    const layer = this.layers[i];
    if (!layer || !layer.current.visible) return null;
    const a = layer.current.geometry.attributes.position.array;
    return [a[0], a[1], a[2]];
  };

  Scene.prototype.stats = function () {
    const drawn = obj => {
      if (!obj.visible) return 0;
      const g = obj.geometry;
      return Math.min(g.drawRange.count, g.attributes.position.count);
    };
    const runs = this.layers.map(l => ({
      name: l.run.name,
      points_in_file: l.run.points.in_file,
      points_embedded: l.grey.length,
      points_drawn: drawn(l.points),
      trajectory_vertices: drawn(l.trajectory),
      keyframe_frusta: drawn(l.frusta) / 16,
      frames: l.frames.t.length,
      lost: l.frames.state.filter(s => s === 1).length,
      frame_index: l.frameIndex,
    }));
    const lines = this.layers.filter(l => l.trajectory.visible && drawn(l.trajectory) > 1).length +
                  (this.gt && this.gt.visible ? 1 : 0);
    return {runs: runs, gt_vertices: this.gt ? drawn(this.gt) : 0, trajectories_shown: lines,
            last_render: this.lastInfo};
  };

  return Scene;
})();
