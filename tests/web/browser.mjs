// The browser build in a real headless Chromium (WebGL2 through SwiftShader): it loads from a
// local server, reports its first frame, draws the constraint disk and the robot (checked on
// the pixels of a screenshot), switches task on a key press, restores a shared link, and shows a readable
// message for a bad one. Usage: node tests/web/browser.mjs [dist-dir] [screenshot.png]
import { chromium } from "playwright-core";
import { PNG } from "pngjs";
import { spawn } from "node:child_process";
import { mkdtempSync, writeFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import net from "node:net";

const dist = resolve(process.argv[2] ?? "dist");
const shotPath = process.argv[3] ?? "tests/output/browser.png";
const TIMEOUT = 180_000; // SwiftShader on 2 cores is slow to compile shaders.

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
async function open(context, url) {
  const page = await context.newPage();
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
  let green = 0, robot = 0;
  const distinct = new Set();
  for (let i = 0; i < width * height * 4; i += 4) {
    const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
    // The constraint disk about the reference point: the margin colour (green while safe, as
    // the run is when the screenshot is taken), counted in the scene's part of the canvas
    // (right of the left panel, above the plots), since the plots and readouts use it too.
    const x = (i / 4) % width, y = Math.floor(i / 4 / width);
    const inScene = x > 0.3 * width && y > 0.06 * height && y < 0.5 * height;
    if (inScene && g > r + 25 && g > b + 25) green++;
    // The robot body, rgb(40, 90, 200).
    if (Math.abs(r - 40) < 24 && Math.abs(g - 90) < 24 && Math.abs(b - 200) < 24) robot++;
    distinct.add((r << 16) | (g << 8) | b);
  }
  return { green, robot, distinct: distinct.size, pixels: width * height };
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
  const st = colourStats(PNG.sync.read(shot));
  check(st.green > 300, `constraint disk present (${st.green} green scene pixels)`);
  check(st.robot > 40, `robot present (${st.robot} robot-blue pixels)`);
  check(st.distinct > 200, `canvas not blank (${st.distinct} distinct colours)`);
  check(s.task === 0, `starts in task 1 (task index ${s.task})`);

  // 2. A key press switches the task (focus the scene, press 2).
  const box = await page.locator("#safe-lirl").boundingBox();
  await page.mouse.click(box.x + box.width * 0.62, box.y + box.height * 0.25);
  await page.keyboard.press("2");
  s = await waitStatus(page, (s) => s.task === 1, "task 2 after pressing 2");
  check(s.task === 1 && s.task_name === "weave", `key 2 switched to task 2 (${s.task_name})`);

  // Browser speed of the core: simulated seconds per wall second on a 5 s run.
  const rate = await page.evaluate(async () => (await import("./safe_lirl.js")).benchmark(5.0));
  console.log(`browser: ${rate.toFixed(1)} simulated s per wall s (first frame after ${loadMs} ms)`);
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

  // 4. A bad link is a readable message, not a blank page.
  const p3 = await context.newPage();
  await p3.goto(`${base}#step1.lambda=-1`);
  await p3.waitForFunction(() => document.getElementById("message").textContent.length > 0, null, { timeout: TIMEOUT });
  const msg = await p3.locator("#message").textContent();
  check(msg.includes("step1.lambda") && msg.includes("-1"), `bad link explained: ${msg}`);
  await context.close();
  context = undefined;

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
    await p4.waitForFunction(() => document.getElementById("message").textContent.length > 0, null, { timeout: TIMEOUT });
    const text = await p4.locator("#message").textContent();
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
