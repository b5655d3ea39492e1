// The browser build in a real headless Chromium (WebGL2 through SwiftShader): it loads from a
// local server, reports its first frame, draws the tube and the robot (checked on the pixels of
// a screenshot), switches task on a key press, restores a shared link, and shows a readable
// message for a bad one, opens the arm from `#scenario=arm` (status and pixels), and trains irl-pi in its frames (the page drawing on, then replaying
// the episodes). Then, once on WebGL2 and once on WebGPU (SwiftShader's Vulkan), the
// page a teacher sends: `#lesson=2` opens lesson 2, a bad link's "Open the default" button
// works, at 800×900 no plot title is wider than its cell (the app's layout readout), and at
// 800×900 and 1920×1080 every plot is at least 160 px high and no overlay box covers another
// (the rectangles the app drew, read from its status line). The
// page's core (`run_headless`, built with WebAssembly SIMD) gives every controller's default
// `paper` run the native trace digest (tests/golden/digests.tsv and the native binary's), and
// its speed is printed against the native binary's, timed in the same minute; a browser without
// WebAssembly SIMD gets a readable message.
// Usage: node tests/web/browser.mjs [dist-dir] [screenshot.png]
// (the native binary: $SAFE_LIRL_BIN, default target/release/safe-lirl)
import { chromium } from "playwright-core";
import { PNG } from "pngjs";
import { spawn, spawnSync } from "node:child_process";
import { mkdtempSync, readFileSync, writeFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import net from "node:net";

const dist = resolve(process.argv[2] ?? "dist");
const shotPath = process.argv[3] ?? "tests/output/browser.png";
const TIMEOUT = 180_000; // SwiftShader on 2 cores is slow to compile shaders.
const root = resolve(dirname(fileURLToPath(import.meta.url)), "../..");
const nativeBin = process.env.SAFE_LIRL_BIN ?? join(root, "target/release/safe-lirl");
/// Every controller a run can name (as tests/digests.rs).
const CONTROLLERS = ["proposed", "lit", "no-barrier", "no-ll", "no-svd", "nominal", "irl-pi"];

function freePort() {
  return new Promise((ok, err) => {
    const s = net.createServer();
    s.listen(0, "127.0.0.1", () => {
      const p = s.address().port;
      s.close(() => ok(p));
    });
    s.on("error", err);
  });
}

async function waitForServer(port) {
  for (let i = 0; i < 100; i++) {
    try {
      const r = await fetch(`http://127.0.0.1:${port}/index.html`);
      if (r.ok) return;
    } catch {}
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error("the local server did not start");
}

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}

async function status(page) {
  const text = await page.locator("#status").textContent();
  return text ? JSON.parse(text) : null;
}

async function waitStatus(page, pred, what) {
  const t0 = Date.now();
  while (Date.now() - t0 < TIMEOUT) {
    const s = await status(page).catch(() => null);
    if (s && pred(s)) return s;
    await page.waitForTimeout(200);
  }
  throw new Error(`timed out waiting for: ${what}; last status ${JSON.stringify(await status(page))}`);
}

/// Open `url` and wait for the app's first-frame console line.
async function open(context, url, beforeGoto = () => {}) {
  const page = await context.newPage();
  beforeGoto(page);
  const lines = [];
  page.on("console", (m) => lines.push(m.text()));
  page.on("pageerror", (e) => lines.push(`pageerror: ${e}`));
  const first = page.waitForEvent("console", {
    predicate: (m) => m.text().startsWith("safe-lirl: first frame"),
    timeout: TIMEOUT,
  });
  await page.goto(url);
  try {
    await first;
  } catch (e) {
    console.log(lines.join("\n"));
    throw e;
  }
  return { page, lines };
}

function colourStats(png) {
  const { width, height, data } = png;
  let tube = 0, robot = 0, amber = 0;
  const distinct = new Set();
  for (let i = 0; i < width * height * 4; i += 4) {
    const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
    // The tube's edge lines, rgb(200, 204, 214) (the scene's neutral tube; the margin colour
    // is on the step-1 disk only).
    if (Math.abs(r - 200) < 8 && Math.abs(g - 204) < 8 && Math.abs(b - 214) < 8 && b > r + 8) tube++;
    // The robot's body, rgb(40, 90, 200), bare or under the constraint disk's tint: blue above
    // red and green, green not below red, some red and not much green (the plots' blue
    // rgb(0, 114, 178), the arrows' cyan, the ghost's purple and the light blue of a selected
    // button are not counted).
    if (r >= 30 && g < 140 && b > r + 30 && b > g + 30 && g + 8 >= r && b >= 140) robot++;
    // The amber of a margin ‖ζ1‖/κ1 between 0.35 and 0.7 (the constraint disk, its inset and
    // its gauge at the default start, ρ = 0.6).
    if (r - b > 40 && g - b > 25) amber++;
    distinct.add((r << 16) | (g << 8) | b);
  }
  return { tube, robot, amber, distinct: distinct.size, pixels: width * height };
}

/// The app canvas's size (CSS pixels, the app's points at a device pixel ratio of 1).
async function canvasSize(page) {
  const b = await page.locator("#safe-lirl").boundingBox();
  return [b.width, b.height];
}

/// Two [x0, y0, x1, y1] rectangles overlap or touch (egui's `Rect::intersects`).
const meets = (a, b) => a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3];

