// Opens a `tbus study` directory's report.html from a file:// URL in headless
// Chromium (Debian's /usr/bin/chromium driven by playwright-core) and checks it:
//   1. no console errors and no uncaught exceptions while loading and using it;
//   2. every plot canvas is non-blank (enough non-background pixels);
//   3. the time slider moves the 3D model: two renders at different times differ
//      in the model's region, and the driver seat's rendered body-frame origin
//      (the centroid of the magenta probe's pixels) matches its pose in
//      poses.csv (read here, not from the page), projected here with the
//      camera's matrices, to PIXEL_TOL;
//   4. the page's embedded data equal the CSV values at every kept sample;
//   5. a click on a mode row animates the model; a tyre off the road (by
//      nonlinear_ride.csv) is drawn red; zooming one plot zooms all;
//   6. time to interactive (navigation start to window.__tbus.ready: the 3D
//      view and figures 6–9 drawn; the other plots build on scrolling) ≤ TTI_MS.
// Usage: node check-report.mjs RUN_DIR [--browser chromium|firefox] [--screenshots DIR]
// Exit status 0 when every check passes, 1 otherwise; one line per check.
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";

const PIXEL_TOL = 2.0; // px: the probe's centroid is exact to well under a pixel
// (a 12-segment sphere ~8 px across, symmetric about its centre); 2 px leaves room
// for anti-aliasing at its rim, while a wrong z (×10 display scale: 1 mm ≈ 0.7 px,
// and the CoG moves tens of mm) or a wrong time shows as many pixels.
const TTI_MS = 2000; // the target on this machine
const MIN_INK = 200; // px of a 440×220 plot that are not background: axes alone give more

const args = process.argv.slice(2);
const runDir = args[0];
if (!runDir) {
  console.error("usage: node check-report.mjs RUN_DIR [--screenshots DIR]");
  process.exit(2);
}
const shotsAt = args.indexOf("--screenshots");
const shotDir = shotsAt >= 0 ? args[shotsAt + 1] : null;
const html = path.resolve(runDir, "report.html");
if (!fs.existsSync(html)) {
  console.error(`no ${html}`);
  process.exit(1);
}

function readCsv(file) {
  const lines = fs.readFileSync(path.join(runDir, file), "utf8").split("\n").filter((l) => l && !l.startsWith("#"));
  const names = lines[0].split(",");
  const cols = names.map(() => []);
  for (let k = 1; k < lines.length; k++) {
    const f = lines[k].split(",");
    for (let c = 0; c < names.length; c++) cols[c].push(Number(f[c]));
  }
  const out = {};
  names.forEach((n, c) => (out[n] = cols[c]));
  return out;
}

const failures = [];
const check = (name, ok, detail) => {
  console.log(`browser: ${ok ? "ok  " : "FAIL"} ${name}${detail ? ": " + detail : ""}`);
  if (!ok) failures.push(name);
};

