// fuzzynav replay: draws a run embedded in this page (no network, no frameworks).
//
// Data: #fuzzynav-meta (JSON: scene, parameters, field descriptors) and #fuzzynav-data
// (base64 of a zlib stream of packed little-endian typed arrays; see fuzzynav/replay.py).
// World frame: x right, y up [units]; angles in degrees, bearings positive to the
// robot's left. Row k of the log covers [t[k], t[k] + dt).
//
// Test hook: window.fuzzynavReplay = {ready, setTick(k), tick(), selectRobot(i),
// panelValues(), diagnostics(), worldToScreen(x, y), ...} (trajectory rows, world
// coordinates).
(function () {
  "use strict";

  const $ = (id) => document.getElementById(id);
  const BRANCH_COLORS = ["#3b82f6", "#f59e0b", "#d946ef", "#10b981", "#ef4444"];
  const BRANCH_DARK = ["#1d4ed8", "#b45309", "#a21caf", "#047857", "#b91c1c"];
  const BRANCH_SHADE = [null, "rgba(245,158,11,0.16)", "rgba(217,70,239,0.18)", null, null];
  const ICON_PLAY = "M4 2.5v11l9-5.5z";
  const ICON_PAUSE = "M4 2.5h3v11H4zM9 2.5h3v11H9z";
  const V_LEFT = "#2563eb";
  const V_RIGHT = "#ea580c";
  const FONT = 'system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif';
  const CTORS = { u1: Uint8Array, i1: Int8Array, i2: Int16Array, i4: Int32Array, f8: Float64Array };
  const RANGES = { i1: [-128, 127], i2: [-32768, 32767], i4: [-2147483648, 2147483647] };

  let resolveReady, rejectReady;
  const ready = new Promise((resolve, reject) => {
    resolveReady = resolve;
    rejectReady = reject;
  });

  // ---------------------------------------------------------------- decoding

  function base64Bytes(text) {
    const bin = atob(text.trim());
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }

  async function inflate(bytes) {
    if (typeof DecompressionStream !== "function") {
      throw new Error("this browser has no DecompressionStream; use a recent Chromium, Firefox or Safari");
    }
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Response(stream).arrayBuffer();
  }

  // One embedded field: codes q (integers, or raw floats for f8) and its decimals.
  function decodeField(buffer, d) {
    const n = d.shape.reduce((a, b) => a * b, 1);
    const raw = new CTORS[d.dtype](buffer, d.offset, n);
    const q = new Float64Array(n);
    if (d.delta) {
      const inner = n / d.shape[0];
      for (let j = 0; j < inner; j++) {
        let acc = 0;
        for (let k = 0; k < d.shape[0]; k++) {
          acc += raw[k * inner + j];
          q[k * inner + j] = acc;
        }
      }
    } else if (d.sentinels) {
      const [lo, hi] = RANGES[d.dtype];
      for (let i = 0; i < n; i++) {
        const c = raw[i];
        q[i] = c === lo ? NaN : c === lo + 1 ? -Infinity : c === hi ? Infinity : c;
      }
    } else {
      q.set(raw);
    }
    const coded = d.decimals !== null && d.dtype !== "f8";
    const div = coded ? Math.pow(10, d.decimals) : 1;
    const v = new Float64Array(n);
    for (let i = 0; i < n; i++) v[i] = q[i] / div;
    return { q, v, decimals: d.decimals, coded, shape: d.shape };
  }

  // A value as the page shows it: exactly `decimals` digits of the stored code.
  function formatField(f, i) {
    const q = f.q[i];
    if (Number.isNaN(q)) return "\u2014";
    if (q === Infinity) return "\u221e";
    if (q === -Infinity) return "-\u221e";
    if (!f.coded) return f.decimals === null ? String(q) : q.toFixed(f.decimals);
    const neg = q < 0;
    const a = Math.abs(q);
    const d = f.decimals;
    if (d === 0) return (neg ? "-" : "") + String(a);
    const p = Math.pow(10, d);
    const whole = Math.floor(a / p);
    const frac = String(a - whole * p).padStart(d, "0");
    return (neg ? "-" : "") + whole + "." + frac;
  }

  // ---------------------------------------------------------------- state

  let M = null; // metadata
  let F = null; // decoded fields
  let K = 0; // rows kept
  let N = 0; // robots
  let NO = 0; // moving obstacles
  const S = {
    k: 0, // kept-row index shown
    time: 0, // clock [s]
    playing: false,
    speed: 1,
    sel: -1,
    hover: -1,
    view: { scale: 1, ox: 0, oy: 0 },
    userView: false,
    showPaths: true,
  };
  let canvas, ctx, dpr = 1, cssW = 0, cssH = 0;
  let wheelCache = null;
  let lastPanelKey = "";
  let rafId = 0, lastFrame = 0;

  const rowOf = (k) => F.rows.v[k];
  const idx2 = (k, i) => k * N + i;
  const posX = (k, i) => F.position.v[(k * N + i) * 2];
  const posY = (k, i) => F.position.v[(k * N + i) * 2 + 1];
  const headingDeg = (k, i) => F.heading.v[k * N + i];
  const branchOf = (k, i) => F.branch.v[k * N + i];

  // kept-row index whose interval [t_k, t_k+1) holds time t
  function rowAtTime(t) {
    const tv = F.t.v;
    if (t <= tv[0]) return 0;
    if (t >= tv[K - 1]) return K - 1;
    let lo = 0, hi = K - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (tv[mid] <= t + 1e-9) lo = mid;
      else hi = mid;
    }
    return lo;
  }

  // kept-row index of trajectory row r (the last kept row at or before it)
  function keptIndex(r) {
    const rv = F.rows.v;
    let lo = 0, hi = K - 1;
    if (r <= rv[0]) return 0;
    if (r >= rv[K - 1]) return K - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (rv[mid] <= r) lo = mid;
      else hi = mid;
    }
    return lo;
  }

  // Body centre and heading of robot i at the clock (interpolated while playing).
  function robotPose(i) {
    const k = S.k;
    let x = posX(k, i), y = posY(k, i), th = headingDeg(k, i);
    if (S.playing && k + 1 < K) {
      const t0 = F.t.v[k], t1 = F.t.v[k + 1];
      const f = Math.min(1, Math.max(0, (S.time - t0) / (t1 - t0)));
      if (f > 0) {
        x += f * (posX(k + 1, i) - x);
        y += f * (posY(k + 1, i) - y);
        let dth = headingDeg(k + 1, i) - th;
        dth = ((((dth + 180) % 360) + 360) % 360) - 180;
        th += f * dth;
      }
    }
    const d = M.scene.config.axle_offset;
    const rad = (th * Math.PI) / 180;
    return { x: x + d * Math.cos(rad), y: y + d * Math.sin(rad), th: rad };
  }

  function obstaclePos(j) {
    const k = S.k;
    const o = F.obstacles.v;
    let x = o[(k * NO + j) * 2], y = o[(k * NO + j) * 2 + 1];
    if (S.playing && k + 1 < K) {
      const t0 = F.t.v[k], t1 = F.t.v[k + 1];
      const f = Math.min(1, Math.max(0, (S.time - t0) / (t1 - t0)));
      x += f * (o[((k + 1) * NO + j) * 2] - x);
      y += f * (o[((k + 1) * NO + j) * 2 + 1] - y);
    }
    return { x, y };
  }

  // Corners of moving polygon p at the clock (interpolated while playing), world frame;
  // the field "polygons" holds every polygon's corners, polygon after polygon.
  function polygonCorners(p) {
    const k = S.k, mp = M.scene.moving_polygons, v = F.polygons.v;
    let first = 0;
    for (let q = 0; q < p; q++) first += mp[q].n_vertices;
    const E = F.polygons.shape[1];
    let f = 0;
    if (S.playing && k + 1 < K) {
      const t0 = F.t.v[k], t1 = F.t.v[k + 1];
      f = Math.min(1, Math.max(0, (S.time - t0) / (t1 - t0)));
    }
    const out = [];
    for (let n = first; n < first + mp[p].n_vertices; n++) {
      const a = (k * E + n) * 2;
      let x = v[a], y = v[a + 1];
      if (f > 0) {
        const b = ((k + 1) * E + n) * 2;
        x += f * (v[b] - x);
        y += f * (v[b + 1] - y);
      }
      out.push([x, y]);
    }
    return out;
  }

  // ---------------------------------------------------------------- view transform

  const sx = (x) => S.view.ox + x * S.view.scale;
  const sy = (y) => S.view.oy - y * S.view.scale;
  const wx = (px) => (px - S.view.ox) / S.view.scale;
  const wy = (py) => (S.view.oy - py) / S.view.scale;

  function sceneBounds() {
    const sc = M.scene;
    let x0 = 0, y0 = 0, x1 = sc.arena.width, y1 = sc.arena.height;
    const grow = (x, y, r) => {
      x0 = Math.min(x0, x - r); x1 = Math.max(x1, x + r);
      y0 = Math.min(y0, y - r); y1 = Math.max(y1, y + r);
    };
    sc.robots.forEach((r, i) => {
      grow(r.start[0], r.start[1], r.radius);
      grow(r.target[0], r.target[1], r.radius);
      for (let k = 0; k < K; k++) grow(posX(k, i), posY(k, i), r.radius);
    });
    sc.static_obstacles.forEach((o) => grow(o.center[0], o.center[1], o.radius));
    sc.moving_obstacles.forEach((o) => o.vertices.forEach((v) => grow(v[0], v[1], o.radius)));
    sc.walls.forEach((w) => { grow(w.a[0], w.a[1], 0); grow(w.b[0], w.b[1], 0); });
    sc.polygon_obstacles.forEach((p) => p.vertices.forEach((v) => grow(v[0], v[1], 0)));
    (sc.pedestrians || []).forEach((o) => {
      grow(o.start[0], o.start[1], o.radius);
      o.goal.forEach((g) => grow(g[0], g[1], o.radius));
    });
    (sc.moving_polygons || []).forEach((p) => p.path.forEach((v) => grow(v[0], v[1], 0)));
    if (F.polygons) {
      const v = F.polygons.v;
      for (let a = 0; a < v.length; a += 2) grow(v[a], v[a + 1], 0);
    }
    return { x0, y0, x1, y1 };
  }

  function fitView() {
    const b = sceneBounds();
    const pad = 28;
    const w = Math.max(1, b.x1 - b.x0), h = Math.max(1, b.y1 - b.y0);
    const scale = Math.max(0.05, Math.min((cssW - 2 * pad) / w, (cssH - 2 * pad) / h));
    S.view.scale = scale;
    S.view.ox = cssW / 2 - ((b.x0 + b.x1) / 2) * scale;
    S.view.oy = cssH / 2 + ((b.y0 + b.y1) / 2) * scale;
    S.userView = false;
  }

  function resize() {
    const rect = canvas.getBoundingClientRect();
    dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(rect.width)), h = Math.max(1, Math.round(rect.height));
    if (w === cssW && h === cssH && canvas.width === Math.round(w * dpr)) return;
    const cx = wx(cssW / 2), cy = wy(cssH / 2);
    cssW = w; cssH = h;
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    if (!S.userView) fitView();
    else {
      S.view.ox = cssW / 2 - cx * S.view.scale;
      S.view.oy = cssH / 2 + cy * S.view.scale;
    }
    render();
  }

  function zoomAt(px, py, factor) {
    const x = wx(px), y = wy(py);
    S.view.scale = Math.min(400, Math.max(0.05, S.view.scale * factor));
    S.view.ox = px - x * S.view.scale;
    S.view.oy = py + y * S.view.scale;
    S.userView = true;
    render();
  }

  // ---------------------------------------------------------------- drawing: world

  function niceStep(minWorld) {
    const p = Math.pow(10, Math.floor(Math.log10(minWorld)));
    for (const m of [1, 2, 5, 10]) if (m * p >= minWorld) return m * p;
    return 10 * p;
  }

  function label(text, x, y, opts) {
    const o = Object.assign({ size: 11, color: "#0f172a", align: "left", base: "middle", weight: "500", halo: true }, opts || {});
    ctx.font = `${o.weight} ${o.size}px ${FONT}`;
    ctx.textAlign = o.align;
    ctx.textBaseline = o.base;
    if (o.halo) {
      ctx.lineWidth = 3;
      ctx.strokeStyle = "rgba(255,255,255,0.9)";
      ctx.lineJoin = "round";
      ctx.strokeText(text, x, y);
    }
    ctx.fillStyle = o.color;
    ctx.fillText(text, x, y);
  }

  function circle(x, y, r) {
    ctx.beginPath();
    ctx.arc(sx(x), sy(y), Math.max(0.5, r * S.view.scale), 0, 2 * Math.PI);
  }

  function drawArena() {
    const a = M.scene.arena;
    ctx.fillStyle = "#eef1f5";
    ctx.fillRect(0, 0, cssW, cssH);
    const X0 = sx(0), Y0 = sy(a.height), W = a.width * S.view.scale, H = a.height * S.view.scale;
    ctx.fillStyle = "#ffffff";
    ctx.shadowColor = "rgba(15,23,42,0.10)";
    ctx.shadowBlur = 12;
    ctx.fillRect(X0, Y0, W, H);
    ctx.shadowBlur = 0;
    ctx.shadowColor = "transparent";
    // grid
    const step = niceStep(48 / S.view.scale);
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#edf0f4";
    ctx.beginPath();
    for (let x = 0; x <= a.width + 1e-9; x += step) {
      const px = Math.round(sx(x)) + 0.5;
      ctx.moveTo(px, Y0); ctx.lineTo(px, Y0 + H);
    }
    for (let y = 0; y <= a.height + 1e-9; y += step) {
      const py = Math.round(sy(y)) + 0.5;
      ctx.moveTo(X0, py); ctx.lineTo(X0 + W, py);
    }
    ctx.stroke();
    ctx.strokeStyle = "#c7d0db";
    ctx.strokeRect(Math.round(X0) + 0.5, Math.round(Y0) + 0.5, Math.round(W), Math.round(H));
    // tick labels
    const dec = step < 1 ? Math.ceil(-Math.log10(step)) : 0;
    for (let x = 0; x <= a.width + 1e-9; x += step) {
      label(x.toFixed(dec), sx(x), Y0 + H + 4, { size: 10, color: "#94a3b8", align: "center", base: "top", halo: false });
    }
    for (let y = 0; y <= a.height + 1e-9; y += step) {
      label(y.toFixed(dec), X0 - 5, sy(y), { size: 10, color: "#94a3b8", align: "right", base: "middle", halo: false });
    }
  }

  function drawWalls() {
    ctx.strokeStyle = "#334155";
    ctx.lineWidth = Math.max(2, 0.6 * S.view.scale);
    ctx.lineCap = "round";
    for (const w of M.scene.walls) {
      ctx.beginPath();
      ctx.moveTo(sx(w.a[0]), sy(w.a[1]));
      ctx.lineTo(sx(w.b[0]), sy(w.b[1]));
      ctx.stroke();
    }
    ctx.lineCap = "butt";
  }

  function drawMovingPaths() {
    ctx.strokeStyle = "#64748b";
    ctx.lineWidth = 1.3;
    ctx.setLineDash([6, 5]);
    for (const o of M.scene.moving_obstacles) {
      ctx.beginPath();
      o.vertices.forEach((v, n) => (n ? ctx.lineTo(sx(v[0]), sy(v[1])) : ctx.moveTo(sx(v[0]), sy(v[1]))));
      if (o.closed) ctx.closePath();
      ctx.stroke();
    }
    for (const o of M.scene.moving_polygons || []) {
      ctx.beginPath();
      o.path.forEach((v, n) => (n ? ctx.lineTo(sx(v[0]), sy(v[1])) : ctx.moveTo(sx(v[0]), sy(v[1]))));
      if (o.closed) ctx.closePath();
      ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.fillStyle = "#64748b";
    for (const o of M.scene.moving_obstacles) {
      for (const v of o.vertices) {
        ctx.beginPath();
        ctx.arc(sx(v[0]), sy(v[1]), 2.2, 0, 2 * Math.PI);
        ctx.fill();
      }
    }
  }

  function drawStatic() {
    for (const o of M.scene.static_obstacles) {
      circle(o.center[0], o.center[1], o.radius);
      ctx.fillStyle = "#cbd5e1";
      ctx.fill();
      ctx.lineWidth = 1.2;
      ctx.strokeStyle = "#64748b";
      ctx.stroke();
      label(o.name, sx(o.center[0]), sy(o.center[1]), { size: 11, color: "#334155", align: "center", halo: false, weight: "600" });
    }
  }

  // Polygon obstacles: filled like the static disks (a simple polygon, convex or not),
  // named at their area centroid.
  function drawPolygons() {
    for (const p of M.scene.polygon_obstacles) {
      const v = p.vertices;
      ctx.beginPath();
      v.forEach((q, n) => (n ? ctx.lineTo(sx(q[0]), sy(q[1])) : ctx.moveTo(sx(q[0]), sy(q[1]))));
      ctx.closePath();
      ctx.fillStyle = "#cbd5e1";
      ctx.fill();
      ctx.lineWidth = 1.2;
      ctx.lineJoin = "round";
      ctx.strokeStyle = "#64748b";
      ctx.stroke();
      let a = 0, cx = 0, cy = 0;
      for (let n = 0; n < v.length; n++) {
        const [x0, y0] = v[n], [x1, y1] = v[(n + 1) % v.length];
        const c = x0 * y1 - x1 * y0;
        a += c; cx += (x0 + x1) * c; cy += (y0 + y1) * c;
      }
      if (a !== 0) label(p.name, sx(cx / (3 * a)), sy(cy / (3 * a)), { size: 11, color: "#334155", align: "center", halo: false, weight: "600" });
    }
  }

  function drawTargets() {
    M.scene.robots.forEach((r, i) => {
      const x = sx(r.target[0]), y = sy(r.target[1]);
      const rr = Math.max(5, r.radius * S.view.scale);
      ctx.strokeStyle = S.sel === i ? "#1e293b" : "#475569";
      ctx.lineWidth = 1.3;
      ctx.setLineDash([3, 3]);
      ctx.beginPath();
      ctx.arc(x, y, rr, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.beginPath();
      ctx.moveTo(x - rr * 0.55, y); ctx.lineTo(x + rr * 0.55, y);
      ctx.moveTo(x, y - rr * 0.55); ctx.lineTo(x, y + rr * 0.55);
      ctx.stroke();
      label(`${r.name} target`, x + rr + 4, y - rr * 0.7, { size: 10, color: "#475569" });
      // start
      ctx.strokeStyle = "#94a3b8";
      ctx.lineWidth = 1;
      const s0 = sx(r.start[0]), s1 = sy(r.start[1]);
      ctx.strokeRect(s0 - 3.5, s1 - 3.5, 7, 7);
    });
  }

  function drawPaths() {
    const k = S.k;
    for (let i = 0; i < N; i++) {
      if (S.showPaths) {
        ctx.strokeStyle = S.sel === i ? "rgba(71,85,105,0.45)" : "rgba(100,116,139,0.28)";
        ctx.lineWidth = 1;
        ctx.setLineDash([2, 3]);
        ctx.beginPath();
        for (let j = k; j < K; j++) {
          const x = sx(posX(j, i)), y = sy(posY(j, i));
          j === k ? ctx.moveTo(x, y) : ctx.lineTo(x, y);
        }
        ctx.stroke();
        ctx.setLineDash([]);
      }
      // travelled trail, one stroke per run of the same branch
      ctx.lineWidth = S.sel === i ? 3 : 2.3;
      ctx.lineJoin = "round";
      ctx.lineCap = "round";
      let j = 0;
      while (j < k) {
        const b = branchOf(j, i);
        let e = j;
        while (e < k && branchOf(e, i) === b) e++;
        ctx.strokeStyle = BRANCH_COLORS[b];
        ctx.beginPath();
        ctx.moveTo(sx(posX(j, i)), sy(posY(j, i)));
        for (let m = j + 1; m <= e; m++) ctx.lineTo(sx(posX(m, i)), sy(posY(m, i)));
        if (e === k && S.playing) {
          const p = robotPose(i);
          const d = M.scene.config.axle_offset;
          ctx.lineTo(sx(p.x - d * Math.cos(p.th)), sy(p.y - d * Math.sin(p.th)));
        }
        ctx.stroke();
        j = e;
      }
      ctx.lineCap = "butt";
    }
  }

  // Pedestrians (social force): violet disks, absent (NaN) rows not drawn; the value
  // shown while playing is interpolated only between two present rows.
  function pedestrianPos(j) {
    const k = S.k;
    const P = F.pedestrians.shape[1];
    const o = F.pedestrians.v;
    let x = o[(k * P + j) * 2], y = o[(k * P + j) * 2 + 1];
    if (S.playing && k + 1 < K) {
      const x1 = o[((k + 1) * P + j) * 2], y1 = o[((k + 1) * P + j) * 2 + 1];
      if (Number.isFinite(x1) && Number.isFinite(x)) {
        const t0 = F.t.v[k], t1 = F.t.v[k + 1];
        const f = Math.min(1, Math.max(0, (S.time - t0) / (t1 - t0)));
        x += f * (x1 - x);
        y += f * (y1 - y);
      }
    }
    return { x, y };
  }

  function drawPedestrians() {
    if (!F.pedestrians) return;
    M.scene.pedestrians.forEach((o, j) => {
      const p = pedestrianPos(j);
      if (!Number.isFinite(p.x) || !Number.isFinite(p.y)) return;
      circle(p.x, p.y, o.radius);
      ctx.fillStyle = "#c4b5fd";
      ctx.fill();
      ctx.lineWidth = 1.2;
      ctx.strokeStyle = o.sees_robots ? "#6d28d9" : "#1e1b4b";
      if (!o.sees_robots) ctx.setLineDash([3, 2]);
      ctx.stroke();
      ctx.setLineDash([]);
    });
  }

  function drawMovingObstacles() {
    M.scene.moving_obstacles.forEach((o, j) => {
      const p = obstaclePos(j);
      circle(p.x, p.y, o.radius);
      ctx.fillStyle = "#475569";
      ctx.fill();
      ctx.lineWidth = 1.2;
      ctx.strokeStyle = "#1e293b";
      ctx.stroke();
      label(o.name, sx(p.x), sy(p.y), { size: 10, color: "#ffffff", align: "center", halo: false, weight: "700" });
    });
  }

  // Moving polygons: filled like the moving disks, at their corners of the shown row.
  function drawMovingPolygons() {
    if (!F.polygons) return;
    M.scene.moving_polygons.forEach((o, p) => {
      const v = polygonCorners(p);
      ctx.beginPath();
      v.forEach((q, n) => (n ? ctx.lineTo(sx(q[0]), sy(q[1])) : ctx.moveTo(sx(q[0]), sy(q[1]))));
      ctx.closePath();
      ctx.fillStyle = "#475569";
      ctx.fill();
      ctx.lineWidth = 1.2;
      ctx.lineJoin = "round";
      ctx.strokeStyle = "#1e293b";
      ctx.stroke();
      const cx = v.reduce((a, q) => a + q[0], 0) / v.length;
      const cy = v.reduce((a, q) => a + q[1], 0) / v.length;
      label(o.name, sx(cx), sy(cy), { size: 10, color: "#ffffff", align: "center", halo: false, weight: "700" });
    });
  }

  function drawSensorsInWorld(i) {
    const r = M.scene.robots[i];
    const p = robotPose(i);
    const rho = M.scene.config.sensor_range;
    const beta = (M.scene.config.beam_half_angle * Math.PI) / 180;
    const bearings = M.sensor_bearings_deg;
    const X = sx(p.x), Y = sy(p.y), sc = S.view.scale;
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = "rgba(37,99,235,0.45)";
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.arc(X, Y, (r.radius + rho) * sc, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.setLineDash([]);
    for (let s = 0; s < 16; s++) {
      const reading = F.readings.v[(S.k * N + i) * 16 + s];
      const echo = reading < rho - 1e-9;
      const ang = p.th + (bearings[s] * Math.PI) / 180;
      const rr = (r.radius + Math.max(0, Math.min(rho, reading))) * sc;
      ctx.beginPath();
      ctx.moveTo(X, Y);
      // canvas y is down: world angle a is screen angle -a
      ctx.arc(X, Y, rr, -ang - beta, -ang + beta);
      ctx.closePath();
      ctx.fillStyle = echo ? "rgba(239,68,68,0.16)" : "rgba(59,130,246,0.06)";
      ctx.fill();
      if (echo) {
        ctx.strokeStyle = "rgba(220,38,38,0.75)";
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        ctx.arc(X, Y, rr, -ang - beta, -ang + beta);
        ctx.stroke();
      }
    }
  }

  // The selected robot's own view, when its controller logged one: its tracks (circles of
  // their radius at their positions, velocity arrows of ARROW_SECONDS) and its sub-goal
  // (a diamond, and a dashed line from the robot). Placed relative to the true robot as the
  // robot placed them relative to its odometry pose (done in fuzzynav/replay.py).
  const DIAG = "#7c3aed";
  const ARROW_SECONDS = 1;

  // {subgoal: [x, y] | null, tracks: [[x, y, vx, vy, r], ...]} of robot i at row k
  function diagnosticsOf(k, i) {
    let subgoal = null;
    const tracks = [];
    if (F.subgoal) {
      const j = (k * N + i) * 2;
      const x = F.subgoal.v[j], y = F.subgoal.v[j + 1];
      if (Number.isFinite(x) && Number.isFinite(y)) subgoal = [x, y];
    }
    if (F.tracks) {
      const P = F.tracks.shape[2];
      for (let s = 0; s < P; s++) {
        const j = ((k * N + i) * P + s) * 5;
        const row = Array.from(F.tracks.v.subarray(j, j + 5));
        if (Number.isFinite(row[0]) && Number.isFinite(row[1])) tracks.push(row);
      }
    }
    return { subgoal, tracks };
  }

  function arrow(x0, y0, x1, y1, head) {
    const len = Math.hypot(x1 - x0, y1 - y0);
    if (len < 1) return;
    const ux = (x1 - x0) / len, uy = (y1 - y0) / len;
    const h = Math.min(head, len);
    ctx.beginPath();
    ctx.moveTo(x0, y0);
    ctx.lineTo(x1 - ux * h * 0.6, y1 - uy * h * 0.6);
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - ux * h - uy * h * 0.5, y1 - uy * h + ux * h * 0.5);
    ctx.lineTo(x1 - ux * h + uy * h * 0.5, y1 - uy * h - ux * h * 0.5);
    ctx.closePath();
    ctx.fill();
  }

  function drawDiagnostics(i) {
    const d = diagnosticsOf(S.k, i);
    ctx.strokeStyle = DIAG;
    ctx.fillStyle = DIAG;
    for (const [x, y, vx, vy, r] of d.tracks) {
      const X = sx(x), Y = sy(y);
      ctx.beginPath();
      ctx.arc(X, Y, Math.max(2, (Number.isFinite(r) ? r : 0) * S.view.scale), 0, 2 * Math.PI);
      ctx.fillStyle = "rgba(124,58,237,0.22)";
      ctx.fill();
      ctx.lineWidth = 1.5;
      ctx.stroke();
      ctx.fillStyle = DIAG;
      if (Number.isFinite(vx) && Number.isFinite(vy)) {
        ctx.lineWidth = 1.8;
        arrow(X, Y, sx(x + vx * ARROW_SECONDS), sy(y + vy * ARROW_SECONDS), 7);
      }
    }
    if (d.subgoal) {
      const p = robotPose(i);
      const X = sx(d.subgoal[0]), Y = sy(d.subgoal[1]);
      ctx.setLineDash([6, 4]);
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.moveTo(sx(p.x), sy(p.y));
      ctx.lineTo(X, Y);
      ctx.stroke();
      ctx.setLineDash([]);
      const m = 7;
      ctx.beginPath();
      ctx.moveTo(X, Y - m); ctx.lineTo(X + m, Y); ctx.lineTo(X, Y + m); ctx.lineTo(X - m, Y);
      ctx.closePath();
      ctx.fill();
      ctx.strokeStyle = "#ffffff";
      ctx.lineWidth = 1.2;
      ctx.stroke();
    }
  }

  function drawRobots() {
    const k = S.k;
    for (let i = 0; i < N; i++) {
      const r = M.scene.robots[i];
      const p = robotPose(i);
      const b = branchOf(k, i);
      const X = sx(p.x), Y = sy(p.y);
      const rr = Math.max(3, r.radius * S.view.scale);
      if (S.sel === i || S.hover === i) {
        ctx.beginPath();
        ctx.arc(X, Y, rr + 5, 0, 2 * Math.PI);
        ctx.strokeStyle = S.sel === i ? "rgba(30,41,59,0.85)" : "rgba(30,41,59,0.35)";
        ctx.lineWidth = 2;
        ctx.stroke();
      }
      ctx.beginPath();
      ctx.arc(X, Y, rr, 0, 2 * Math.PI);
      ctx.fillStyle = BRANCH_COLORS[b];
      ctx.fill();
      ctx.lineWidth = 1.6;
      ctx.strokeStyle = BRANCH_DARK[b];
      ctx.stroke();
      // heading arrow
      const ux = Math.cos(p.th), uy = -Math.sin(p.th);
      const tip = rr * 1.75 + 4;
      ctx.strokeStyle = "#0f172a";
      ctx.fillStyle = "#0f172a";
      ctx.lineWidth = 1.8;
      ctx.beginPath();
      ctx.moveTo(X, Y);
      ctx.lineTo(X + ux * (tip - 5), Y + uy * (tip - 5));
      ctx.stroke();
      ctx.beginPath();
      ctx.moveTo(X + ux * tip, Y + uy * tip);
      ctx.lineTo(X + ux * (tip - 7) - uy * 4, Y + uy * (tip - 7) + ux * 4);
      ctx.lineTo(X + ux * (tip - 7) + uy * 4, Y + uy * (tip - 7) - ux * 4);
      ctx.closePath();
      ctx.fill();
      if (b === 4) {
        ctx.strokeStyle = "#7f1d1d";
        ctx.lineWidth = 2.2;
        const c = rr * 0.6;
        ctx.beginPath();
        ctx.moveTo(X - c, Y - c); ctx.lineTo(X + c, Y + c);
        ctx.moveTo(X + c, Y - c); ctx.lineTo(X - c, Y + c);
        ctx.stroke();
      }
      label(r.name, X + rr + 5, Y - rr - 4, { size: 12, weight: "700", color: BRANCH_DARK[b] });
    }
  }

  function drawScaleBar() {
    const len = niceStep(90 / S.view.scale);
    const px = len * S.view.scale;
    const x = 14, y = cssH - 16;
    ctx.strokeStyle = "#334155";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(x, y - 4); ctx.lineTo(x, y); ctx.lineTo(x + px, y); ctx.lineTo(x + px, y - 4);
    ctx.stroke();
    label(`${len} units`, x + px / 2, y - 6, { size: 10, color: "#334155", align: "center", base: "bottom" });
  }

  function render() {
    if (!M || !ctx) return;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    drawArena();
    drawMovingPaths();
    drawWalls();
    drawPolygons();
    drawStatic();
    drawTargets();
    drawPaths();
    if (S.sel >= 0) drawSensorsInWorld(S.sel);
    drawMovingObstacles();
    drawPedestrians();
    drawMovingPolygons();
    if (S.sel >= 0) drawDiagnostics(S.sel);
    drawRobots();
    drawScaleBar();
    updateDom();
  }

  // ---------------------------------------------------------------- drawing: panel

  function setupHiDpi(c, w, h) {
    const r = window.devicePixelRatio || 1;
    if (c.width !== Math.round(w * r) || c.height !== Math.round(h * r)) {
      c.width = Math.round(w * r);
      c.height = Math.round(h * r);
    }
    const g = c.getContext("2d");
    g.setTransform(r, 0, 0, r, 0, 0);
    return g;
  }

  function drawPolar(i) {
    const c = $("polar");
    const W = 312, H = 268;
    const g = setupHiDpi(c, W, H);
    g.clearRect(0, 0, W, H);
    const cx = W / 2, cy = H / 2 + 4, R0 = 104;
    const rho = M.scene.config.sensor_range;
    const beta = (M.scene.config.beam_half_angle * Math.PI) / 180;
    const bearings = M.sensor_bearings_deg;
    const k = S.k;
    // bearing b [deg, + left] with forward up: screen angle (from +x, y down) = -90 - b
    const scr = (bdeg) => ((-90 - bdeg) * Math.PI) / 180;
    const at = (bdeg, r) => [cx + Math.cos(scr(bdeg)) * r, cy + Math.sin(scr(bdeg)) * r];
    // rings
    g.strokeStyle = "#e2e8f0";
    g.lineWidth = 1;
    for (const f of [1 / 3, 2 / 3]) {
      g.beginPath(); g.arc(cx, cy, R0 * f, 0, 2 * Math.PI); g.stroke();
    }
    g.strokeStyle = "#94a3b8";
    g.lineWidth = 1.3;
    g.beginPath(); g.arc(cx, cy, R0, 0, 2 * Math.PI); g.stroke();
    const dSafe = M.scene.config.D_safe;
    if (dSafe < rho) {
      g.setLineDash([4, 3]);
      g.strokeStyle = "#f59e0b";
      g.beginPath(); g.arc(cx, cy, (R0 * dSafe) / rho, 0, 2 * Math.PI); g.stroke();
      g.setLineDash([]);
    }
    // wedges
    for (let s = 0; s < 16; s++) {
      const reading = F.readings.v[(k * N + i) * 16 + s];
      const echo = reading < rho - 1e-9;
      const rr = (R0 * Math.max(0, Math.min(rho, reading))) / rho;
      const a = scr(bearings[s]);
      g.beginPath();
      g.moveTo(cx, cy);
      g.arc(cx, cy, rr, a - beta, a + beta);
      g.closePath();
      const near = 1 - Math.min(1, reading / rho);
      g.fillStyle = echo ? `rgba(239,68,68,${0.22 + 0.55 * near})` : "rgba(59,130,246,0.13)";
      g.fill();
      g.strokeStyle = echo ? "rgba(185,28,28,0.9)" : "rgba(59,130,246,0.35)";
      g.lineWidth = 1;
      g.stroke();
      // sensor name
      const [lx, ly] = at(bearings[s], R0 + 12);
      g.font = `10px ${FONT}`;
      g.fillStyle = "#64748b";
      g.textAlign = "center";
      g.textBaseline = "middle";
      g.fillText(`s${s}`, lx, ly);
    }
    // ring labels
    g.font = `9px ${FONT}`;
    g.textAlign = "center";
    g.textBaseline = "middle";
    g.lineWidth = 3;
    g.strokeStyle = "rgba(255,255,255,0.85)";
    g.fillStyle = "#64748b";
    for (const f of [1 / 3, 2 / 3, 1]) {
      const [lx, ly] = at(-33.75, R0 * f - 6);
      const txt = String(Math.round(rho * f * 10) / 10);
      g.strokeText(txt, lx, ly);
      g.fillText(txt, lx, ly);
    }
    // Phi, the OA-FLC's bearing input (the risk sensor's, or a special situation's
    // replacement), while there is a danger coefficient
    const PhiIn = F.Phi.v[idx2(k, i)];
    const showPhi = Number.isFinite(F.R.v[idx2(k, i)]) && Number.isFinite(PhiIn);
    if (showPhi) {
      const [px, py] = at(PhiIn, R0);
      g.strokeStyle = "#7c2d12";
      g.lineWidth = 1.6;
      g.setLineDash([5, 3]);
      g.beginPath(); g.moveTo(cx, cy); g.lineTo(px, py); g.stroke();
      g.setLineDash([]);
      g.fillStyle = "#7c2d12";
      g.beginPath(); g.arc(px, py, 3.5, 0, 2 * Math.PI); g.fill();
    }
    // target direction: bearing -Psi
    const psi = F.Psi.v[idx2(k, i)];
    if (Number.isFinite(psi)) {
      const [tx, ty] = at(-psi, R0 + 1);
      const a = scr(-psi);
      g.fillStyle = "#059669";
      g.beginPath();
      g.moveTo(tx, ty);
      g.lineTo(tx + Math.cos(a + 2.7) * 9, ty + Math.sin(a + 2.7) * 9);
      g.lineTo(tx + Math.cos(a - 2.7) * 9, ty + Math.sin(a - 2.7) * 9);
      g.closePath();
      g.fill();
    }
    // estimated risk direction phi
    const phi = F.phi.v[idx2(k, i)];
    if (Number.isFinite(phi)) {
      const [x0, y0] = at(phi, R0 * 0.98);
      const [x1, y1] = at(phi, R0 * 0.55);
      g.strokeStyle = "#a21caf";
      g.fillStyle = "#a21caf";
      g.lineWidth = 2;
      g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
      const a = Math.atan2(y1 - y0, x1 - x0);
      g.beginPath();
      g.moveTo(x1, y1);
      g.lineTo(x1 - Math.cos(a - 0.45) * 7, y1 - Math.sin(a - 0.45) * 7);
      g.lineTo(x1 - Math.cos(a + 0.45) * 7, y1 - Math.sin(a + 0.45) * 7);
      g.closePath();
      g.fill();
    }
    // the robot, heading up
    const b = branchOf(k, i);
    g.beginPath(); g.arc(cx, cy, 7, 0, 2 * Math.PI);
    g.fillStyle = BRANCH_COLORS[b]; g.fill();
    g.strokeStyle = BRANCH_DARK[b]; g.lineWidth = 1.4; g.stroke();
    g.fillStyle = "#0f172a";
    g.beginPath(); g.moveTo(cx, cy - 15); g.lineTo(cx - 4, cy - 8); g.lineTo(cx + 4, cy - 8); g.closePath(); g.fill();
    // caption
    g.font = `10px ${FONT}`;
    g.textAlign = "left";
    g.textBaseline = "top";
    g.fillStyle = "#64748b";
    g.fillText(`readings [units], range \u03c1 = ${rho}`, 4, 2);
    g.textAlign = "right";
    let y = 2;
    g.fillStyle = "#059669"; g.fillText("\u25b2 target", W - 4, y); y += 12;
    if (showPhi) { g.fillStyle = "#7c2d12"; g.fillText("- - \u03a6 (OA input)", W - 4, y); y += 12; }
    if (Number.isFinite(phi)) { g.fillStyle = "#a21caf"; g.fillText("\u2192 risk \u03c6", W - 4, y); y += 12; }
    if (dSafe < rho) { g.fillStyle = "#d97706"; g.fillText("- - D_safe", W - 4, y); }
  }

  function buildWheelCache(i, W, H) {
    const r = window.devicePixelRatio || 1;
    const off = document.createElement("canvas");
    off.width = Math.round(W * r);
    off.height = Math.round(H * r);
    const g = off.getContext("2d");
    g.setTransform(r, 0, 0, r, 0, 0);
    const L = 34, Rm = 8, T = 16, B = 20;
    const t0 = F.t.v[0], t1 = Math.max(F.t.v[K - 1] + M.dt, t0 + 1e-6);
    let vmax = M.scene.config.v_max;
    for (let k = 0; k < K; k++) {
      vmax = Math.max(vmax, Math.abs(F.wheels.v[(k * N + i) * 2]), Math.abs(F.wheels.v[(k * N + i) * 2 + 1]));
    }
    vmax *= 1.08;
    const X = (t) => L + ((t - t0) / (t1 - t0)) * (W - L - Rm);
    const Y = (v) => T + ((vmax - v) / (2 * vmax)) * (H - T - B);
    // OA shading, post-steps
    for (let k = 0; k < K; k++) {
      const sh = BRANCH_SHADE[branchOf(k, i)];
      if (!sh) continue;
      const ta = F.t.v[k], tb = k + 1 < K ? F.t.v[k + 1] : ta + M.dt;
      g.fillStyle = sh;
      g.fillRect(X(ta), T, Math.max(0.6, X(tb) - X(ta)), H - T - B);
    }
    // axes
    g.strokeStyle = "#cbd5e1";
    g.lineWidth = 1;
    g.strokeRect(L + 0.5, T + 0.5, W - L - Rm - 1, H - T - B - 1);
    g.beginPath(); g.moveTo(L, Y(0)); g.lineTo(W - Rm, Y(0)); g.stroke();
    g.font = `9px ${FONT}`;
    g.fillStyle = "#64748b";
    g.textAlign = "right";
    g.textBaseline = "middle";
    const vm = M.scene.config.v_max;
    for (const v of [-vm, 0, vm]) g.fillText(String(v), L - 4, Y(v));
    g.textAlign = "center";
    g.textBaseline = "top";
    const tStep = niceStep((t1 - t0) / 6);
    for (let t = Math.ceil(t0 / tStep) * tStep; t <= t1 + 1e-9; t += tStep) {
      g.fillText(String(Math.round(t * 100) / 100), X(t), H - B + 3);
    }
    g.textAlign = "left";
    g.fillText("t [s]", 2, H - B + 3);
    // curves (post-steps)
    for (const [c, col] of [[0, V_LEFT], [1, V_RIGHT]]) {
      g.strokeStyle = col;
      g.lineWidth = 1.4;
      g.beginPath();
      for (let k = 0; k < K; k++) {
        const v = F.wheels.v[(k * N + i) * 2 + c];
        const ta = F.t.v[k], tb = k + 1 < K ? F.t.v[k + 1] : ta + M.dt;
        if (k === 0) g.moveTo(X(ta), Y(v));
        else g.lineTo(X(ta), Y(v));
        g.lineTo(X(tb), Y(v));
      }
      g.stroke();
    }
    // legend
    g.font = `10px ${FONT}`;
    g.textBaseline = "middle";
    let lx = L;
    for (const [txt, col] of [["v_L", V_LEFT], ["v_R", V_RIGHT]]) {
      g.fillStyle = col; g.fillRect(lx, 6, 12, 2.5);
      g.fillStyle = "#334155"; g.fillText(txt, lx + 15, 7);
      lx += 44;
    }
    g.fillStyle = "rgba(245,158,11,0.35)"; g.fillRect(lx, 2, 12, 10);
    g.fillStyle = "#334155"; g.fillText("OA", lx + 15, 7); lx += 36;
    g.fillStyle = "rgba(217,70,239,0.35)"; g.fillRect(lx, 2, 12, 10);
    g.fillStyle = "#334155"; g.fillText("OA+special", lx + 15, 7);
    g.textAlign = "right";
    g.fillStyle = "#64748b";
    g.fillText("units/s", W - Rm, 7);
    return { canvas: off, i, W, H, X, Y, r };
  }

  function drawWheels(i) {
    const c = $("wheels");
    const W = 312, H = 150;
    const g = setupHiDpi(c, W, H);
    if (!wheelCache || wheelCache.i !== i || wheelCache.r !== (window.devicePixelRatio || 1)) {
      wheelCache = buildWheelCache(i, W, H);
    }
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, c.width, c.height);
    g.drawImage(wheelCache.canvas, 0, 0);
    const r = window.devicePixelRatio || 1;
    g.setTransform(r, 0, 0, r, 0, 0);
    const k = S.k;
    const x = wheelCache.X(S.time);
    g.strokeStyle = "#0f172a";
    g.lineWidth = 1.2;
    g.beginPath(); g.moveTo(x, 16); g.lineTo(x, H - 20); g.stroke();
    for (const [cc, col] of [[0, V_LEFT], [1, V_RIGHT]]) {
      const v = F.wheels.v[(k * N + i) * 2 + cc];
      g.beginPath(); g.arc(x, wheelCache.Y(v), 3.2, 0, 2 * Math.PI);
      g.fillStyle = col; g.fill();
      g.strokeStyle = "#fff"; g.lineWidth = 1; g.stroke();
    }
  }

  // ---------------------------------------------------------------- DOM

  function fmtTime(t) {
    return t.toFixed(M.time_decimals);
  }

  function updatePanel() {
    const panel = $("panel");
    $("panel-hint").hidden = S.sel >= 0;
    if (S.sel < 0) {
      panel.hidden = true;
      lastPanelKey = "";
      return;
    }
    panel.hidden = false;
    const i = S.sel, k = S.k;
    const key = `${i}:${k}:${S.playing ? S.time : ""}`;
    if (key === lastPanelKey) return;
    const valuesKey = `${i}:${k}`;
    if (!lastPanelKey.startsWith(valuesKey + ":")) {
      const j = idx2(k, i);
      $("panel-title").textContent = M.robot_names[i];
      const b = branchOf(k, i);
      const badge = $("value-branch");
      badge.textContent = M.branches[b];
      badge.style.background = BRANCH_DARK[b];
      $("value-special").textContent = M.special_situations[F.special.v[j]];
      $("value-R").textContent = formatField(F.R, j);
      $("value-Phi").textContent = formatField(F.Phi, j);
      $("value-phi").textContent = formatField(F.phi, j);
      $("value-Psi").textContent = formatField(F.Psi, j);
      $("value-D").textContent = formatField(F.D, j);
      $("value-clearance").textContent = formatField(F.clearance, j);
      $("value-x").textContent = formatField(F.position, j * 2);
      $("value-y").textContent = formatField(F.position, j * 2 + 1);
      $("value-theta").textContent = formatField(F.heading, j);
      $("value-vL").textContent = formatField(F.wheels, j * 2);
      $("value-vR").textContent = formatField(F.wheels, j * 2 + 1);
      if (F.subgoal || F.tracks) {
        const d = diagnosticsOf(k, i);
        $("diag-tracks").textContent = `${d.tracks.length} track${d.tracks.length === 1 ? "" : "s"}`;
        $("diag-subgoal").textContent = d.subgoal
          ? `(${formatField(F.subgoal, j * 2)}, ${formatField(F.subgoal, j * 2 + 1)})`
          : "none";
      }
      drawPolar(i);
    }
    drawWheels(i);
    lastPanelKey = key;
  }

  let lastRobotListKey = "";
  function updateRobotList() {
    const k = S.k;
    const key = `${k}:${S.sel}`;
    if (key === lastRobotListKey) return;
    lastRobotListKey = key;
    const items = $("robot-list").children;
    for (let i = 0; i < N; i++) {
      const b = branchOf(k, i);
      const li = items[i];
      li.classList.toggle("selected", S.sel === i);
      li.querySelector(".sw").style.background = BRANCH_COLORS[b];
      li.querySelector(".state").textContent = M.branches[b];
    }
  }

  let lastEventKey = -1;
  function updateEvents() {
    if (lastEventKey === S.k) return;
    lastEventKey = S.k;
    const t = F.t.v[S.k];
    for (const li of $("event-list").children) {
      if (li.dataset.time === undefined) continue;
      const past = Number(li.dataset.time) <= t + 1e-9;
      li.classList.toggle("past", past);
      li.classList.toggle("future", !past);
    }
  }

  function updateDom() {
    $("slider").value = String(S.k);
    $("clock").textContent = `t = ${fmtTime(S.playing ? S.time : F.t.v[S.k])} s`;
    // ticks from the rows' times: a run logged every k-th tick has rows 0, k, 2k, ...
    $("tick-label").textContent = `tick ${Math.round(F.t.v[S.k] / M.dt)} / ${Math.round(F.t.v[K - 1] / M.dt)}`;
    const play = $("play");
    const want = S.playing ? "pause" : "play";
    if (play.getAttribute("aria-label") !== want) {
      play.setAttribute("aria-label", want);
      play.querySelector("path").setAttribute("d", S.playing ? ICON_PAUSE : ICON_PLAY);
    }
    updateRobotList();
    updateEvents();
    updatePanel();
  }

  function buildDom() {
    const sc = M.scene;
    document.title = document.title || `fuzzynav replay: ${sc.name}`;
    $("scenario-name").textContent = sc.name + (sc.reconstructed ? " (reconstructed layout)" : "");
    const tEnd = F.t.v[K - 1];
    const info = [
      `config ${sc.config.name}`,
      `seed ${M.seed}`,
      `dt ${M.dt} s`,
      `${N} robot${N === 1 ? "" : "s"}`,
      `${sc.static_obstacles.length} static, ${sc.moving_obstacles.length} moving obstacles` +
        (sc.polygon_obstacles.length ? `, ${sc.polygon_obstacles.length} polygon${sc.polygon_obstacles.length === 1 ? "" : "s"}` : "") +
        (sc.pedestrians ? `, ${sc.pedestrians.length} pedestrian${sc.pedestrians.length === 1 ? "" : "s"}` : "") +
        ((sc.moving_polygons || []).length ? `, ${sc.moving_polygons.length} moving polygon${sc.moving_polygons.length === 1 ? "" : "s"}` : ""),
      `${fmtTime(tEnd)} s`,
    ];
    if (M.stride > 1) info.push(`decimated: 1 row in ${M.stride}`);
    $("run-info").textContent = info.join(" \u00b7 ");
    $("run-info").title = sc.description || "";
    const legend = $("legend");
    M.branches.forEach((name, b) => {
      const it = document.createElement("span");
      it.className = "item";
      it.innerHTML = `<span class="sw" style="background:${BRANCH_COLORS[b]}"></span>`;
      it.append(name);
      legend.append(it);
    });
    const sep = document.createElement("span");
    sep.className = "sep";
    legend.append(sep);
    const bodies = [["static", "static"], ["moving", "moving"], ["path", "obstacle path"]];
    if (sc.polygon_obstacles.length) bodies.push(["polygon", "polygon"]);
    if ((sc.moving_polygons || []).length) bodies.push(["moving", "moving polygon"]);
    if (sc.walls.length) bodies.push(["wall", "wall"]);
    if (F.pedestrians) bodies.push(["pedestrian", "pedestrian (dashed: blind)"]);
    if (F.tracks) bodies.push(["track", "track (selected robot)"]);
    if (F.subgoal) bodies.push(["subgoal", "sub-goal (selected robot)"]);
    $("diag").hidden = !(F.tracks || F.subgoal);
    for (const [cls, txt] of bodies) {
      const it = document.createElement("span");
      it.className = "item";
      it.innerHTML = `<span class="sw ${cls}"></span>`;
      it.append(txt);
      legend.append(it);
    }
    const list = $("robot-list");
    M.robot_names.forEach((name, i) => {
      const li = document.createElement("li");
      li.id = `robot-${i}`;
      li.innerHTML = '<span class="sw"></span><span class="name"></span><span class="state"></span>';
      li.querySelector(".name").textContent = name;
      li.addEventListener("click", () => selectRobot(S.sel === i ? -1 : i));
      list.append(li);
    });
    const ev = $("event-list");
    if (!M.events.length) {
      const li = document.createElement("li");
      li.className = "empty";
      li.textContent = "none";
      ev.append(li);
    }
    for (const e of M.events) {
      const li = document.createElement("li");
      li.dataset.time = String(e.time);
      const kind = document.createElement("span");
      kind.className = `kind-${e.kind}`;
      kind.textContent = e.kind;
      li.append(`${fmtTime(e.time)} s  ${e.robot} `, kind);
      if (e.other) li.append(` ${e.other_kind ? e.other_kind + " " : ""}${e.other}`);
      li.addEventListener("click", () => {
        pause();
        setTime(e.time);
        const i = M.robot_names.indexOf(e.robot);
        if (i >= 0) selectRobot(i);
      });
      ev.append(li);
    }
    const slider = $("slider");
    slider.max = String(K - 1);
    slider.addEventListener("input", () => {
      pause();
      setIndex(Number(slider.value));
    });
    $("play").addEventListener("click", () => (S.playing ? pause() : play()));
    $("step-back").addEventListener("click", () => { pause(); setIndex(S.k - 1); });
    $("step-fwd").addEventListener("click", () => { pause(); setIndex(S.k + 1); });
    $("speed").addEventListener("change", () => setSpeed(Number($("speed").value)));
    $("fit").addEventListener("click", () => { fitView(); render(); });
    $("show-paths").addEventListener("change", () => { S.showPaths = $("show-paths").checked; render(); });
    $("panel-close").addEventListener("click", () => selectRobot(-1));
    document.addEventListener("keydown", onKey);
  }

  // ---------------------------------------------------------------- interaction

  function hitTest(px, py) {
    const x = wx(px), y = wy(py);
    let best = -1, bestD = Infinity;
    for (let i = 0; i < N; i++) {
      const p = robotPose(i);
      const d = Math.hypot(p.x - x, p.y - y);
      const reach = M.scene.robots[i].radius + 4 / S.view.scale;
      if (d <= reach && d < bestD) { best = i; bestD = d; }
    }
    return best;
  }

  function setupPointer() {
    let drag = null;
    canvas.addEventListener("pointerdown", (e) => {
      if (e.button !== 0) return;
      drag = { x: e.clientX, y: e.clientY, ox: S.view.ox, oy: S.view.oy, moved: false, id: e.pointerId };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointermove", (e) => {
      const rect = canvas.getBoundingClientRect();
      if (drag) {
        const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
        if (!drag.moved && Math.hypot(dx, dy) > 3) {
          drag.moved = true;
          canvas.classList.add("dragging");
        }
        if (drag.moved) {
          S.view.ox = drag.ox + dx;
          S.view.oy = drag.oy + dy;
          S.userView = true;
          render();
        }
        return;
      }
      const h = hitTest(e.clientX - rect.left, e.clientY - rect.top);
      canvas.classList.toggle("over-robot", h >= 0);
      if (h !== S.hover) { S.hover = h; render(); }
    });
    const end = (e) => {
      if (!drag) return;
      const wasDrag = drag.moved;
      drag = null;
      canvas.classList.remove("dragging");
      if (e.type === "pointerup" && !wasDrag) {
        const rect = canvas.getBoundingClientRect();
        const h = hitTest(e.clientX - rect.left, e.clientY - rect.top);
        selectRobot(h);
      }
    };
    canvas.addEventListener("pointerup", end);
    canvas.addEventListener("pointercancel", end);
    canvas.addEventListener("pointerleave", () => {
      if (S.hover !== -1 && !drag) { S.hover = -1; render(); }
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      const rect = canvas.getBoundingClientRect();
      const unit = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
      zoomAt(e.clientX - rect.left, e.clientY - rect.top, Math.exp(-e.deltaY * unit * 0.0015));
    }, { passive: false });
  }

  function onKey(e) {
    const tag = e.target && e.target.tagName;
    if (tag === "SELECT" || (tag === "INPUT" && e.target.type !== "range")) return;
    if (e.key === " " && tag !== "BUTTON") {
      e.preventDefault();
      S.playing ? pause() : play();
    } else if ((e.key === "ArrowLeft" || e.key === "ArrowRight") && e.target.id !== "slider") {
      e.preventDefault();
      pause();
      setIndex(S.k + (e.key === "ArrowLeft" ? -1 : 1));
    } else if (e.key === "Home" && e.target.id !== "slider") { pause(); setIndex(0); }
    else if (e.key === "End" && e.target.id !== "slider") { pause(); setIndex(K - 1); }
    else if (e.key === "Escape") selectRobot(-1);
    else if (e.key === "f") { fitView(); render(); }
    else if (e.key === "+" || e.key === "=") zoomAt(cssW / 2, cssH / 2, 1.25);
    else if (e.key === "-") zoomAt(cssW / 2, cssH / 2, 0.8);
  }

  function setIndex(k) {
    S.k = Math.max(0, Math.min(K - 1, Math.round(k)));
    S.time = F.t.v[S.k];
    render();
  }

  function setTime(t) {
    S.time = Math.max(F.t.v[0], Math.min(F.t.v[K - 1], t));
    S.k = rowAtTime(S.time);
    if (!S.playing) S.time = F.t.v[S.k];
    render();
  }

  function selectRobot(i) {
    const j = i === null || i === undefined ? -1 : Number(i);
    S.sel = j >= 0 && j < N ? j : -1;
    lastPanelKey = "";
    render();
  }

  function frame(now) {
    rafId = 0;
    if (!S.playing) return;
    const dtWall = Math.min(0.25, Math.max(0, (now - lastFrame) / 1000));
    lastFrame = now;
    const tEnd = F.t.v[K - 1];
    S.time = Math.min(tEnd, S.time + dtWall * S.speed);
    S.k = rowAtTime(S.time);
    if (S.time >= tEnd) {
      S.playing = false;
      S.time = tEnd;
    }
    render();
    if (S.playing) rafId = requestAnimationFrame(frame);
  }

  function play() {
    if (S.playing) return;
    if (S.k >= K - 1) setIndex(0);
    S.playing = true;
    lastFrame = performance.now();
    render();
    if (!rafId) rafId = requestAnimationFrame(frame);
  }

  function pause() {
    if (!S.playing) return;
    S.playing = false;
    S.time = F.t.v[S.k];
    if (rafId) { cancelAnimationFrame(rafId); rafId = 0; }
    render();
  }

  function setSpeed(s) {
    const v = Number(s);
    if (!(v > 0)) return;
    S.speed = v;
    const sel = $("speed");
    if (sel.value !== String(v)) {
      const opt = Array.from(sel.options).find((o) => Number(o.value) === v);
      if (opt) sel.value = opt.value;
    }
  }

  function panelValues() {
    if (S.sel < 0) return null;
    const out = {};
    for (const el of document.querySelectorAll('#panel [id^="value-"]')) {
      out[el.id.slice(6)] = el.textContent;
    }
    return out;
  }

  // ---------------------------------------------------------------- start

  async function load() {
    M = JSON.parse($("fuzzynav-meta").textContent);
    const buffer = await inflate(base64Bytes($("fuzzynav-data").textContent));
    F = {};
    for (const [name, d] of Object.entries(M.payload.fields)) F[name] = decodeField(buffer, d);
    K = F.t.v.length;
    N = M.robot_names.length;
    NO = M.obstacle_names.length;
    canvas = $("view");
    ctx = canvas.getContext("2d");
    buildDom();
    setupPointer();
    S.k = 0;
    S.time = F.t.v[0];
    new ResizeObserver(resize).observe(canvas);
    resize();
    render();
    $("status").hidden = true;
    return { rows: K, nRows: M.n_rows, robots: N, stride: M.stride };
  }

  const api = {
    ready,
    /** Show trajectory row k (the last kept row at or before it); pauses. */
    setTick(k) { pause(); setIndex(keptIndex(Number(k))); return rowOf(S.k); },
    /** The trajectory row shown. */
    tick: () => rowOf(S.k),
    /** The clock [s]. */
    time: () => S.time,
    setTime(t) { setTime(Number(t)); return S.time; },
    /** Number of trajectory rows, and the rows kept in this page. */
    nTicks: () => M.n_rows,
    rows: () => Array.from(F.rows.v),
    /** Open the panel of robot i (-1 or null: close it). */
    selectRobot(i) { selectRobot(i); return S.sel; },
    selected: () => S.sel,
    /** Text of the panel's #value-* elements, keyed by the part after "value-". */
    panelValues,
    /** What is drawn of the selected robot's diagnostics at the shown row (world
     * coordinates: {subgoal: [x, y] | null, tracks: [[x, y, vx, vy, r], ...]}), or null
     * when no robot is selected or the log has none. */
    diagnostics: () => (S.sel < 0 || !(F.subgoal || F.tracks) ? null : diagnosticsOf(S.k, S.sel)),
    /** World centres [x, y] of the pedestrians drawn at the shown row (null: absent). */
    pedestrians: () =>
      F.pedestrians
        ? M.scene.pedestrians.map((o, j) => {
            const p = pedestrianPos(j);
            return Number.isFinite(p.x) && Number.isFinite(p.y) ? [p.x, p.y] : null;
          })
        : [],
    /** World point [units] to client (viewport) pixel coordinates, and back. */
    worldToScreen(x, y) {
      const r = canvas.getBoundingClientRect();
      return [r.left + sx(x), r.top + sy(y)];
    },
    screenToWorld(cx, cy) {
      const r = canvas.getBoundingClientRect();
      return [wx(cx - r.left), wy(cy - r.top)];
    },
    view: () => ({ scale: S.view.scale, ox: S.view.ox, oy: S.view.oy }),
    fit() { fitView(); render(); },
    play,
    pause,
    playing: () => S.playing,
    setSpeed(s) { setSpeed(s); return S.speed; },
    speed: () => S.speed,
    render() { render(); },
  };
  window.fuzzynavReplay = api;

  function start() {
    load().then(resolveReady, (err) => {
      const st = $("status");
      st.hidden = false;
      st.classList.add("error");
      st.textContent = `Cannot show this replay: ${err && err.message ? err.message : err}`;
      rejectReady(err);
    });
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