/// The layout rule in a page's status: every plot shown has a data area at least 160 points
/// high, the scene keeps half the app's canvas (`[vw, vh]`, the page less its header), every overlay box over the scene (the info box,
/// the insets, the magnifier, the scale bar, the legends; the magnifier among them) is inside the
/// scene, none over another (the magnifier among them where `magnifier`), and no text of the
/// last frame is drawn over other text.
function layoutChecks(s, [vw, vh], what, magnifier = true) {
  const low = s.plot_frames.filter((f) => f[3] - f[1] < 160);
  check(s.plot_frames.length > 0 && low.length === 0,
    `${what} every plot's data area is at least 160 px high (${JSON.stringify(s.plot_frames)})`);
  const [x0, y0, x1, y1] = s.scene_rect;
  check(x1 - x0 >= 0.5 * vw && y1 - y0 >= 0.5 * vh,
    `${what} the scene keeps half the canvas (${(x1 - x0).toFixed(0)}×${(y1 - y0).toFixed(0)} of ${vw.toFixed(0)}×${vh.toFixed(0)})`);
  const boxes = s.overlay_boxes;
  const outside = boxes.filter(([, r]) => r[0] < x0 || r[1] < y0 || r[2] > x1 || r[3] > y1);
  const over = [];
  boxes.forEach(([a, ra], i) => boxes.slice(i + 1).forEach(([b, rb]) => { if (meets(ra, rb)) over.push(`${a} × ${b}`); }));
  check(boxes.length >= 4 && (!magnifier || boxes.some(([n]) => n === "magnifier")) && outside.length === 0 && over.length === 0,
    `${what} the overlay's ${boxes.length} boxes are inside the scene and none covers another ` +
    `(${boxes.map(([n]) => n).join(", ")}; outside: ${outside.map(([n]) => n).join(", ") || "none"}; ` +
    `overlapping: ${over.join(", ") || "none"})`);
  check(Array.isArray(s.text_overlaps) && s.text_overlaps.length === 0,
    `${what} no text drawn over other text (tick labels, titles, the overlay's and the arrows' words): ` +
    `${JSON.stringify(s.text_overlaps)}`);
}