// --browser chromium (default): Debian's chromium driven by playwright-core.
// --browser firefox: Debian's firefox-esr driven by puppeteer-core over WebDriver
// BiDi (playwright-core needs its own patched Firefox). Headless Firefox finds no
// GL driver here ("Exhausted GL driver options"), so it runs headed on the X
// display in $DISPLAY (xtask starts an Xvfb) with Mesa's software GL; the time
// to interactive is reported there but the ≤ 2 s goal is Chromium's.
const browserAt = args.indexOf("--browser");
const browserName = browserAt >= 0 ? args[browserAt + 1] : "chromium";
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), `tbus-${browserName}-`));
let ctx, page;
if (browserName === "firefox") {
  const puppeteer = (await import("puppeteer-core")).default;
  ctx = await puppeteer.launch({
    browser: "firefox",
    protocol: "webDriverBiDi",
    executablePath: process.env.FIREFOX || "/usr/bin/firefox-esr",
    headless: false,
    userDataDir,
    env: { ...process.env, LIBGL_ALWAYS_SOFTWARE: "1", MOZ_ENABLE_WAYLAND: "0" },
    extraPrefsFirefox: {
      // Software GL is blocklisted for WebGL by default.
      "webgl.force-enabled": true,
      "gfx.blocklist.all": -1,
      "webgl.disable-fail-if-major-performance-caveat": true,
      "network.proxy.type": 0,
    },
  });
  page = await ctx.newPage();
  await page.setViewport({ width: 1400, height: 900 });
  // playwright's signatures, used below.
  const wf = page.waitForFunction.bind(page);
  page.waitForFunction = (fn, arg, opts) => wf(fn, opts || {}, arg);
  page.waitForTimeout = (ms) => new Promise((r) => setTimeout(r, ms));
  page.locator = (sel) => ({ screenshot: async (o) => (await page.$(sel)).screenshot(o) });
} else {
  ctx = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    viewport: { width: 1400, height: 900 },
    args: [
      "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      // WebGL without a GPU: Chromium's software renderer (SwiftShader), which
      // recent versions enable only on request.
      "--enable-unsafe-swiftshader",
    ],
  });
}
console.log(`browser: ${browserName}`);
const errors = [];
const requests = [];
try {
  page = page || ctx.pages()[0] || (await ctx.newPage());
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => { const u = r.url(); if (!u.startsWith("file:") && !u.startsWith("data:") && !u.startsWith("about:")) requests.push(u); });
  await page.goto(pathToFileURL(html).href, { waitUntil: "load", timeout: 60000 });
  await page.waitForFunction(() => window.__tbus && window.__tbus.ready, null, { timeout: 30000 });
  const [tti, script] = await page.evaluate(() => [window.__tbus.readyAt, window.__tbus.scriptMs]);
  console.log(`browser: time to interactive ${tti.toFixed(0)} ms (navigation start to the 3D view and figures 6–9 drawn and every control live; the other plots build as they scroll into view; the page's script ${script.toFixed(0)} ms of it)`);
  if (browserName === "chromium") check(`time to interactive ≤ ${TTI_MS} ms`, tti <= TTI_MS, `${tti.toFixed(0)} ms`);
  check("no network requests", requests.length === 0, requests.slice(0, 3).join(", "));
  const three = await page.evaluate(() => ({ ok: window.__tbus.three.ok, reason: window.__tbus.three.reason }));
  check("3D view (WebGL) is up", three.ok, three.reason);

  // 2. every plot canvas non-blank
  const ink = await page.evaluate(async (minInk) => {
    const out = [];
    for (const c of window.__tbus.charts) {
      c.box.scrollIntoView();
      const cv = c.canvas; // builds a plot not built yet
      await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
      const d = cv.getContext("2d").getImageData(0, 0, cv.width, cv.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && !(d[i] > 245 && d[i + 1] > 245 && d[i + 2] > 245)) n++;
      if (n < minInk) out.push(`${c.id} (${n} px)`);
    }
    window.scrollTo(0, 0);
    return { blank: out, total: window.__tbus.charts.length };
  }, MIN_INK);
  check(`every plot canvas non-blank (${ink.total} plots)`, ink.total > 0 && ink.blank.length === 0, ink.blank.join(", "));

  // Zooming one plot's time axis zooms every plot's (linked axes).
  await page.evaluate(() => {
    const cs = window.__tbus.charts.filter((c) => c.u.scales.x.distr !== 3);
    cs[cs.length - 1].u.setScale("x", { min: 2, max: 3 });
  });
  // uPlot commits scale changes asynchronously; let them land.
  await page.waitForTimeout(100);
  const linked = await page.evaluate(() => {
    const cs = window.__tbus.charts.filter((c) => c.u.scales.x.distr !== 3);
    const off = cs.filter((c) => Math.abs(c.u.scales.x.min - 2) > 1e-9 || Math.abs(c.u.scales.x.max - 3) > 1e-9);
    cs[0].u.setScale("x", { min: cs[0].u.data[0][0], max: cs[0].u.data[0][cs[0].u.data[0].length - 1] });
    return off.map((c) => c.id);
  });
  check("zooming one plot's time axis zooms all of them", linked.length === 0, linked.slice(0, 5).join(", "));

  // 4. embedded data equal the CSV values. Both sides are shortest round-trip
  // decimals of the same f64 (Rust's `{}` in the CSV, serde_json's in the page),
  // so the parsed numbers are identical: exact comparison is the property.
  const data = await page.evaluate(() => window.__tbus.data);
  const csv = {};
  // Time plots carry CSV samples; the PSD plots are derived (tbus psd writes them).
  const timeCharts = data.charts.filter((c) => c.group !== "psd" && c.group !== "frf");
  for (const c of timeCharts) for (const s of c.series) if (!csv[s.file]) csv[s.file] = readCsv(s.file);
  let compared = 0;
  const bad = [];
  for (const c of timeCharts) {
    const t = csv[c.file].t;
    for (let j = 0; j < c.idx.length; j++) {
      compared++;
      if (c.x[j] !== t[c.idx[j]]) { bad.push(`${c.id} t[${c.idx[j]}] ${c.x[j]} vs ${t[c.idx[j]]}`); break; }
    }
    c.series.forEach((s, k) => {
      const col = csv[s.file][s.column];
      if (!col) { bad.push(`${c.id}: no column ${s.column} in ${s.file}`); return; }
      for (let j = 0; j < c.idx.length; j++) {
        compared++;
        const v = c.y[k][j], w = col[c.idx[j]];
        if (!(v === w || (Number.isNaN(v) && Number.isNaN(w)))) { bad.push(`${c.id} ${s.column}[${c.idx[j]}] ${v} vs ${w}`); break; }
      }
    });
  }
  check(`embedded data equal the CSV values (${compared} kept samples)`, compared > 0 && bad.length === 0, bad.slice(0, 3).join("; "));

  // 3. the time slider moves the model
  if (three.ok) {
    const non = csv["nonlinear.csv"] || readCsv("nonlinear.csv");
    const dt = non.t[1] - non.t[0];
    // At rest, and where the body is highest above or below equilibrium (from the CSV).
    let kMax = 0;
    non.z.forEach((v, k) => { if (Math.abs(v) > Math.abs(non.z[kMax])) kMax = k; });
    let tB = non.t[kMax];
    if (fs.existsSync(path.join(runDir, "poses.csv"))) {
      // Where the driver seat is highest above or below rest.
      const ps = readCsv("poses.csv"), sz = ps.body_driver_seat_z;
      if (sz) {
        let f = 0;
        sz.forEach((v, k) => { if (Math.abs(v - sz[0]) > Math.abs(sz[f] - sz[0])) f = k; });
        tB = ps.t[f];
      }
    }
    const tA = 0.0;
    // Moves the time slider (as a user drags it) to the frame nearest t.
    const grab = async (t) => page.evaluate((t) => {
      const mt = window.__tbus.data.motion.t;
      let f = 0;
      mt.forEach((x, k) => { if (Math.abs(x - t) < Math.abs(mt[f] - t)) f = k; });
      const slider = document.getElementById("tslider");
      slider.value = String(f);
      slider.dispatchEvent(new Event("input", { bubbles: true }));
      const src = document.getElementById("canvas3d");
      const c = document.createElement("canvas");
      c.width = src.width; c.height = src.height;
      const g = c.getContext("2d");
      g.drawImage(src, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let sx = 0, sy = 0, n = 0;
      for (let y = 0; y < c.height; y++) for (let x = 0; x < c.width; x++) {
        const i = 4 * (y * c.width + x);
        if (d[i] > 200 && d[i + 1] < 90 && d[i + 2] > 200) { sx += x + 0.5; sy += y + 0.5; n++; }
      }
      (window.__tbus.snaps = window.__tbus.snaps || []).push(d);
      return { t: window.__tbus.frameTime(), f, probe: n ? [sx / n, sy / n, n] : null,
        scale: Number(document.getElementById("exaggerate").value) };
    }, t);
    const a = await grab(tA), b = await grab(tB);
    // Pixels whose colour changed between the two renders.
    const diff = await page.evaluate(() => {
      const [p, q] = window.__tbus.snaps.slice(-2);
      let n = 0;
      for (let i = 0; i < p.length; i += 4) if (Math.abs(p[i] - q[i]) + Math.abs(p[i + 1] - q[i + 1]) + Math.abs(p[i + 2] - q[i + 2]) > 30) n++;
      return n;
    });
    if (shotDir) {
      fs.mkdirSync(shotDir, { recursive: true });
      await page.evaluate((t) => window.__tbus.setTime(t), tB);
      await page.locator("#canvas3d").screenshot({ path: path.join(shotDir, "model-3d.png") });
      await page.screenshot({ path: path.join(shotDir, "page.png") });
    }
    check(`3D renders at t = ${a.t.toFixed(3)} s and ${b.t.toFixed(3)} s differ`, diff > 500, `${diff} px differ`);
    const probeBody = await page.evaluate(() => window.__tbus.three.probeBody);
    check("the 3D view moves every body by its pose (poses.csv)", !!probeBody, probeBody ? "" : "no poses in the page");
    if (probeBody) {
      // The probe sits on the body frame's origin. Expected: its pose in
      // poses.csv (row f = frame f; row 0 is the rest state the run starts
      // from), displacement exaggerated k times, projected here with the
      // camera's view and projection matrices (column-major 4×4).
      const poses = readCsv("poses.csv");
      const cam = await page.evaluate(() => window.__tbus.three.cameraMatrices());
      const mul = (m, v) => [0, 1, 2, 3].map((i) => m[i] * v[0] + m[4 + i] * v[1] + m[8 + i] * v[2] + m[12 + i] * v[3]);
      const project = (w) => {
        const c = mul(cam.proj, mul(cam.view, [w[0], w[1], w[2], 1]));
        return [(c[0] / c[3] + 1) / 2 * cam.width, (1 - c[1] / c[3]) / 2 * cam.height];
      };
      for (const s of [a, b]) {
        const o = ["x", "y", "z"].map((c) => poses[`body_${probeBody}_${c}`]);
        const rowT = poses.t[s.f];
        const w = o.map((col) => col[0] + s.scale * (col[s.f] - col[0]));
        const want = project(w);
        const got = s.probe;
        const err = got ? Math.hypot(got[0] - want[0], got[1] - want[1]) : Infinity;
        check(`${probeBody} on screen at t = ${s.t.toFixed(3)} s where poses.csv puts it (row t = ${rowT}, z moved ${((o[2][s.f] - o[2][0]) * 1e3).toFixed(2)} mm)`,
          err <= PIXEL_TOL && rowT === s.t, got ? `rendered (${got[0].toFixed(1)}, ${got[1].toFixed(1)}), expected (${want[0].toFixed(1)}, ${want[1].toFixed(1)}), ${err.toFixed(2)} px` : "probe not found");
      }
    }
    // Tyres off the road turn red: at a frame where nonlinear_ride.csv says a
    // tyre is in the air, red pixels appear; at rest there are none.
    const ride = readCsv("nonlinear_ride.csv");
    const contactCols = Object.keys(ride).filter((n) => n.endsWith("_contact"));
    const mt = data.motion.t;
    let offT = null, offTyre = null;
    for (const t of mt) {
      const row = Math.round(t / dt);
      const c = contactCols.find((n) => ride[n][row] < 0.5);
      if (c) { offT = t; offTyre = c; break; }
    }
    const red = async (t) => page.evaluate((t) => {
      window.__tbus.setTime(t);
      const src = document.getElementById("canvas3d");
      const c = document.createElement("canvas");
      c.width = src.width; c.height = src.height;
      const g = c.getContext("2d");
      g.drawImage(src, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] > 150 && d[i + 1] < 70 && d[i + 2] < 70) n++;
      return n;
    }, t);
    if (offT === null) {
      check("tyres off the road are red", true, "no tyre leaves the road in this run");
    } else {
      const [r0, r1] = [await red(0), await red(offT)];
      check(`a tyre off the road is red (${offTyre.replace("_contact", "")} at t = ${offT.toFixed(3)} s)`,
        r0 === 0 && r1 > 50, `${r0} red px at rest, ${r1} then`);
    }
    // 5. a mode row animates the model
    const snap = () => page.evaluate(() => {
      const src = document.getElementById("canvas3d");
      const c = document.createElement("canvas");
      c.width = src.width; c.height = src.height;
      const g = c.getContext("2d");
      g.drawImage(src, 0, 0);
      (window.__tbus.snaps = window.__tbus.snaps || []).push(g.getImageData(0, 0, c.width, c.height).data);
    });
    const hasRows = await page.evaluate(() => {
      const row = document.querySelector("#modes tr.row");
      if (row) row.click();
      return !!row;
    });
    await page.waitForTimeout(200);
    await snap();
    await page.waitForTimeout(500);
    await snap();
    const moving = await page.evaluate((hasRows) => {
      if (!hasRows) return { ok: false, why: "no mode rows" };
      const [p, q] = window.__tbus.snaps.slice(-2);
      let n = 0;
      for (let i = 0; i < p.length; i += 4) if (Math.abs(p[i] - q[i]) + Math.abs(p[i + 1] - q[i + 1]) + Math.abs(p[i + 2] - q[i + 2]) > 30) n++;
      const running = window.__tbus.three.modeRunning();
      document.querySelector("#modes tr.row").click();
      return { ok: running && n > 200, why: `${n} px changed, running ${running}` };
    }, hasRows);
    check("a click on a mode row animates the model", moving.ok, moving.why);
  }
  // 1. console errors, over everything above
  check("no console errors", errors.length === 0, errors.slice(0, 3).join(" | "));
} finally {
  await ctx.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) {
  console.log(`browser: ${failures.length} check(s) failed`);
  process.exit(1);
}
console.log("browser: all checks passed");
