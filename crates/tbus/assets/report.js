// The page of `tbus study` / `tbus report`: plots (uPlot) and the 3D view (three.js)
// from the JSON block #tbus-data. See crates/tbus/src/html.rs for the data layout.
(function () {
  "use strict";
  const t0 = performance.now();
  const D = JSON.parse(document.getElementById("tbus-data").textContent);
  const app = document.getElementById("app");
  const el = (tag, attrs, parent) => {
    const e = document.createElement(tag);
    for (const k in attrs || {}) {
      if (k === "text") e.textContent = attrs[k];
      else e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  };
  const COLORS = { linear: "#1f4e9c", nonlinear: "#b3261e" };
  const hook = (window.__tbus = { data: D, ready: false, charts: [], errors: [] });
  let frame = 0, playing = false, modeAnim = null;

  // ---- summary ----
  const R = D.report || {};
  const S = R.scenario || {};
  el("p", { class: "facts", text:
    `Track: ${S.track}; ${S.speed_kmh} km/h; ${S.t_end_s} s at ${S.sample_rate_hz} Hz. ` +
    `Displacements from static equilibrium, positive up; φ left side up, θ nose down. ` +
    `Drag on a plot to zoom (all time axes follow), wheel to zoom, shift-drag to pan, ` +
    `double-click to reset. Shaded: an axle on an obstacle.` }, app);
  if (R.conclusions) {
    const ul = el("ul", {}, app);
    for (const c of R.conclusions) el("li", { text: `[${c.verdict}] ${c.statement}` }, ul);
  }
  const events = S.events || [];

  // ---- 3D view skeleton (filled in below) ----
  el("h2", { text: "The 29-body model moving (ghost: the 7-DOF model)" }, app);
  const view = el("div", { id: "view3d" }, app);
  const canvasBox = el("div", {}, view);
  const canvas = el("canvas", { id: "canvas3d", width: 900, height: 480 }, canvasBox);
  const slider = el("input", { id: "tslider", type: "range", min: 0, max: 0, value: 0, step: 1 }, canvasBox);
  const controls = el("div", { id: "controls3d" }, view);
  const tlabel = el("div", { id: "tlabel", text: "t = 0 s" }, controls);
  const play = el("button", { id: "play", text: "play" }, controls);
  const speedSel = el("select", { id: "speed" }, controls);
  for (const s of [1, 0.5, 0.25, 0.1]) el("option", { value: s, text: `${s}× real time` }, speedSel);
  const scaleLab = el("label", { text: "displacements × " }, controls);
  const scaleSel = el("select", { id: "exaggerate" }, scaleLab);
  for (const s of [1, 5, 10, 20]) el("option", { value: s, text: String(s) }, scaleSel);
  scaleSel.value = "10";
  const ghostLab = el("label", {}, controls);
  const ghostBox = el("input", { type: "checkbox", id: "ghost", checked: "" }, ghostLab);
  ghostLab.appendChild(document.createTextNode(" show the 7-DOF model as a ghost"));
  const modeInfo = el("div", { id: "modeinfo", class: "note" }, controls);
  el("div", { class: "note", text:
    "Every body moves by its own pose from the full 47-coordinate state of the 29-body run " +
    "(poses.csv: steering, rod travel and seat bounce included); the ghost moves by the 7-DOF " +
    "model's seven coordinates; a 29-body mode moves every body by its full shape (through the forward kinematics), the ghost by the 7-DOF shape. " +
    "Magenta dot: the driver seat's body-frame origin. Red tyre: off the road. Green lines: air springs; orange: bushings (rod ends, damper top eyes); " +
    "black dots: joints. Drag to orbit, wheel to zoom." }, controls);

  // ---- modes table ----
  const modesBox = el("div", {}, app);

  // ---- charts ----
  const charts = [];
  let syncing = false;
  let cursorTime = 0;
  function bandsHook(u) {
    const ctx = u.ctx;
    const { left, top, width, height } = u.bbox;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    for (const e of events) {
      const x0 = u.valToPos(e.t0, "x", true), x1 = u.valToPos(e.t1, "x", true);
      ctx.fillStyle = e.axle === "front" ? "rgba(255,190,60,0.25)" : "rgba(60,170,90,0.22)";
      ctx.fillRect(x0, top, Math.max(1, x1 - x0), height);
      ctx.fillStyle = "#555";
      ctx.font = `${10 * devicePixelRatio}px sans-serif`;
      // Front labels on the first line, rear on the second: the two axles'
      // passages of one obstacle lie closer than a label is wide.
      const line = e.axle === "front" ? 1 : 2;
      ctx.fillText(e.axle, x0 + 2, top + 11 * line * devicePixelRatio);
    }
    ctx.restore();
  }
  function timeMarkerHook(u) {
    const x = u.valToPos(cursorTime, "x", true);
    const { top, height, left, width } = u.bbox;
    if (x < left || x > left + width) return;
    const ctx = u.ctx;
    ctx.save();
    ctx.strokeStyle = "rgba(0,0,0,0.45)";
    ctx.setLineDash([4, 3]);
    ctx.beginPath();
    ctx.moveTo(x, top);
    ctx.lineTo(x, top + height);
    ctx.stroke();
    ctx.restore();
  }
  // The time range every time plot shows (null: the whole run); plots created
  // later (lazily, on scrolling) start with it.
  let xRange = null;
  function syncX(src, min, max) {
    if (syncing) return;
    syncing = true;
    xRange = { min, max };
    for (const c of charts) if (c.u && c.u !== src && c.chart.group !== "psd" && c.chart.group !== "frf") c.u.setScale("x", { min, max });
    syncing = false;
  }
  function wheelPan(u) {
    const over = u.over;
    over.addEventListener("wheel", (e) => {
      e.preventDefault();
      const { min, max } = u.scales.x;
      const x = u.posToVal(e.offsetX, "x");
      const f = e.deltaY < 0 ? 0.8 : 1.25;
      u.setScale("x", { min: x - (x - min) * f, max: x + (max - x) * f });
    }, { passive: false });
    over.addEventListener("mousedown", (e) => {
      if (!e.shiftKey) return;
      e.stopPropagation();
      e.preventDefault();
      const x0 = e.clientX, { min, max } = u.scales.x;
      const per = (max - min) / u.over.clientWidth;
      const move = (m) => {
        const dx = (m.clientX - x0) * per;
        u.setScale("x", { min: min - dx, max: max - dx });
      };
      const up = () => { document.removeEventListener("mousemove", move); document.removeEventListener("mouseup", up); };
      document.addEventListener("mousemove", move);
      document.addEventListener("mouseup", up);
    }, true);
  }
  function fmt(v) {
    if (v == null || !isFinite(v)) return "–";
    const a = Math.abs(v);
    return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : v.toPrecision(4);
  }
  // Shared y ranges of the paper figures (linear and nonlinear side by side).
  const shared = {};
  for (const c of D.charts) {
    if (!c.shared_y) continue;
    for (const ys of c.y) for (const v of ys) {
      if (!isFinite(v)) continue;
      const s = (shared[c.shared_y] = shared[c.shared_y] || [Infinity, -Infinity]);
      s[0] = Math.min(s[0], v * c.scale);
      s[1] = Math.max(s[1], v * c.scale);
    }
  }
  const tEnd = S.t_end_s || 1;
  // A plot is a placeholder until it comes near the viewport (or the test hook
  // asks for it): building ~60 uPlot instances up front would cost the page its
  // 2 s time to interactive.
  function makeChart(c, parent, eager) {
    const box = el("div", { class: "chart", "data-chart": c.id }, parent);
    const rec = { id: c.id, u: null, box, chart: c };
    rec.build = () => { if (!rec.u) buildChart(rec); return rec.u; };
    charts.push(rec);
    hook.charts.push({ id: c.id, box, get u() { return rec.build(); }, get canvas() { return rec.build().ctx.canvas; } });
    if (eager) rec.build();
    return rec;
  }
  function buildChart(rec) {
    const c = rec.chart, box = rec.box;
    // PSD and FRF plots: frequency on x, log scales on both axes.
    const psd = c.group === "psd" || c.group === "frf";
    // A log axis has no place for zero: a PSD value ≤ 0 is left out.
    const data = [c.x].concat(c.y.map((ys) => ys.map((v) => (psd && !(v > 0) ? null : v * c.scale))));
    const series = [{ label: psd ? "f (Hz)" : "t (s)", value: (u, v) => (v == null ? "–" : v.toFixed(psd ? 2 : 4)) }];
    c.series.forEach((s) => series.push({
      label: c.group === "frf" ? s.column : `${s.model}`, stroke: COLORS[s.model] || "#333", width: 1.25,
      dash: s.model === "nonlinear" && c.series.length > 1 ? [6, 3] : undefined,
      value: (u, v) => fmt(v), points: { show: false },
    }));
    const yr = c.shared_y && shared[c.shared_y];
    const pad = yr ? 0.05 * (yr[1] - yr[0] || 1) : 0;
    const w = Math.max(380, box.clientWidth || 440);
    const opts = {
      title: c.title, width: w, height: 220,
      scales: psd ? {
        x: { time: false, distr: 3 },
        y: { distr: 3 },
      } : {
        x: { time: false, range: (u, mn, mx) => [mn, mx] },
        y: yr ? { range: [yr[0] - pad, yr[1] + pad] } : { auto: true },
      },
      series,
      axes: [{ label: psd ? "f (Hz)" : "t (s)", size: 36 },
        // Log axes span decades: powers of ten in exponent form.
        psd ? { label: c.display_unit, size: 60, values: (u, vs) => vs.map((v) => (v == null ? "" : v.toExponential(0))) }
          : { label: c.display_unit, size: 60 }],
      cursor: { sync: { key: psd ? "tbus-f" : "tbus-t" }, drag: { x: true, y: false }, points: { show: false } },
      legend: { live: true },
      hooks: psd ? {} : {
        drawClear: [bandsHook],
        draw: [timeMarkerHook],
        setScale: [(u, key) => { if (key === "x") syncX(u, u.scales.x.min, u.scales.x.max); }],
        setCursor: [(u) => {
          const i = u.cursor.idx;
          if (i != null && u.cursor.event && !playing) setTimeFromCharts(u.data[0][i]);
        }],
      },
    };
    const u = new uPlot(opts, data, box);
    rec.u = u;
    wheelPan(u);
    if (!psd && xRange) { syncing = true; u.setScale("x", xRange); syncing = false; }
  }
  el("h2", { text: "The paper's figures 6–9: linear (left) and nonlinear (right), same scales" }, app);
  const paper = el("div", { class: "grid2" }, app);
  for (const c of D.charts.filter((c) => c.group === "paper")) makeChart(c, paper, true);
  el("h2", { text: "Every output channel, both models overlaid (linear solid, nonlinear dashed)" }, app);
  const chBox = el("div", { class: "grid3" }, app);
  for (const c of D.charts.filter((c) => c.group === "channels")) makeChart(c, chBox);
  el("h2", { text: "Power spectral densities (Welch, Hann, 50 % overlap; log scales)" }, app);
  const psdBox = el("div", { class: "grid3" }, app);
  for (const c of D.charts.filter((c) => c.group === "psd")) makeChart(c, psdBox);
  const frfs = D.charts.filter((c) => c.group === "frf");
  if (frfs.length) {
    el("h2", { text: "Transmissibility per metre of road height (7-DOF exact; 29-body linearised about static equilibrium; log scales)" }, app);
    const frfBox = el("div", { class: "grid3" }, app);
    for (const c of frfs) makeChart(c, frfBox);
  }

  // Charts redraw their time marker when visible only (a full redraw of every
  // chart per animation frame would cost more than the frame).
  const visible = new Set();
  const io = new IntersectionObserver((es) => {
    for (const e of es) {
      const r = charts.find((c) => c.box === e.target);
      if (e.isIntersecting) { r.build(); visible.add(r); } else visible.delete(r);
    }
  }, { rootMargin: "600px 0px" });
  for (const c of charts) io.observe(c.box);
  function redrawMarkers() { for (const c of visible) if (c.u) c.u.redraw(false, false); }

  // ---- 3D ----
  const M = D.motion || { t: [] };
  const nFrames = M.t.length;
  slider.max = Math.max(0, nFrames - 1);
  const three = { ok: false };
  hook.three = three;
  function setupThree() {
    const sc = D.scene;
    if (!sc || typeof THREE === "undefined") { three.reason = "no scene data"; return; }
    let renderer;
    try {
      renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      three.reason = "WebGL is not available: " + e.message;
      el("p", { class: "note", text: "3D view unavailable: " + three.reason }, canvasBox);
      return;
    }
    renderer.setPixelRatio(1);
    renderer.setSize(900, 480, false);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf4f6f8);
    scene.add(new THREE.AmbientLight(0xffffff, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(-5, 8, 12);
    scene.add(sun);
    const cb = sc.bodies.find((b) => b.name === "car_body") || sc.bodies[0];
    const cx = cb.p[0];
    const camera = new THREE.PerspectiveCamera(35, 900 / 480, 0.1, 200);
    camera.up.set(0, 0, 1);
    camera.position.set(cx - 3, 12.5, 4.2);
    const orbit = new THREE.OrbitControls(camera, canvas);
    orbit.target.set(cx, 0, 0.8);
    orbit.update();
    // One group per carrier and model; children placed relative to the pivot.
    const pivots = { body: sc.pivots.body, fl: sc.pivots.fl, fr: sc.pivots.fr, rear: sc.pivots.rear, ground: [0, 0, 0] };
    function rig(ghost) {
      const g = {};
      for (const k in pivots) {
        const grp = new THREE.Group();
        grp.position.set(...pivots[k]);
        scene.add(grp);
        g[k] = grp;
      }
      const mat = (color) => ghost
        ? new THREE.MeshBasicMaterial({ color: 0x2060d0, transparent: true, opacity: 0.18, depthWrite: false })
        : new THREE.MeshLambertMaterial({ color, transparent: true, opacity: 0.85 });
      const objs = {};
      for (const b of sc.bodies) {
        // Wheels are drawn as their tyres below.
        if (b.name.includes("wheel")) continue;
        const big = b.name === "car_body";
        const geo = new THREE.BoxGeometry(...b.size);
        const m = new THREE.Mesh(geo, mat(big ? 0xc8ccd2 : 0x8a6d3b));
        if (big) {
          m.material.opacity = ghost ? 0.0 : 0.12;
          m.material.depthWrite = false;
          m.add(new THREE.LineSegments(new THREE.EdgesGeometry(geo),
            new THREE.LineBasicMaterial(ghost ? { color: 0x2060d0, transparent: true, opacity: 0.5 } : { color: 0x6a7686 })));
        }
        const pv = pivots[b.carrier];
        m.position.set(b.p[0] - pv[0], b.p[1] - pv[1], b.p[2] - pv[2]);
        g[b.carrier].add(m);
        objs[b.name] = m;
      }
      const tyres = {};
      for (const t of sc.tyres) {
        const geo = new THREE.CylinderGeometry(t.radius, t.radius, 0.28, 24);
        const m = new THREE.Mesh(geo, ghost ? mat(0) : new THREE.MeshLambertMaterial({ color: 0x222222 }));
        const pv = pivots[t.carrier];
        m.position.set(t.p[0] - pv[0], t.p[1] - pv[1], t.p[2] - pv[2]);
        g[t.carrier].add(m);
        tyres[t.name] = m;
      }
      return { g, objs, tyres };
    }
    const main = rig(false), ghost = rig(true);
    // The run's own rig: one group per body, moved by the body's pose (poses.csv).
    const PZ = M.poses;
    const hasPoses = !!(PZ && sc.bodies.every((b) => !b.o0 || PZ[`body_${b.name}_x`]));
    const poseRig = { g: { ground: new THREE.Group() }, tyres: {}, q0: {} };
    scene.add(poseRig.g.ground);
    if (hasPoses) {
      for (const b of sc.bodies) {
        const grp = new THREE.Group();
        scene.add(grp);
        poseRig.g[b.name] = grp;
        poseRig.q0[b.name] = new THREE.Quaternion().setFromEuler(new THREE.Euler(b.r0[0], b.r0[1], b.r0[2], "XYZ"));
        if (b.name.includes("wheel")) continue;
        const big = b.name === "car_body";
        const geo = new THREE.BoxGeometry(...b.size);
        const m = new THREE.Mesh(geo, new THREE.MeshLambertMaterial({ color: big ? 0xc8ccd2 : 0x8a6d3b, transparent: true, opacity: big ? 0.12 : 0.85, depthWrite: !big }));
        if (big) m.add(new THREE.LineSegments(new THREE.EdgesGeometry(geo), new THREE.LineBasicMaterial({ color: 0x6a7686 })));
        m.position.set(...b.com_local);
        grp.add(m);
      }
      for (const t of sc.tyres) {
        const m = new THREE.Mesh(new THREE.CylinderGeometry(t.radius, t.radius, 0.28, 24), new THREE.MeshLambertMaterial({ color: 0x222222 }));
        m.position.set(...t.local);
        (poseRig.g[t.body] || poseRig.g.ground).add(m);
        poseRig.tyres[t.name] = m;
      }
      // The run's rig replaces the carrier rig (kept for the modes).
      main.tyresRun = poseRig.tyres;
    }
    const qa = new THREE.Quaternion(), qb = new THREE.Quaternion(), eu = new THREE.Euler();
    const axis = new THREE.Vector3();
    // A 29-body mode: body poses at equally spaced phases (the full shape through
    // the forward kinematics), interpolated linearly in phase.
    const modeBodies = (D.modes && D.modes.bodies) || [];
    function modePoses(P, ph) {
      const n = P.length, x = ((ph / (2 * Math.PI)) % 1 + 1) % 1 * n;
      const i0 = Math.floor(x) % n, i1 = (i0 + 1) % n, a = x - Math.floor(x);
      modeBodies.forEach((name, b) => {
        const g = poseRig.g[name];
        if (!g) return;
        const v = (j) => (1 - a) * P[i0][6 * b + j] + a * P[i1][6 * b + j];
        g.position.set(v(0), v(1), v(2));
        eu.set(v(3), v(4), v(5), "XYZ");
        g.quaternion.setFromEuler(eu);
      });
    }
    function posePoses(f, k) {
      const fr = Math.max(0, Math.min(f, (M.pose_t || []).length - 1));
      for (const b of sc.bodies) {
        const g = poseRig.g[b.name];
        const v = (c) => PZ[`body_${b.name}_${c}`][fr];
        g.position.set(b.o0[0] + k * (v("x") - b.o0[0]), b.o0[1] + k * (v("y") - b.o0[1]), b.o0[2] + k * (v("z") - b.o0[2]));
        // Rotation from rest exaggerated k times: R = (R R0ᵀ)^k R0 (axis-angle of
        // the relative rotation, angle × k).
        eu.set(v("rx"), v("ry"), v("rz"), "XYZ");
        qa.setFromEuler(eu);
        const q0 = poseRig.q0[b.name];
        qb.copy(q0).invert().premultiply(qa); // qa · q0⁻¹
        if (qb.w < 0) qb.set(-qb.x, -qb.y, -qb.z, -qb.w);
        const s = Math.hypot(qb.x, qb.y, qb.z);
        if (s > 1e-12) {
          const ang = 2 * Math.atan2(s, qb.w);
          axis.set(qb.x / s, qb.y / s, qb.z / s);
          qb.setFromAxisAngle(axis, ang * k);
        } else qb.identity();
        g.quaternion.copy(qb.multiply(q0));
      }
    }
    // Force elements: lines whose ends follow their carriers.
    const lineMats = {
      air_spring: new THREE.LineBasicMaterial({ color: 0x0a9d32 }),
      bushing: new THREE.LineBasicMaterial({ color: 0xd0602a }),
    };
    const otherMat = new THREE.LineBasicMaterial({ color: 0x7a3db8 });
    // Joints: dots at their points, moving with the child's carrier.
    const jointMat = new THREE.MeshBasicMaterial({ color: 0x111111 });
    for (const j of sc.joints || []) {
      const m = new THREE.Mesh(new THREE.SphereGeometry(0.035, 8, 6), jointMat);
      const pv = pivots[j.carrier];
      if (hasPoses) {
        m.position.set(...j.local);
        (poseRig.g[j.body] || poseRig.g.ground).add(m);
      } else {
        m.position.set(j.p[0] - pv[0], j.p[1] - pv[1], j.p[2] - pv[2]);
        main.g[j.carrier].add(m);
      }
    }
    const elems = sc.elements.map((e) => {
      const geo = new THREE.BufferGeometry();
      geo.setAttribute("position", new THREE.Float32BufferAttribute(new Float32Array(6), 3));
      const line = new THREE.Line(geo, lineMats[e.kind] || otherMat);
      scene.add(line);
      return { e, line };
    });
    // Road: one polyline per tyre track, in a group that moves back at the speed.
    const road = new THREE.Group();
    scene.add(road);
    const xFront = Math.max(...sc.tyres.map((t) => t.p[0]));
    const v = sc.speed;
    const roadMat = new THREE.LineBasicMaterial({ color: 0x333333 });
    for (const r of sc.roads) {
      const xt = xFront - r.offset;
      const pts = [xt - 30, r.y, 0, xt, r.y, r.h.length ? r.h[0] : 0];
      for (let k = 0; k < r.h.length; k++) pts.push(xt + v * M.t[k], r.y, r.h[k]);
      const geo = new THREE.BufferGeometry();
      geo.setAttribute("position", new THREE.Float32BufferAttribute(pts, 3));
      road.add(new THREE.Line(geo, roadMat));
    }
    // The sprung CoG probe: drawn on top of everything, for the eye and the test.
    const probe = new THREE.Mesh(new THREE.SphereGeometry(0.07, 12, 8),
      new THREE.MeshBasicMaterial({ color: 0xff00ff, depthTest: false, transparent: true, opacity: 1 }));
    probe.renderOrder = 999;
    // On the driver seat's body-frame origin (its pose in poses.csv), else the sprung CoG.
    const probeBody = hasPoses && poseRig.g.driver_seat ? "driver_seat" : null;
    if (probeBody) poseRig.g[probeBody].add(probe);
    else main.g.body.add(probe);
    const tmp = new THREE.Vector3();
    function pose(r, q, k) {
      // q: {phi, theta, z, z1, z2, z3, phi3} (rad, m); k: displacement scale.
      const P = pivots;
      r.g.body.position.set(P.body[0], P.body[1], P.body[2] + k * q.z);
      r.g.body.rotation.set(k * q.phi, k * q.theta, 0, "XYZ");
      r.g.fl.position.set(P.fl[0], P.fl[1], P.fl[2] + k * q.z1);
      r.g.fr.position.set(P.fr[0], P.fr[1], P.fr[2] + k * q.z2);
      r.g.rear.position.set(P.rear[0], P.rear[1], P.rear[2] + k * q.z3);
      r.g.rear.rotation.set(k * q.phi3, 0, 0, "XYZ");
    }
    function worldOfBody(body, local) {
      const g = poseRig.g[body] || poseRig.g.ground;
      g.updateMatrixWorld(true);
      return tmp.set(local[0], local[1], local[2]).applyMatrix4(g.matrixWorld).clone();
    }
    function worldOf(r, carrier, p) {
      const pv = pivots[carrier];
      tmp.set(p[0] - pv[0], p[1] - pv[1], p[2] - pv[2]);
      r.g[carrier].updateMatrixWorld(true);
      return tmp.applyMatrix4(r.g[carrier].matrixWorld).clone();
    }
    const COORDS = ["phi", "theta", "z", "z1", "z2", "z3", "phi3"];
    function qAt(model, f) {
      const m = M[model] || {};
      const q = {};
      for (const c of COORDS) q[c] = m[c] ? m[c][f] : 0;
      return q;
    }
    function render() {
      const k = Number(scaleSel.value);
      let tNow;
      const usePoses = hasPoses && (!modeAnim || !!modeAnim.poses);
      for (const k2 in main.g) main.g[k2].visible = !usePoses;
      for (const k2 in poseRig.g) poseRig.g[k2].visible = usePoses;
      if (modeAnim) {
        const ph = ((performance.now() - modeAnim.start) / 1500) * 2 * Math.PI;
        pose(main, modeAnim.q(modeAnim.non, ph), 1);
        pose(ghost, modeAnim.q(modeAnim.lin, ph), 1);
        if (usePoses) modePoses(modeAnim.poses, ph);
        tNow = M.t[frame] || 0;
      } else {
        pose(main, qAt("nonlinear", frame), k);
        pose(ghost, qAt("linear", frame), k);
        if (usePoses) posePoses(frame, k);
        tNow = M.t[frame] || 0;
        for (const t of sc.tyres) {
          const c = (M.nonlinear || {})[`tyre_${t.name}_contact`];
          const off = c && c[frame] < 0.5;
          const tyre = (usePoses ? poseRig.tyres : main.tyres)[t.name];
          if (tyre) tyre.material.color.setHex(off ? 0xff2020 : 0x222222);
        }
      }
      road.position.set(-v * tNow, 0, 0);
      road.visible = !modeAnim;
      for (const r of [ghost]) for (const k2 in r.g) r.g[k2].visible = ghostBox.checked;
      for (const { e, line } of elems) {
        const a = usePoses ? worldOfBody(e.a.body, e.a.local) : worldOf(main, e.a.carrier, e.a.p);
        const b = usePoses ? worldOfBody(e.b.body, e.b.local) : worldOf(main, e.b.carrier, e.b.p);
        const pos = line.geometry.attributes.position;
        pos.setXYZ(0, a.x, a.y, a.z);
        pos.setXYZ(1, b.x, b.y, b.z);
        pos.needsUpdate = true;
      }
      renderer.render(scene, camera);
    }
    orbit.addEventListener("change", render);
    ghostBox.addEventListener("change", render);
    scaleSel.addEventListener("change", render);
    Object.assign(three, {
      ok: true, render, camera, scene, probeBody, hasPoses,
      // The camera's matrices (column-major, as three.js stores them), for a
      // projection done outside the page.
      cameraMatrices: () => {
        camera.updateMatrixWorld(true);
        return { view: Array.from(camera.matrixWorldInverse.elements), proj: Array.from(camera.projectionMatrix.elements), width: canvas.width, height: canvas.height };
      },
      worldOf: (model, carrier, p) => worldOf(model === "linear" ? ghost : main, carrier, p),
      // World point (m) to canvas pixels (the drawing buffer's, origin top left).
      toCanvas: (w) => {
        camera.updateMatrixWorld(true);
        const p = new THREE.Vector3(w[0], w[1], w[2]).project(camera);
        return [(p.x + 1) / 2 * canvas.width, (1 - p.y) / 2 * canvas.height];
      },
      startMode: (lin, non, label, poses) => {
        modeAnim = { lin, non, poses, start: performance.now(),
          q: (shape, ph) => {
            const q = {};
            COORDS.forEach((c, i) => {
              const s = shape ? shape[i] : [0, 0];
              q[c] = s[0] * Math.cos(ph) - s[1] * Math.sin(ph);
            });
            return q;
          } };
        modeInfo.textContent = label + " — click the row again to stop";
        loop();
      },
      stopMode: () => { modeAnim = null; modeInfo.textContent = ""; render(); },
      modeRunning: () => !!modeAnim,
    });
  }
  try { setupThree(); } catch (e) { three.reason = String(e); console.warn("3D view: " + e); }

  function setFrame(f, fromCharts) {
    frame = Math.max(0, Math.min(nFrames - 1, f | 0));
    slider.value = frame;
    cursorTime = M.t[frame] || 0;
    tlabel.textContent = `t = ${cursorTime.toFixed(3)} s`;
    if (three.ok && !three.modeRunning()) three.render();
    if (!fromCharts) redrawMarkers();
  }
  function frameOf(t) {
    // Frames are uniform in time.
    if (nFrames < 2) return 0;
    const dt = (M.t[nFrames - 1] - M.t[0]) / (nFrames - 1);
    return Math.round((t - M.t[0]) / dt);
  }
  function setTimeFromCharts(t) { setFrame(frameOf(t), true); redrawMarkers(); }
  slider.addEventListener("input", () => setFrame(Number(slider.value)));
  let last = 0, simT = 0;
  function loop(now) {
    if (three.ok && three.modeRunning()) { three.render(); requestAnimationFrame(loop); return; }
    if (!playing) return;
    if (now !== undefined && last) {
      simT += ((now - last) / 1000) * Number(speedSel.value);
      if (simT > (M.t[nFrames - 1] || 0)) simT = 0;
      setFrame(frameOf(simT));
    }
    last = now || 0;
    requestAnimationFrame(loop);
  }
  play.addEventListener("click", () => {
    playing = !playing;
    play.textContent = playing ? "pause" : "play";
    if (three.ok) three.stopMode();
    simT = M.t[frame] || 0;
    last = 0;
    if (playing) requestAnimationFrame(loop);
  });

  // ---- modes ----
  const MD = D.modes;
  el("h2", { text: "Natural modes, matched by shape" }, modesBox);
  if (MD && MD.pairs) {
    el("p", { class: "note", text: MD.note || "" }, modesBox);
    const tab = el("table", { class: "modes", id: "modes" }, modesBox);
    const hd = el("tr", {}, tab);
    for (const h of ["7-DOF f (Hz)", "ζ", "shape", "29-body f (Hz)", "ζ", "shape", "MAC"]) el("th", { text: h }, hd);
    const f3 = (x) => (x == null ? "–" : Number(x).toFixed(3));
    const kind = (m) => (m ? (m.overdamped ? `overdamped (${m.dominant})` : m.dominant) : "–");
    MD.pairs.forEach((p, i) => {
      const tr = el("tr", { class: "row", "data-mode": i }, tab);
      const l = p.linear, n = p.nonlinear;
      for (const v of [f3(l && l.frequency_hz), f3(l && l.damping_ratio), kind(l),
        f3(n && n.frequency_hz), f3(n && n.damping_ratio), kind(n), f3(p.mac)]) el("td", { text: v }, tr);
      tr.addEventListener("click", () => {
        if (!three.ok) return;
        const was = tr.classList.contains("active");
        for (const r of tab.querySelectorAll("tr")) r.classList.remove("active");
        if (was) { three.stopMode(); return; }
        tr.classList.add("active");
        playing = false; play.textContent = "play";
        three.startMode(l && l.shape_display, n && n.shape_display,
          `mode: 7-DOF ${f3(l && l.frequency_hz)} Hz / 29-body ${f3(n && n.frequency_hz)} Hz` +
          (n && n.poses ? " (29-body: every body by the full mode shape)" : ""), n && n.poses);
      });
    });
  } else {
    el("p", { class: "note", text: "Mode shapes were not exported for this page." }, modesBox);
  }

  setFrame(0);
  hook.setTime = (t) => setFrame(frameOf(t));
  hook.frameTime = () => M.t[frame];
  hook.scriptMs = performance.now() - t0;
  // Interactive once the first frame with everything drawn is on screen.
  requestAnimationFrame(() => {
    hook.readyAt = performance.now();
    hook.ready = true;
  });
})();