/// The checks of the page a teacher sends, on one graphics API: the first frame reports `api`,
/// `#lesson=2` opens lesson 2, a bad link's "Open the default" button opens the default, and
/// at 800×900 every plot title fits its cell. No request of the page fails (no 404s).
async function teacherChecks(context, base, api) {
  const failed = [];
  const listen = (page) => {
    page.on("response", (r) => { if (r.status() >= 400) failed.push(`${r.status()} ${r.url()}`); });
    page.on("requestfailed", (r) => failed.push(`failed ${r.url()}`));
  };
  const { page, lines } = await open(context, `${base}#lesson=2`, listen);
  const first = lines.find((l) => l.startsWith("safe-lirl: first frame"));
  check(first === `safe-lirl: first frame on ${api}`, `${api}: ${first}`);
  let s = await waitStatus(page, (s) => s.frame >= 2, `${api}: frames of #lesson=2`);
  check(s.lesson === 2 && s.lesson_title === "Without the barrier" && s.controller === "proposed",
    `${api}: #lesson=2 opens lesson 2 (${s.lesson}: ${s.lesson_title}, ghost run)`);
  const hash = await page.evaluate(() => location.hash);
  check(hash === "#lesson=2", `${api}: the address keeps the lesson (${hash})`);
  await page.close();

  // A lesson's first screen, before Play: the robot and its constraint are drawn from the
  // initial state (lesson 1 has no ghost over the robot; lesson 5 has one).
  for (const n of [1, 5]) {
    const { page: lp } = await open(context, `${base}#lesson=${n}`, listen);
    const ls = await waitStatus(lp, (s) => s.frame >= 3 && s.lesson === n, `${api}: frames of #lesson=${n}`);
    const st = colourStats(PNG.sync.read(await lp.locator("#safe-lirl").screenshot()));
    check(ls.t === 0 && !ls.playing && st.amber > 1000 && (n !== 1 || st.robot > 10),
      `${api}: #lesson=${n} before Play shows the robot and its constraint (t = ${ls.t}, ` +
      `${st.robot} robot-blue, ${st.amber} margin-amber pixels)`);
    await lp.close();
  }

  // The lessons where learning changes behaviour open from their links too (their training
  // waits for the Lesson panel's Train; lesson 9 starts on the LQR).
  for (const [n, title, controller] of [
    [7, "Learning replaces hand-tuning", "gain-search"],
    [8, "Forgetting you can see", "irl-pi"],
    [9, "What optimal means", "irl-pi"],
  ]) {
    const { page: lp } = await open(context, `${base}#lesson=${n}`, listen);
    const ls = await waitStatus(lp, (s) => s.frame >= 2 && s.lesson === n, `${api}: frames of #lesson=${n}`);
    check(ls.lesson_title === title && ls.controller === controller && ls.t === 0,
      `${api}: #lesson=${n} opens lesson ${n} (${ls.lesson_title}, ${ls.controller})`);
    await lp.close();
  }

  const bad = await context.newPage();
  listen(bad);
  await bad.goto(`${base}#lesson=11`);
  await bad.waitForFunction(() => document.getElementById("message-text").textContent.length > 0, null, { timeout: TIMEOUT });
  const msg = await bad.locator("#message-text").textContent();
  check(msg.includes("lesson") && msg.includes("11"), `${api}: bad link explained: ${msg}`);
  const button = bad.locator("#open-default");
  check(await button.isVisible(), `${api}: the bad link offers "Open the default"`);
  const first2 = bad.waitForEvent("console", {
    predicate: (m) => m.text().startsWith("safe-lirl: first frame"),
    timeout: TIMEOUT,
  });
  await button.click();
  await first2;
  s = await waitStatus(bad, (s) => s.frame >= 2, `${api}: frames of the default`);
  const after = await bad.evaluate(() => location.hash);
  check(s.lesson === null && s.task === 0 && await bad.locator("#message").isHidden(),
    `${api}: "Open the default" opens the default scenario (hash ${after || "none"})`);
  await bad.close();

  const narrow = await context.newPage();
  listen(narrow);
  await narrow.setViewportSize({ width: 800, height: 900 });
  const first3 = narrow.waitForEvent("console", {
    predicate: (m) => m.text().startsWith("safe-lirl: first frame"),
    timeout: TIMEOUT,
  });
  // The tube κ1 shrinks five times faster than the paper's, so that within seconds it is
  // thinner than the robot and the scene shows its magnifier, the box the insets once hid.
  await narrow.goto(`${base}#constraints.tube1.rate=0.5`);
  await first3;
  const magnified = (s) => s.overlay_boxes.some(([n]) => n === "magnifier");
  s = await waitStatus(narrow, (s) => s.frame >= 3 && magnified(s) && s.plot_layout.length > 0,
    `${api}: plots and the magnifier at 800×900`);
  check(!s.diverged, `${api}: the faster-shrinking tube's run is going (t = ${s.t}, not diverged)`);
  const wraps = s.plot_layout.filter(([cell, title]) => title > cell);
  check(wraps.length === 0, `${api}: at 800×900 no plot title wider than its cell (${JSON.stringify(s.plot_layout)})`);
  layoutChecks(s, await canvasSize(narrow), `${api}: at 800×900`);
  await narrow.setViewportSize({ width: 1920, height: 1080 });
  s = await waitStatus(narrow, (s) => s.scene_rect && s.scene_rect[2] > 1000 && s.overlay_boxes.length > 0,
    `${api}: the layout at 1920×1080`);
  s = await waitStatus(narrow, (s2) => s2.frame >= s.frame + 2, `${api}: frames at 1920×1080`);
  layoutChecks(s, await canvasSize(narrow), `${api}: at 1920×1080`);
  await narrow.close();
  check(failed.length === 0, `${api}: no failed requests (${failed.join(", ") || "none"})`);
}

