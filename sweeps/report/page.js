// The report page's script: reads the embedded data (sweeps/report.cpp writes it), builds each
// database's header, progress and matrices, and on a click on a cell its P(total | f), runs and
// discharge curves. Charts are Chart.js's (inlined before this script); colours are the
// Okabe-Ito set for classes and viridis for probabilities, both readable by colour-blind readers.
'use strict';

(function () {
  const report = JSON.parse(document.getElementById('report-data').textContent);

  // Okabe & Ito (2008) colours for run classes and bisection kinds.
  const FLOW_COLOUR = { total: '#0072B2', partial: '#E69F00', none: '#D55E00', 'left out': '#999999' };
  const KIND_COLOUR = {
    zero: '#009E73', bracket: '#56B4E9', infinite: '#E69F00', pending: '#e6e6e6', no_data: '#bbbbbb',
  };
  const KIND_TEXT = {
    zero: 'flows unvibrated', bracket: 'f_crit bracketed', infinite: 'no total discharge up to f_max',
    pending: 'pending', no_data: 'every run unstable',
  };
  // viridis at five stops (matplotlib's), interpolated linearly in RGB.
  const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];

  function viridis(p) {
    const x = Math.min(1, Math.max(0, p)) * (VIRIDIS.length - 1);
    const i = Math.min(VIRIDIS.length - 2, Math.floor(x));
    const u = x - i;
    const c = VIRIDIS[i].map((v, k) => Math.round(v + u * (VIRIDIS[i + 1][k] - v)));
    return 'rgb(' + c.join(',') + ')';
  }

  // Black or white text, whichever reads better on the background (WCAG relative luminance).
  function inkFor(background) {
    const m = background.match(/\d+/g) || [];
    let rgb = m.length >= 3 ? m.slice(0, 3).map(Number) : null;
    if (background.startsWith('#')) {
      const h = background.slice(1);
      rgb = [0, 2, 4].map((k) => parseInt(h.slice(k, k + 2), 16));
    }
    if (!rgb) return '#000';
    const lin = rgb.map((v) => { v /= 255; return v <= 0.03928 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4); });
    const lum = 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2];
    return lum > 0.22 ? '#000' : '#fff';
  }

  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === null || v === undefined || v === false) continue;
      if (k === 'class') node.className = v;
      else if (k === 'style') node.style.cssText = v;
      else if (k.startsWith('on')) node.addEventListener(k.slice(2), v);
      else node.setAttribute(k, v);
    }
    for (const c of children.flat()) {
      if (c === null || c === undefined || c === '') continue;
      node.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return node;
  }

  function num(v, digits) {
    return v === null || v === undefined ? '–' : Number(v).toFixed(digits);
  }

  function duration(s) {
    if (s < 120) return s.toFixed(0) + ' s';
    if (s < 7200) return (s / 60).toFixed(1) + ' min';
    return (s / 3600).toFixed(1) + ' h';
  }

  function paramsText(params) {
    return Object.entries(params).map(([k, v]) => k + ' = ' + v).join(', ');
  }

  // The colour of a matrix cell: P(total) (statistical: its mean over 0..f_max; probability: k/n;
  // grid: the discharged fraction) on viridis, or the bisection kind.
  function cellColour(db, cell) {
    if (cell.kind === 'pending') return KIND_COLOUR.pending;
    if (db.mode === 'grid') {
      const x = parseFloat(cell.text);
      return Number.isFinite(x) ? viridis(x) : KIND_COLOUR.no_data;
    }
    if (cell.p !== null && cell.p !== undefined) return viridis(cell.p);
    return KIND_COLOUR[cell.kind] || '#ffffff';
  }

  function legend(db) {
    const items = [];
    if (db.mode === 'fcrit' && db.method === 'bisection') {
      for (const k of ['zero', 'bracket', 'infinite', 'pending'])
        items.push(el('span', {}, el('span', { class: 'swatch', style: 'background:' + KIND_COLOUR[k] }), KIND_TEXT[k]));
    } else {
      const stops = [0, 0.25, 0.5, 0.75, 1].map((p) => viridis(p) + ' ' + p * 100 + '%').join(',');
      const what = db.mode === 'grid' ? 'discharged fraction' :
        db.mode === 'probability' ? 'P(total)' : 'mean of P(total | f) over 0–' + db.f_max + ' Hz';
      items.push(el('span', {}, '0 ', el('span', { class: 'ramp', style: 'background:linear-gradient(to right,' + stops + ')' }), ' 1: ' + what));
      items.push(el('span', {}, el('span', { class: 'swatch', style: 'background:' + KIND_COLOUR.pending }), 'pending'));
    }
    items.push(el('span', {}, 'arc: the stress-arc prediction; paper: the paper\'s value'));
    return el('div', { class: 'legend' }, items);
  }

  function matrixTable(db, dbIndex, m) {
    const head = el('tr', {}, el('th', {}, db.row_axis + ' \\ ' + db.column_axis),
      m.columns.map((c) => el('th', { scope: 'col' }, db.column_axis + ' = ' + c)));
    const rows = m.rows.map((r, i) => el('tr', {}, el('th', { scope: 'row' }, db.row_axis + ' = ' + r),
      m.columns.map((c, j) => {
        const cell = m.cells[i][j];
        if (!cell) return el('td', { class: 'empty' });
        const bg = cellColour(db, cell);
        const sub = [];
        if (cell.arc) sub.push('arc ' + cell.arc);
        if (cell.paper) sub.push('paper ' + cell.paper);
        if (cell.onset) sub.push(cell.onset);
        return el('td', {
          class: 'cell', tabindex: '0', role: 'button', 'data-cell': cell.id, 'data-text': cell.text,
          'data-kind': cell.kind, style: 'background:' + bg + ';color:' + inkFor(bg),
          title: 'cell ' + cell.id + ': click for its runs',
          onclick: (e) => showCell(db, dbIndex, cell.id, e.currentTarget),
          onkeydown: (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); showCell(db, dbIndex, cell.id, e.currentTarget); } },
        }, el('span', { class: 'dem' }, cell.text), sub.length ? el('span', { class: 'sub' }, sub.join(' · ')) : null);
      })));
    return el('table', { class: 'matrix', 'data-group': m.group },
      el('caption', {}, m.group ? m.group : 'DEM ' + (db.mode === 'fcrit' ? 'f_crit (Hz)' : db.mode === 'probability' ? 'P(total)' : 'discharged fraction')),
      el('thead', {}, head), el('tbody', {}, rows));
  }

  function progress(db) {
    const p = db.progress;
    const flows = p.flows || {};
    const runs = Object.values(flows).reduce((a, b) => a + b, 0);
    const parts = ['total', 'partial', 'none', 'left out'].filter((k) => flows[k]).map((k) => flows[k] + ' ' + k);
    let elapsed = '';
    if (p.first_run && p.last_run && db.created_at) {
      const s = (Date.parse(p.last_run) - Date.parse(db.created_at)) / 1000;
      if (Number.isFinite(s) && s >= 0) elapsed = '; ' + duration(s) + ' from the database\'s creation to its last run';
    }
    return el('div', { class: 'progress' },
      el('div', {}, p.settled + ' of ' + p.cells + ' cells settled; ' + runs + ' runs stored' +
        (parts.length ? ' (' + parts.join(', ') + ')' : '') + '; ' + duration(p.run_seconds) + ' of run time' + elapsed),
      el('div', { class: 'bar', title: p.settled + '/' + p.cells },
        el('div', { style: 'width:' + (p.cells ? 100 * p.settled / p.cells : 0) + '%' })));
  }

  function pendingList(db) {
    const pending = Object.entries(db.cells).filter(([, c]) => !c.done);
    if (!pending.length) return null;
    const shown = pending.slice(0, 30).map(([id, c]) => el('li', {}, 'cell ' + id + ': ' + paramsText(c.params) +
      (c.runs.length ? ' (' + c.runs.length + ' runs so far)' : '')));
    if (pending.length > 30) shown.push(el('li', {}, '… and ' + (pending.length - 30) + ' more'));
    return el('details', { class: 'pending-list' }, el('summary', {}, pending.length + ' cells pending'), el('ul', {}, shown));
  }

  function status(db) {
    const p = db.progress;
    if (db.running) return el('span', { class: 'badge running' }, 'a sweep is writing it now');
    if (p.settled === p.cells) return el('span', { class: 'badge complete' }, 'complete');
    return el('span', { class: 'badge unfinished' }, 'unfinished: ' + (p.cells - p.settled) + ' cells pending');
  }

  function renderDatabase(db, dbIndex) {
    const agreement = db.compared ? el('p', { class: 'note agreement' }, db.agreed + ' of ' + db.compared +
      ' paper values lie in the central 90 % of our packings\' bisections') : null;
    const method = db.mode === 'fcrit' ? (db.method === 'statistical'
      ? 'f_crit where P(total | f) reaches ' + db.level + ', with its ' + Math.round(db.confidence * 100) + ' % interval'
      : 'f_crit by bisection of one seed (the paper\'s notation)')
      : db.mode === 'probability' ? 'P(total) with its ' + Math.round(db.confidence * 100) + ' % Clopper-Pearson interval, k/n runs'
        : 'discharged fraction of one run per cell';
    return el('section', { class: 'database', id: 'db-' + dbIndex, 'data-name': db.name },
      el('h2', {}, db.name, status(db)),
      el('p', { class: 'file' }, db.file),
      db.description ? el('p', { class: 'description' }, db.description) : null,
      el('p', { class: 'meta' }, 'code ' + (db.code_version || '?') + ' · created ' + (db.created_at || '?') + ' · hash ' + db.hash),
      progress(db),
      el('details', { class: 'definition' }, el('summary', {}, 'Definition (the sweep file as stored, scene inlined)'),
        el('pre', {}, JSON.stringify(db.definition, null, 2))),
      el('p', { class: 'note' }, method),
      db.matrices.map((m) => matrixTable(db, dbIndex, m)),
      legend(db),
      agreement,
      db.arc_note ? el('p', { class: 'note' }, db.arc_note) : null,
      pendingList(db),
      el('div', { class: 'detail', id: 'detail-' + dbIndex, hidden: true }));
  }

  const charts = new Map();  // detail panel id -> its Chart objects, destroyed before redrawing

  // Spreads the runs at 0 and 1 a little by seed, so that replicates at one frequency show apart.
  function jitter(seed) {
    const x = Math.sin(Number(seed) * 12.9898) * 43758.5453;
    return (x - Math.floor(x) - 0.5) * 0.06;
  }

  function probabilityChart(canvas, db, cell) {
    const counted = cell.runs.filter((r) => r.status === 'ok');
    const datasets = [];
    if (cell.fit.length) {
      datasets.push({ label: 'band low', data: cell.fit.map((q) => ({ x: q[0], y: q[2] })), borderWidth: 0,
        pointRadius: 0, fill: false, borderColor: 'rgba(0,114,178,0)' });
      datasets.push({ label: Math.round(db.confidence * 100) + ' % band', data: cell.fit.map((q) => ({ x: q[0], y: q[3] })),
        borderWidth: 0, pointRadius: 0, fill: '-1', backgroundColor: 'rgba(86,180,233,0.35)', borderColor: 'rgba(0,0,0,0)' });
      datasets.push({ label: 'P(total | f)', data: cell.fit.map((q) => ({ x: q[0], y: q[1] })), borderColor: '#0072B2',
        borderWidth: 2, pointRadius: 0, fill: false });
    }
    const byF = new Map();
    for (const r of counted) {
      const e = byF.get(r.f) || { k: 0, n: 0 };
      e.n += 1; e.k += r.flow === 'total' ? 1 : 0;
      byF.set(r.f, e);
    }
    datasets.push({ type: 'scatter', label: 'observed k/n', data: [...byF].map(([f, e]) => ({ x: f, y: e.k / e.n, n: e.n })),
      pointStyle: 'rectRot', pointRadius: 6, borderColor: '#000', backgroundColor: '#CC79A7' });
    for (const flow of ['total', 'partial', 'none']) {
      const runs = counted.filter((r) => r.flow === flow);
      if (!runs.length) continue;
      datasets.push({ type: 'scatter', label: 'run: ' + flow, data: runs.map((r) => ({
        x: r.f, y: (flow === 'total' ? 1 : 0) + jitter(r.seed), seed: r.seed })),
      pointRadius: 3.5, backgroundColor: FLOW_COLOUR[flow], borderColor: FLOW_COLOUR[flow] });
    }
    const fMax = Math.max(db.f_max || 0, ...cell.runs.map((r) => r.f));
    if (db.mode === 'fcrit' && db.method === 'statistical')
      datasets.push({ label: 'level ' + db.level, data: [{ x: 0, y: db.level }, { x: fMax, y: db.level }],
        borderColor: '#777', borderDash: [5, 4], borderWidth: 1, pointRadius: 0, fill: false });
    return new Chart(canvas, {
      type: 'line', data: { datasets },
      options: {
        animation: false, maintainAspectRatio: false, parsing: true,
        scales: { x: { type: 'linear', min: 0, max: fMax > 0 ? fMax : 1, title: { display: true, text: 'f (Hz)' } },
          y: { min: -0.1, max: 1.1, title: { display: true, text: 'P(total)' } } },
        plugins: {
          legend: { labels: { filter: (item) => item.text !== 'band low', boxWidth: 12 } },
          tooltip: { callbacks: { label: (ctx) => ctx.dataset.label + ': f ' + ctx.raw.x +
            (ctx.raw.seed !== undefined ? ', seed ' + ctx.raw.seed : ', ' + Number(ctx.raw.y).toFixed(2)) +
            (ctx.raw.n !== undefined ? ' (' + ctx.raw.n + ' runs)' : '') } },
        },
      },
    });
  }

  function curvesChart(canvas, db, cell) {
    const datasets = cell.runs.filter((r) => db.curves[r.id]).map((r) => ({
      label: 'f ' + r.f + ', seed ' + r.seed + ' (' + r.flow + ')',
      data: db.curves[r.id].map((q) => ({ x: q[0], y: q[1] })),
      borderColor: FLOW_COLOUR[r.status === 'ok' ? r.flow : 'left out'], borderWidth: 1.2, pointRadius: 0, fill: false,
    }));
    return new Chart(canvas, {
      type: 'line', data: { datasets },
      options: {
        animation: false, maintainAspectRatio: false,
        scales: { x: { type: 'linear', title: { display: true, text: 't (s)' } },
          y: { min: 0, max: 1, title: { display: true, text: 'discharged fraction' } } },
        plugins: { legend: { display: datasets.length <= 8, labels: { boxWidth: 12 } } },
        interaction: { mode: 'nearest', intersect: false },
      },
    });
  }

  // P(first break within T of vibration) = 1 - S(T) of each frequency's Kaplan-Meier curve, a
  // step line per frequency and its band dashed.
  function firstBreakChart(canvas, db, cell) {
    const datasets = [];
    const n = cell.survival.length;
    cell.survival.forEach((c, i) => {
      const colour = 'hsl(' + Math.round(45 + 200 * (n > 1 ? i / (n - 1) : 1)) + ', 70%, 40%)';
      const line = (values, label, dashed) => ({
        label, stepped: 'after', borderColor: colour, borderWidth: dashed ? 1 : 2, borderDash: dashed ? [4, 3] : [],
        pointRadius: 0, fill: false,
        data: [{ x: 0, y: 0 }, ...c.t.map((t, k) => ({ x: t, y: 1 - values[k] })),
          { x: Math.max(c.t_last, c.t.length ? c.t[c.t.length - 1] : 0), y: c.t.length ? 1 - values[values.length - 1] : 0 }],
      });
      datasets.push(line(c.s, c.f + ' Hz (' + c.events + '/' + c.n + ' broke)', false));
      datasets.push(line(c.hi, 'band', true), line(c.lo, 'band', true));
    });
    return new Chart(canvas, {
      type: 'line', data: { datasets },
      options: {
        animation: false, maintainAspectRatio: false,
        scales: { x: { type: 'linear', min: 0, title: { display: true, text: 'T after vibration starts (s)' } },
          y: { min: 0, max: 1, title: { display: true, text: 'P(first break within T)' } } },
        plugins: { legend: { labels: { filter: (item) => item.text !== 'band', boxWidth: 12 } } },
      },
    });
  }

  function runsTable(cell) {
    const head = el('tr', {}, ['f (Hz)', '\u0393', 'v (mm/s)', 'cycles', 'seed', 'class', 'fraction', 't10 (s)', 't50 (s)', 't90 (s)', 'overlap',
      'N', 'status', 'run time', 'files'].map((h) => el('th', { scope: 'col' }, h)));
    const rows = cell.runs.map((r) => el('tr', { class: 'run', 'data-run': r.id, 'data-flow': r.flow },
      el('td', {}, r.f), el('td', {}, num(r.gamma, 3)), el('td', {}, num(r.speed, 3)),
      el('td', {}, num(r.cycles, 1)), el('td', {}, r.seed),
      el('td', { class: 'flow', style: 'color:' + FLOW_COLOUR[r.status === 'ok' ? r.flow : 'left out'] }, r.flow),
      el('td', {}, num(r.fraction, 3)), el('td', {}, num(r.t10, 3)), el('td', {}, num(r.t50, 3)),
      el('td', {}, num(r.t90, 3)), el('td', {}, num(r.overlap, 3)), el('td', {}, r.N), el('td', {}, r.status),
      el('td', {}, duration(r.seconds)),
      el('td', { class: 'files' }, r.files.map((f, k) => [k ? ' ' : '', el('a', { href: f.href }, f.name)]))));
    return el('div', { class: 'runs-wrap' }, el('table', { class: 'runs' }, el('thead', {}, head), el('tbody', {}, rows)));
  }

  function showCell(db, dbIndex, id, td) {
    const cell = db.cells[String(id)];
    const panel = document.getElementById('detail-' + dbIndex);
    for (const c of charts.get(panel.id) || []) c.destroy();
    charts.delete(panel.id);
    document.querySelectorAll('#db-' + dbIndex + ' td.cell.selected').forEach((n) => n.classList.remove('selected'));
    if (td) td.classList.add('selected');
    panel.replaceChildren();
    panel.hidden = false;
    if (!cell) {  // a shard's database holds only its own cells
      panel.append(el('p', { class: 'note' }, 'Cell ' + id + ' is not in this database (another shard holds it).'));
      panel.dataset.cell = id;
      return;
    }
    const summary = cell.done ? (cell.f_crit ? 'f_crit ' + cell.f_crit : td ? td.dataset.text : '') : 'pending';
    const pCanvas = el('canvas', { class: 'p-chart', 'aria-label': 'P(total | f) of cell ' + id });
    const cCanvas = el('canvas', { class: 'curve-chart', 'aria-label': 'discharge curves of cell ' + id });
    const survival = cell.survival && cell.survival.length;
    const bCanvas = survival ? el('canvas', { class: 'break-chart', 'aria-label': 'first breaks of cell ' + id }) : null;
    panel.append(
      el('h3', {}, 'Cell ' + id + ': ' + paramsText(cell.params)),
      el('p', { class: 'note' }, summary + ' · ' + cell.runs.length + ' runs' +
        (cell.done && cell.estimate !== null ? ' · estimate ' + cell.estimate + ' Hz [' + num(cell.ci_lo, 1) + '–' + num(cell.ci_hi, 1) + ']' : '')),
      cell.runs.length ? el('div', { class: 'charts' }, el('div', { class: 'chart' }, pCanvas), el('div', { class: 'chart' }, cCanvas),
        survival ? el('div', { class: 'chart' }, bCanvas) : null)
        : el('p', { class: 'note' }, 'No run of this cell is stored yet.'),
      runsTable(cell));
    if (cell.runs.length)
      charts.set(panel.id, [probabilityChart(pCanvas, db, cell), curvesChart(cCanvas, db, cell),
        ...(survival ? [firstBreakChart(bCanvas, db, cell)] : [])]);
    panel.dataset.cell = id;
  }

  const generated = document.getElementById('generated');
  generated.textContent = report.databases.length + ' database' + (report.databases.length === 1 ? '' : 's') +
    (report.refresh > 0 ? '; this page reloads itself every ' + report.refresh + ' s' : '') +
    '; charts by Chart.js ' + Chart.version;
  const main = document.getElementById('databases');
  report.databases.forEach((db, i) => main.append(renderDatabase(db, i)));
  document.body.dataset.ready = 'true';
})();
