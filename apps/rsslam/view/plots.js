// Plain-SVG line plots for the report. No plotting library is shipped: every browser draws SVG,
// and these plots (values over time, a few series, marks and a cursor that follows the replay)
// need only axes, polylines and ticks; Debian's packaged plotting libraries would add far more
// script to the report than the plots themselves.
window.RsslamPlots = (function () {
  'use strict';
  const NS = 'http://www.w3.org/2000/svg';
  const W = 640, H = 230, L = 56, R = 12, T = 12, B = 34;

  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }

  // About n round tick values covering [lo, hi].
  function ticks(lo, hi, n) {
    const span = hi - lo;
    if (!(span > 0)) return [lo];
    const raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map(m => m * mag).find(s => s >= raw) || 10 * mag;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(v);
    return out;
  }

  function label(v) {
    const a = Math.abs(v);
    if (a === 0) return '0';
    if (a >= 1000 || a < 1e-3) return v.toExponential(1);
    return String(Number(v.toPrecision(4)));
  }

  function range(series, key, extra) {
    let lo = Infinity, hi = -Infinity;
    for (const s of series) {
      for (const v of s[key]) if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    }
    for (const v of extra || []) if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!isFinite(lo)) return [0, 1];
    if (lo === hi) return [lo - 0.5, hi + 0.5];
    return [lo, hi];
  }

  function axes(svg, sx, sy, xr, yr, opts) {
    const g = el('g', {class: 'axes', 'font-size': 11, fill: '#455a64'}, svg);
    for (const v of ticks(xr[0], xr[1], 6)) {
      const x = sx(v);
      el('line', {x1: x, x2: x, y1: T, y2: H - B, stroke: '#eceff1'}, g);
      el('text', {x: x, y: H - B + 14, 'text-anchor': 'middle'}, g).textContent = label(v);
    }
    for (const v of ticks(yr[0], yr[1], 4)) {
      const y = sy(v);
      el('line', {x1: L, x2: W - R, y1: y, y2: y, stroke: '#eceff1'}, g);
      el('text', {x: L - 6, y: y + 4, 'text-anchor': 'end'}, g).textContent = label(v);
    }
    el('rect', {x: L, y: T, width: W - L - R, height: H - T - B, fill: 'none', stroke: '#90a4ae'}, g);
    el('text', {x: (L + W - R) / 2, y: H - 4, 'text-anchor': 'middle'}, g).textContent = opts.xLabel || '';
    el('text', {x: 12, y: (T + H - B) / 2, 'text-anchor': 'middle',
                transform: 'rotate(-90 12 ' + (T + H - B) / 2 + ')'}, g).textContent = opts.yLabel || '';
  }

  // Polylines broken at non-finite values.
  function line(svg, s, sx, sy) {
    let pts = [];
    const flush = () => {
      if (pts.length > 1) {
        el('polyline', {points: pts.join(' '), fill: 'none', stroke: s.color,
                        'stroke-width': 1.5, 'data-series': s.name}, svg);
      }
      pts = [];
    };
    for (let i = 0; i < s.x.length; ++i) {
      if (isFinite(s.x[i]) && isFinite(s.y[i])) {
        pts.push(sx(s.x[i]).toFixed(1) + ',' + sy(s.y[i]).toFixed(1));
      } else {
        flush();
      }
    }
    flush();
  }

  function legend(svg, series) {
    let y = T + 14;
    for (const s of series) {
      el('line', {x1: W - R - 150, x2: W - R - 132, y1: y - 4, y2: y - 4, stroke: s.color,
                  'stroke-width': 3}, svg);
      el('text', {x: W - R - 128, y: y, 'font-size': 11, fill: '#263238'}, svg).textContent = s.name;
      y += 14;
    }
  }

  // opts: {series: [{name, color, x: [], y: [], marks: [x...]}], xLabel, yLabel, xRange, yMin}.
  // Marks are ticks along the bottom (lost frames). Returns {svg, setCursor(x)}.
  function linePlot(container, opts) {
    container.textContent = '';
    const series = opts.series.filter(s => s.x.length > 0);
    if (series.length === 0) {
      const d = document.createElement('div');
      d.className = 'empty';
      d.textContent = opts.empty || 'no data';
      container.appendChild(d);
      return {svg: null, setCursor: function () {}};
    }
    const svg = el('svg', {viewBox: '0 0 ' + W + ' ' + H, role: 'img'}, container);
    const xr = opts.xRange || range(series, 'x');
    const yr = range(series, 'y', opts.yMin !== undefined ? [opts.yMin] : []);
    const sx = v => L + (v - xr[0]) / (xr[1] - xr[0]) * (W - L - R);
    const sy = v => H - B - (v - yr[0]) / (yr[1] - yr[0]) * (H - T - B);
    axes(svg, sx, sy, xr, yr, opts);
    for (const s of series) line(svg, s, sx, sy);
    for (const s of series) {
      if (!s.marks || s.marks.length === 0) continue;
      let d = '';
      for (const x of s.marks) d += 'M' + sx(x).toFixed(1) + ' ' + (H - B) + 'v-7';
      el('path', {d: d, stroke: opts.markColor || '#d32f2f', 'stroke-width': 1.5,
                  'data-marks': s.name}, svg);
    }
    legend(svg, series);
    const cursor = el('line', {x1: L, x2: L, y1: T, y2: H - B, stroke: '#37474f',
                               'stroke-dasharray': '3 3', visibility: 'hidden'}, svg);
    return {
      svg: svg,
      setCursor: function (x) {
        if (!isFinite(x) || x < xr[0] || x > xr[1]) {
          cursor.setAttribute('visibility', 'hidden');
          return;
        }
        cursor.setAttribute('x1', sx(x));
        cursor.setAttribute('x2', sx(x));
        cursor.setAttribute('visibility', 'visible');
      },
    };
  }

  return {linePlot: linePlot};
})();
