// The report page: reads RSSLAM_REPORT (data.js), builds the 3D view (scene.js), the controls,
// the replay slider, the plots (plots.js) and the tables. window.rsslamView exposes what the
// page shows (counts, the replayed camera) so a test can check the page from inside.
(function () {
  'use strict';
  const COLORS = ['#ff7043', '#29b6f6', '#9ccc65', '#ab47bc', '#ffca28', '#26a69a', '#ec407a',
                  '#8d6e63', '#5c6bc0', '#d4e157'];
  const STATE_NAMES = ['tracked', 'LOST', 'relocalised', 'initialised', 'UNREADABLE', 'other'];
  const $ = id => document.getElementById(id);
  const api = {ready: false, errors: window.rsslamErrors, scene: null};
  window.rsslamView = api;

  function fail(message) {
    window.rsslamErrors.push(message);
    let s = $('status');
    if (!s) {
      s = document.createElement('div');
      s.id = 'status';
      document.body.appendChild(s);
    }
    s.textContent = message;
    s.style.display = 'block';
  }

  function fmt(v, digits) {
    return v === null || v === undefined || !isFinite(v) ? '–' : Number(v).toFixed(digits);
  }

  function make(tag, text, parent, cls) {
    const e = document.createElement(tag);
    if (text !== undefined && text !== null) e.textContent = text;
    if (cls) e.className = cls;
    if (parent) parent.appendChild(e);
    return e;
  }

  function table(parent, header, rows) {
    const t = make('table', null, parent);
    const hr = make('tr', null, make('thead', null, t));
    for (const h of header) make('th', h, hr);
    const body = make('tbody', null, t);
    for (const r of rows) {
      const tr = make('tr', null, body);
      for (const c of r) make('td', c, tr);
    }
    return t;
  }

  function checkbox(parent, label, checked, onChange) {
    const l = make('label', null, parent);
    const c = make('input', null, l);
    c.type = 'checkbox';
    c.checked = checked;
    c.addEventListener('change', () => onChange(c.checked));
    l.appendChild(document.createTextNode(' ' + label));
    return c;
  }

  function buildLayerControls(R, scene) {
    const box = $('layers');
    scene.layers.forEach((layer, i) => {
      const d = make('div', null, box, 'layer-run');
      const sw = make('span', null, d, 'swatch');
      sw.style.background = COLORS[i % COLORS.length];
      make('b', layer.run.name, d);
      const toggle = (obj, extra) => on => {
        obj.visible = on;
        if (extra) extra.visible = on && extra.visible;
        scene.setTime(api.time);
      };
      checkbox(d, 'points', true, toggle(layer.points));
      checkbox(d, 'trajectory + camera', true, toggle(layer.trajectory, layer.current));
      checkbox(d, 'keyframes', true, toggle(layer.frusta, layer.active));
    });
    if (scene.gt) {
      const d = make('div', null, box, 'layer-run');
      const sw = make('span', null, d, 'swatch');
      sw.style.background = '#ffffff';
      sw.style.outline = '1px solid #607d8b';
      make('b', 'ground truth ' + (R.gt.name || ''), d);
      checkbox(d, 'trajectory', true, on => { scene.gt.visible = on; scene.requestRender(); });
    }
  }

  function buildPointControls(scene) {
    const size = $('point-size'), budget = $('point-budget'), colour = $('point-colour');
    const total = scene.layers.reduce((n, l) => n + l.grey.length, 0);
    const show = () => {
      $('point-size-value').textContent = size.value + ' px';
      const shown = Math.round(budget.value / 1000 * total);
      $('point-budget-value').textContent = shown.toLocaleString('en') + ' of ' + total.toLocaleString('en');
    };
    size.addEventListener('input', () => { scene.setPointSize(Number(size.value)); show(); });
    budget.addEventListener('input', () => { scene.setPointBudget(budget.value / 1000); show(); });
    colour.addEventListener('change', () => scene.setColourMode(colour.value));
    if (!scene.layers.some(l => l.kf)) colour.options[1].disabled = true;
    show();
  }

  function lostStrip(layer) {
    const svg = $('lost-strip');
    svg.textContent = '';
    const f = layer.frames, n = f.t.length;
    svg.setAttribute('viewBox', '0 0 ' + Math.max(n, 1) + ' 1');
    for (let i = 0; i < n; ++i) {
      if (f.state[i] !== 1 && f.state[i] !== 4) continue;  // lost, unreadable
      const r = document.createElementNS('http://www.w3.org/2000/svg', 'rect');
      r.setAttribute('x', i);
      r.setAttribute('width', 1);
      r.setAttribute('height', 1);
      r.setAttribute('fill', f.state[i] === 1 ? '#d32f2f' : '#ff9800');
      svg.appendChild(r);
    }
  }

  function buildReplay(scene, plots) {
    const slider = $('time'), select = $('replay-run'), play = $('play');
    scene.layers.forEach((l, i) => make('option', l.run.name, select).value = i);
    let primary = 0, timer = null;
    const update = () => {
      const layer = scene.layers[primary], f = layer.frames, i = Number(slider.value);
      api.time = f.t.length ? f.t[Math.min(i, f.t.length - 1)] : 0;
      scene.setTime(api.time);
      if ($('follow').checked) scene.follow(primary);
      const k = layer.frameIndex;
      $('frame-info').textContent = f.t.length === 0 ? 'no frames' :
          layer.run.name + ' · frame ' + (k + 1) + ' / ' + f.t.length + ' · t = ' +
          fmt(f.t[k] - f.t[0], 3) + ' s · ' + STATE_NAMES[f.state[k]] +
          (f.keyframe[k] >= 0 ? ' · keyframe ' + f.keyframe[k] : '') +
          (isFinite(f.good[k]) ? ' · quality ' + fmt(f.good[k], 3) : '');
      for (const p of plots) p.setCursor(api.time);
    };
    const choose = () => {
      primary = Number(select.value);
      const n = scene.layers[primary].frames.t.length;
      slider.max = Math.max(n - 1, 0);
      slider.value = slider.max;
      lostStrip(scene.layers[primary]);
      update();
    };
    const stop = () => { clearInterval(timer); timer = null; play.innerHTML = '&#9654;'; };
    play.addEventListener('click', () => {
      if (timer) return stop();
      if (Number(slider.value) >= Number(slider.max)) slider.value = 0;
      play.innerHTML = '&#10074;&#10074;';
      const f = scene.layers[primary].frames;
      const dt = f.t.length > 1 ? (f.t[f.t.length - 1] - f.t[0]) / (f.t.length - 1) : 0.033;
      timer = setInterval(() => {
        if (Number(slider.value) >= Number(slider.max)) return stop();
        slider.value = Number(slider.value) + 1;
        update();
      }, Math.max(1000 * dt, 10));
    });
    slider.addEventListener('input', update);
    select.addEventListener('change', choose);
    $('follow').addEventListener('change', update);
    choose();
  }

  function buildPlots(R) {
    const errorSeries = [], qualitySeries = [];
    R.runs.forEach((run, i) => {
      const color = COLORS[i % COLORS.length];
      if (run.eval) errorSeries.push({name: run.name, color: color, x: run.eval.t, y: run.eval.error_m});
      const f = run.frames;
      const lost = f.t.filter((_, k) => f.state[k] === 1);
      qualitySeries.push({name: run.name, color: color, x: f.t,
                          y: f.good.map((g, k) => (f.state[k] === 1 ? NaN : g)), marks: lost});
    });
    const all = [].concat(...R.runs.map(r => r.frames.t));
    const xr = all.length ? [Math.min(...all), Math.max(...all)] : undefined;
    return [
      RsslamPlots.linePlot($('plot-error'), {series: errorSeries, xLabel: 'time [s]',
        yLabel: 'error [m]', yMin: 0, xRange: xr,
        empty: 'no ground truth: give one with --gt'}),
      RsslamPlots.linePlot($('plot-quality'), {series: qualitySeries, xLabel: 'time [s]',
        yLabel: 'quality', yMin: 0, xRange: xr}),
    ];
  }

  function buildEvalTable(R) {
    const header = ['run', 'aligned to', 'scale', 'pairs', 'ATE rmse [m]', 'mean', 'median', 'max',
                    'RPE t rmse [m]', 'RPE rot [deg]', 'Hedborg [m²]', 'ε/L [m]', 'lost/frames',
                    'keyframes', 'points'];
    const rows = R.runs.map(run => {
      const e = run.eval, f = run.frames;
      const lost = f.state.filter(s => s === 1).length;
      return [run.name, run.aligned_to || '–', fmt(run.scale, 4), e ? e.pairs : '–',
              fmt(e && e.ate_m.rmse, 4), fmt(e && e.ate_m.mean, 4), fmt(e && e.ate_m.median, 4),
              fmt(e && e.ate_m.max, 4), fmt(e && e.rpe && e.rpe.trans_m.rmse, 4),
              fmt(e && e.rpe && e.rpe.rot_deg.rmse, 3), fmt(e && e.hedborg.area_m2, 5),
              fmt(e && e.hedborg.per_length_m, 5), lost + '/' + f.t.length,
              run.keyframes.t.length, run.points.in_file.toLocaleString('en')];
    });
    table($('eval-table'), header, rows);
    make('p', 'ATE: translation RMSE after the Sim(3) alignment `rsslam eval` fits (time ' +
         'association within 0.02 s, Horn with scale); RPE over 1 s; Hedborg: eq. 3.16 and per ' +
         'reference length. Without a ground truth later runs are aligned to the first.',
         $('eval-table'), 'table-notes');
    for (const t of R.tables || []) {
      make('h2', t.title, $('extra-tables'));
      table($('extra-tables'), t.header, t.rows);
      if (t.notes) make('p', t.notes, $('extra-tables'), 'table-notes');
    }
  }

  function buildImages(R) {
    const box = $('images');
    R.runs.forEach(run => {
      const rs = run.rs_frame;
      if (!rs) return;
      const fig = make('figure', null, box);
      make('figcaption', run.name + ': frame ' + rs.index + ', ' + fmt(rs.rotation_during_readout_deg, 2) +
           '° of rotation during its ' + fmt(1000 * rs.readout_s, 1) + ' ms readout — raw | ' +
           'rectified with the run\'s trajectory (eq. 3.2)', fig);
      const pair = make('div', null, fig, 'pair');
      for (const src of [rs.raw, rs.rectified]) {
        const img = make('img', null, make('div', null, pair));
        img.src = src;
        img.alt = src;
      }
    });
    for (const im of R.images || []) {
      const fig = make('figure', null, box);
      make('figcaption', im.caption, fig);
      const img = make('img', null, fig);
      img.src = im.src;
      img.alt = im.caption;
    }
  }

  function buildNotes(R) {
    const notes = [];
    for (const run of R.runs) for (const n of run.notes || []) notes.push(run.name + ': ' + n);
    if (notes.length === 0) return;
    make('h2', 'Notes', $('notes'));
    const ul = make('ul', null, $('notes'));
    for (const n of notes) make('li', n, ul);
  }

  function main() {
    const R = window.RSSLAM_REPORT;
    if (!R) return fail('data.js is missing or broken: write the report again with rsslam view');
    document.title = R.title;
    $('title').textContent = R.title;
    const poses = R.runs.reduce((n, r) => n + r.trajectory.t.length, 0);
    const points = R.runs.reduce((n, r) => n + r.points.in_file, 0);
    $('counts').textContent = R.runs.length + ' run' + (R.runs.length === 1 ? '' : 's') + ' · ' +
        poses.toLocaleString('en') + ' poses · ' + points.toLocaleString('en') + ' points' +
        (R.gt ? ' · ground truth ' + R.gt.name : ' · no ground truth');
    const plots = buildPlots(R);
    buildEvalTable(R);
    buildImages(R);
    buildNotes(R);
    if (!window.THREE || !THREE.OrbitControls) return fail('three.min.js or OrbitControls.js is missing');
    let scene;
    try {
      scene = new RsslamScene($('scene'), R, COLORS);
    } catch (e) {
      return fail('3D view unavailable (WebGL): ' + e.message);
    }
    api.scene = scene;
    buildLayerControls(R, scene);
    buildPointControls(scene);
    buildReplay(scene, plots);
    $('reset-view').addEventListener('click', () => scene.resetView());
    scene.render();
    api.stats = () => scene.stats();
    api.currentCamera = i => scene.currentCamera(i);
    api.ready = true;
  }

  main();
})();