/// The pinned native trace digests of `scenario`'s default runs, by controller
/// (tests/golden/digests.tsv: kind, scenario, controller, SHA-256).
function goldenTraces(scenario) {
  const out = new Map();
  for (const line of readFileSync(join(root, "tests/golden/digests.tsv"), "utf8").split("\n")) {
    const [kind, sc, controller, sha] = line.split("\t");
    if (kind === "trace" && sc === scenario) out.set(controller, sha);
  }
  return out;
}

/// One native `run --quiet --out DIR` of `paper` × `controller`: its summary's trace digest,
/// the core's wall time (`wall_time_s`, as the page's hook times it) and the whole process's.
function nativeRun(controller) {
  const dir = mkdtempSync(join(tmpdir(), "safe-lirl-native-"));
  try {
    const t0 = process.hrtime.bigint();
    const r = spawnSync(nativeBin, ["run", "--quiet", "--scenario", "paper", "--controller", controller, "--out", dir]);
    const process_s = Number(process.hrtime.bigint() - t0) / 1e9;
    if (r.status !== 0) throw new Error(`${nativeBin} run exited ${r.status}: ${r.stderr}`);
    const sum = JSON.parse(readFileSync(join(dir, "summary.json"), "utf8"));
    return { digest: sum.trace_digest, sim_s: sum.sim_time_s, wall_s: sum.wall_time_s, process_s };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/// One run of the page's core (`run_headless` of the loaded module) on `scenario` × `controller`.
async function browserRun(page, scenario, controller) {
  const json = await page.evaluate(async ([s, c]) => (await import("./safe_lirl.js")).run_headless(s, c),
    [scenario, controller]);
  return JSON.parse(json);
}

const port = await freePort();
const server = spawn("python3", ["-m", "http.server", "--bind", "127.0.0.1", "--directory", dist, String(port)], {
  stdio: "ignore",
});
const profile = mkdtempSync(join(tmpdir(), "safe-lirl-chromium-"));
let context;
try {
  await waitForServer(port);
  context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    viewport: { width: 1280, height: 720 },
    args: [
      "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic",
      "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    ],
  });
  const base = `http://127.0.0.1:${port}/`;

  // 1. First frame, pixels, status.
  const t0 = Date.now();
  const { page } = await open(context, base);
  const loadMs = Date.now() - t0;
  // Past t = 2 s the default run's margin is green (‖ζ1‖/κ1 < 0.35), the colour counted below.
  let s = await waitStatus(page, (s) => s.frame >= 5 && s.t > 2, "a few frames and 2 simulated s");
  check(s.backend === "WebGL2", `backend shown: ${s.backend} (${s.adapter})`);
  const shot = await page.locator("#safe-lirl").screenshot();
  writeFileSync(shotPath, shot);
  const png = PNG.sync.read(shot);
  const st = colourStats(png);
  // (987 on WebGL2 at 1280×720 with the scene in its true colours; the 1500 this asked for
  // before was counted on the darker scene of an sRGB texture shown as if encoded.)
  check(st.tube > 500, `tube present (${st.tube} tube-edge pixels)`);
  check(st.robot > 40, `robot present (${st.robot} robot-blue pixels)`);
  check(st.distinct > 200, `canvas not blank (${st.distinct} distinct colours)`);
  check(s.task === 0, `starts in task 1 (task index ${s.task})`);
  check(Array.isArray(s.text_overlaps) && s.text_overlaps.length === 0,
    `the default page draws no text over other text: ${JSON.stringify(s.text_overlaps)}`);
  // (The default run's tube is wider than the robot this early: no magnifier yet.)
  layoutChecks(s, await canvasSize(page), "at 1280×720", false);

  // 2. A key press switches the task (focus the scene, press 2).
  const box = await page.locator("#safe-lirl").boundingBox();
  await page.mouse.click(box.x + box.width * 0.62, box.y + box.height * 0.25);
  await page.keyboard.press("2");
  s = await waitStatus(page, (s) => s.task === 1, "task 2 after pressing 2");
  check(s.task === 1 && s.task_name === "weave", `key 2 switched to task 2 (${s.task_name})`);

  console.log(`browser: first frame after ${loadMs} ms`);

  // 2b. Training in the page (no threads in wasm): the Learning panel's Train, stepped within
  // the frames (`start_training`, the page's hook for it), completes while the page keeps
  // drawing frames, each frame's share of it bounded; then the scene replays its episodes.
  await page.evaluate(async () => (await import("./safe_lirl.js")).start_training("irl-pi", 2));
  const during = [];
  // The replay starts with the training and may be over when the training is (each episode
  // is half a second): every label seen from the start counts.
  const replays = new Set();
  s = await waitStatus(page, (s) => {
    if (s.training !== null) during.push(s);
    if (s.replay !== null) replays.add(s.replay);
    return s.training === null && (during.length > 0 || s.trained_iterations !== null);
  }, "irl-pi training in the page");
  const frames = during.length ? during[during.length - 1].frame - during[0].frame : 0;
  const longest = Math.max(...during.map((d) => d.training_longest_frame_ms ?? 0));
  check(s.trained_iterations === 2 && during.length >= 2 && frames >= 3 &&
    during.some((d) => d.training > 0 && d.training < 1),
    `Train completes in the browser (${s.trained_iterations} iterations; ${frames} frames drawn ` +
    `while it trained, progress ${during.map((d) => d.training.toFixed(2)).join(" ")}; ` +
    `longest frame share ${longest.toFixed(1)} ms; ${s.notice})`);
  const end = s.frame;
  s = await waitStatus(page, (s) => {
    if (s.replay !== null) replays.add(s.replay);
    return replays.size > 0 || s.frame > end + 50 || !s.playing;
  }, "the replay of the training episodes");
  const seen = [...replays];
  check(seen.length > 0 && seen.every((r) => r.startsWith("replay: training episode")),
    `the scene replays the training episodes (${seen.length} labels seen: ${seen.slice(0, 3).join("; ")}` +
    `${seen.length > 3 ? "; …" : ""}; then: ${s.notice})`);

  // The page's core against the native one: every controller's default `paper` run has the
  // pinned native trace digest; then its speed, interleaved with the native binary's (same
  // machine, same minute; the fastest of 3 each, the core alone on both sides).
  const golden = goldenTraces("paper");
  for (const c of CONTROLLERS) {
    const r = await browserRun(page, "paper", c);
    check(golden.has(c) && r.trace_digest === golden.get(c),
      `browser trace digest of paper × ${c} (seed ${r.seed}, ${r.sim_s} s) equals native: ${r.trace_digest}` +
      (r.trace_digest === golden.get(c) ? "" : ` (tests/golden/digests.tsv: ${golden.get(c)})`));
  }
  const web = [], native = [];
  for (let i = 0; i < 3; i++) {
    native.push(nativeRun("proposed"));
    web.push(await browserRun(page, "paper", "proposed"));
  }
  check(native.every((n) => n.digest === web[0].trace_digest),
    `browser trace digest of paper × proposed equals the native binary's (${native[0].digest})`);
  const rtf = (runs) => Math.max(...runs.map((r) => r.sim_s / r.wall_s));
  const rw = rtf(web), rn = rtf(native);
  const rp = Math.max(...native.map((r) => r.sim_s / r.process_s));
  // Timings wander on a shared machine; only a collapse (a scalar or debug build) fails.
  check(rw / rn > 0.3,
    `browser core: ${rw.toFixed(1)} simulated s per wall s (native ${rn.toFixed(1)} on this machine, ` +
    `ratio ${(rw / rn).toFixed(2)}; native whole process ${rp.toFixed(1)}; paper × proposed, fastest of 3)`);
  await page.close();

  // 3. A shared link restores seed and λ1 (and keeps them in the address bar).
  const link = `${base}#scenario=paper&seed=7&step1.lambda=0.3`;
  const p2 = (await open(context, link)).page;
  s = await waitStatus(p2, (s) => s.frame >= 2, "frames of the shared link");
  check(s.seed === 7, `link seed restored (${s.seed})`);
  check(s.lambda1 === 0.3 && s.running_lambda1 === 0.3, `link λ1 restored (${s.lambda1}, running ${s.running_lambda1})`);
  const hash = await p2.evaluate(() => location.hash);
  check(hash.includes("seed=7") && hash.includes("step1.lambda=0.3"), `address bar keeps the link (${hash})`);
  await p2.close();

  // 3b. `#scenario=arm` opens the two-link arm: the page runs it (its status line) and draws
  // it (the links' outline and the tip's colour on the canvas).
  const pa = (await open(context, `${base}#scenario=arm`)).page;
  s = await waitStatus(pa, (s) => s.frame >= 3, "frames of #scenario=arm");
  const armPng = await pa.locator("#safe-lirl").screenshot();
  writeFileSync(join(dirname(shotPath), "browser-arm.png"), armPng);
  const armShot = colourStats(PNG.sync.read(armPng));
  check(s.scenario === "arm" && s.task_name === "circle" && !s.diverged,
    `#scenario=arm runs the arm (scenario ${s.scenario}, task ${s.task_name}, t = ${s.t})`);
  // Inside the scene's rectangle (the plots below have blue lines too): the links, blue over
  // the light ground (blue well above red and green), and the tip's yellow-orange disc. The
  // exact colours are not the native ones on SwiftShader, so these are classes, not values.
  const armImage = PNG.sync.read(armPng);
  const [ax0, ay0, ax1, ay1] = s.scene_rect.map(Math.round);
  let links = 0, tips = 0;
  for (let y = Math.max(ay0, 0); y < Math.min(ay1, armImage.height); y++) {
    for (let x = Math.max(ax0, 0); x < Math.min(ax1, armImage.width); x++) {
      const i = (y * armImage.width + x) * 4;
      const [r, g, b] = [armImage.data[i], armImage.data[i + 1], armImage.data[i + 2]];
      if (b > 120 && b > r + 60 && b > g + 40) links++;
      if (r > 200 && g > 120 && g < 215 && b < 90) tips++;
    }
  }
  check(links > 200 && tips > 20 && armShot.distinct > 200,
    `#scenario=arm draws the arm (${links} link-blue and ${tips} tip pixels in the scene, ` +
    `${armShot.distinct} distinct colours)`);
  await pa.close();

  // 4. A bad link is a readable message, not a blank page.
  const p3 = await context.newPage();
  await p3.goto(`${base}#step1.lambda=-1`);
  await p3.waitForFunction(() => document.getElementById("message-text").textContent.length > 0, null, { timeout: TIMEOUT });
  const msg = await p3.locator("#message-text").textContent();
  check(msg.includes("step1.lambda") && msg.includes("-1"), `bad link explained: ${msg}`);
  await p3.close();

  // A browser without WebAssembly SIMD (the probe made to fail) gets a readable message and
  // never fetches the module.
  const p5 = await context.newPage();
  const fetched = [];
  p5.on("request", (r) => { if (/safe_lirl/.test(r.url())) fetched.push(r.url()); });
  await p5.addInitScript(() => { WebAssembly.validate = () => false; });
  await p5.goto(base);
  await p5.waitForFunction(() => document.getElementById("message-text").textContent.length > 0, null, { timeout: TIMEOUT });
  const noSimd = await p5.locator("#message-text").textContent();
  check(/SIMD/.test(noSimd) && fetched.length === 0 && await p5.locator("#loading").isHidden(),
    `no WebAssembly SIMD explained (module not fetched: ${fetched.length === 0}): ${noSimd}`);
  await p5.close();
  await teacherChecks(context, base, "WebGL2");
  await context.close();
  context = undefined;

  // 6. The same page checks on WebGPU (SwiftShader's Vulkan, without --disable-gpu).
  const gpuProfile = mkdtempSync(join(tmpdir(), "safe-lirl-chromium-webgpu-"));
  const webgpu = await chromium.launchPersistentContext(gpuProfile, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    viewport: { width: 1280, height: 720 },
    args: [
      "--headless", "--no-sandbox", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic",
      "--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader",
      "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    ],
  });
  try {
    await teacherChecks(webgpu, base, "WebGPU");
  } finally {
    await webgpu.close();
    rmSync(gpuProfile, { recursive: true, force: true });
  }

  // 5. A browser with neither WebGPU nor WebGL2 gets a readable message.
  const bare = mkdtempSync(join(tmpdir(), "safe-lirl-chromium-bare-"));
  const noGpu = await chromium.launchPersistentContext(bare, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    args: [
      "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic",
      "--disable-3d-apis", "--disable-features=WebGPU",
    ],
  });
  try {
    const p4 = await noGpu.newPage();
    await p4.goto(base);
    await p4.waitForFunction(() => document.getElementById("message-text").textContent.length > 0, null, { timeout: TIMEOUT });
    const text = await p4.locator("#message-text").textContent();
    check(await p4.locator("#open-default").isHidden(), "no 'Open the default' button when the browser cannot draw");
    check(/WebGPU/.test(text) && /WebGL2/.test(text), `no WebGPU or WebGL2 explained: ${text}`);
  } finally {
    await noGpu.close();
    rmSync(bare, { recursive: true, force: true });
  }
} catch (e) {
  console.log(`FAIL ${e.message ?? e}`);
  failures++;
} finally {
  if (context) await context.close();
  server.kill();
  rmSync(profile, { recursive: true, force: true });
}
console.log(`browser: ${failures === 0 ? "passed" : `${failures} failed`}`);
process.exit(failures === 0 ? 0 : 1);
