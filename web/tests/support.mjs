// Shared pieces of the study-site browser tests: a fixture stimulus set with real H.264 videos
// (ffmpeg), the `pdm study site` generator, a loopback HTTP server that serves the site with
// Range support and captures submissions, and Debian's Chromium driven by playwright-core.
import { spawn, spawnSync } from "node:child_process";
import { createHash } from "node:crypto";
import fs from "node:fs";
import http from "node:http";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

export const WEB_DIR = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
export const CHROMIUM = process.env.PDM_CHROMIUM || "/usr/bin/chromium";

// Flags that keep Chromium on loopback on a machine with no network (see docs/study-site.md).
const CHROMIUM_ARGS = [
  "--headless",
  "--no-sandbox",
  "--disable-gpu",
  "--disable-quic",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
];

/// The pdm binary: $PDM_BIN (CTest sets it), else a build of the checkout; null when none.
export function find_pdm() {
  if (process.env.PDM_BIN) return fs.existsSync(process.env.PDM_BIN) ? process.env.PDM_BIN : null;
  const candidates = ["release", "site"].map((b) => path.join(WEB_DIR, "..", "build", b, "bin", "pdm"));
  for (const c of candidates) if (fs.existsSync(c)) return c;
  return null;
}

/// What the browser tests need and do not have (null: all there). The suites fail with this
/// message: a missing Chromium, ffmpeg, pdm or npm package is an error, not a skip.
export function tool_missing() {
  for (const pkg of ["playwright-core", "jspsych"])
    if (!fs.existsSync(path.join(WEB_DIR, "node_modules", pkg)))
      return "web/node_modules/" + pkg + " is missing (run `npm ci` in web/)";
  if (!find_pdm()) return "no pdm binary (set PDM_BIN or build the release preset)";
  if (!fs.existsSync(CHROMIUM)) return "no Chromium at " + CHROMIUM;
  if (spawnSync("ffmpeg", ["-version"]).status !== 0) return "no ffmpeg on PATH";
  return null;
}

function run(cmd, args, options = {}) {
  const r = spawnSync(cmd, args, { encoding: "utf8", ...options });
  if (r.status !== 0)
    throw new Error(cmd + " " + args.join(" ") + " failed (" + r.status + "):\n" + r.stdout + r.stderr);
  return r.stdout;
}

const sha256 = (file) => createHash("sha256").update(fs.readFileSync(file)).digest("hex");

// Default parameters give x = 0 exactly, which the manifest reader checks against the formula.
const DEFAULTS = { neighbor_dist: 15, max_neighbors: 10, planning_horizon: 24, radius: 0.8, pref_speed: 1.4 };

/// A stimulus set with two scenarios (pass_through: PT-01..05, corridor: C-01..03, each with its
/// reference) of 1 s H.264 clips shaped like the renderer's: references 160x90 (one view),
/// question videos 320x90 composites (the reference view left, the question view right, in
/// another hue), and a three-slot plan. PT-05 is in no slot (the practice video).
export function make_fixture(dir, extra_slots = []) {
  const set = path.join(dir, "set");
  fs.mkdirSync(path.join(set, "videos"), { recursive: true });
  const scenarios = { pass_through: ["PT", 5], corridor: ["C", 3] };
  const entries = [];
  let hue = 0;
  for (const [scenario, [code, n]] of Object.entries(scenarios)) {
    const ids = [code + "-ref"];
    for (let i = 1; i <= n; ++i) ids.push(code + "-0" + i);
    const ref_hue = (hue += 40);
    for (const id of ids) {
      const file = path.join(set, "videos", id + ".mp4");
      const view = "testsrc=duration=1:size=160x90:rate=25";
      const filter = id.endsWith("-ref")
        ? [view + ",hue=h=" + ref_hue]
        : [view + ",split[a][b];[a]hue=h=" + ref_hue + "[l];[b]hue=h=" + (hue += 40) + "[r];[l][r]hstack"];
      run("ffmpeg", ["-hide_banner", "-loglevel", "error", "-y", "-f", "lavfi", "-i", filter[0],
        "-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart", file]);
      entries.push({
        id, scenario, role: id.endsWith("-ref") ? "reference" : "question",
        scenario_sha256: createHash("sha256").update(scenario).digest("hex"), crowd_seed: 7,
        parameters: DEFAULTS, x: [0, 0, 0, 0, 0],
        video: "videos/" + id + ".mp4", trajectory: "trajectories/" + id + ".csv",
        video_sha256: sha256(file), render: null,
      });
    }
  }
  const manifest = {
    format: "pdmkit-stimulus-manifest", format_version: 1, tool_version: "0.1.0",
    seed: 1, sampler: "uniform", per_scenario: 4, entries,
  };
  fs.writeFileSync(path.join(set, "manifest.json"), JSON.stringify(manifest, null, 2));
  const slots = [
    { slot: 1, scenario: "pass_through", videos: ["PT-03", "PT-01", "PT-04"] },
    { slot: 2, scenario: "corridor", videos: ["C-02", "C-03", "C-01"] },
    { slot: 3, scenario: "pass_through", videos: ["PT-02", "PT-04", "PT-01"] },
    ...extra_slots,
  ];
  const plan = path.join(dir, "plan.csv");
  fs.writeFileSync(plan, "slot,scenario,videos\n" +
    slots.map((s) => s.slot + "," + s.scenario + "," + s.videos.join(";")).join("\n") + "\n");
  return { set, plan, slots };
}

/// Runs `pdm study site` and returns its stdout.
export function build_site(fixture, out, extra = []) {
  return run(find_pdm(), ["study", "site", fixture.set, "--plan", fixture.plan, "-o", out,
    "--web-dir", WEB_DIR, ...extra]);
}

const TYPES = { ".html": "text/html; charset=utf-8", ".js": "text/javascript", ".css": "text/css",
  ".json": "application/json", ".mp4": "video/mp4", ".csv": "text/csv", ".xml": "application/xml" };

/// Static server on 127.0.0.1 for `mounts` ({"/s1": dir}) with byte-range support, `pages`
/// ({"/hit": () => html}) generated per request, and capture endpoints: POST
/// /mturk/externalSubmit (form fields) and POST /data (JSON).
export async function start_server(mounts, pages = {}) {
  const captured = { mturk: [], data: [], requests: [] };
  const waiters = [];
  const notify = () => waiters.splice(0).forEach((w) => w());
  const server = http.createServer((req, res) => {
    const url = new URL(req.url, "http://127.0.0.1");
    captured.requests.push({ method: req.method, path: url.pathname, range: req.headers.range || null });
    if (req.method === "POST") {
      let body = "";
      req.on("data", (c) => (body += c));
      req.on("end", () => {
        if (url.pathname === "/mturk/externalSubmit") {
          captured.mturk.push({ query: Object.fromEntries(url.searchParams), fields: [...new URLSearchParams(body)] });
          res.writeHead(200, { "Content-Type": "text/html" }).end("<p id='mturk-ok'>submitted</p>");
        } else if (url.pathname === "/data") {
          captured.data.push({ type: req.headers["content-type"], body, at: Date.now() });
          res.writeHead(200, { "Content-Type": "application/json" }).end('{"ok":true}');
        } else {
          res.writeHead(404).end();
        }
        notify();
      });
      return;
    }
    if (pages[url.pathname])
      return void res.writeHead(200, { "Content-Type": TYPES[".html"] }).end(pages[url.pathname]());
    const mount = Object.keys(mounts).find((m) => url.pathname.startsWith(m + "/"));
    if (!mount) return void res.writeHead(404).end();
    const file = path.join(mounts[mount], decodeURIComponent(url.pathname.slice(mount.length)));
    if (!file.startsWith(mounts[mount]) || !fs.existsSync(file) || !fs.statSync(file).isFile())
      return void res.writeHead(404).end();
    const size = fs.statSync(file).size;
    const headers = { "Content-Type": TYPES[path.extname(file)] || "application/octet-stream",
      "Accept-Ranges": "bytes", "Cache-Control": "no-cache" };
    const m = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range || "");
    if (m && (m[1] || m[2])) {
      let start = m[1] ? Number(m[1]) : size - Number(m[2]);
      let end = m[1] && m[2] ? Math.min(Number(m[2]), size - 1) : size - 1;
      if (start < 0) start = 0;
      if (start >= size || start > end) {
        res.writeHead(416, { "Content-Range": "bytes */" + size }).end();
        return;
      }
      res.writeHead(206, { ...headers, "Content-Range": `bytes ${start}-${end}/${size}`, "Content-Length": end - start + 1 });
      if (req.method === "HEAD") return void res.end();
      fs.createReadStream(file, { start, end }).pipe(res);
      return;
    }
    res.writeHead(200, { ...headers, "Content-Length": size });
    if (req.method === "HEAD") return void res.end();
    fs.createReadStream(file).pipe(res);
  });
  await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
  const origin = "http://127.0.0.1:" + server.address().port;
  const wait_for = async (pred, ms = 20000) => {
    const deadline = Date.now() + ms;
    while (!pred()) {
      if (Date.now() > deadline) throw new Error("timed out waiting for a submission");
      await new Promise((r) => { waiters.push(r); setTimeout(r, 200); });
    }
  };
  return { origin, captured, wait_for, close: () => new Promise((r) => server.close(r)) };
}

/// Debian's Chromium. Playwright starts it with a fresh temporary --user-data-dir of its own;
/// each test then opens its own context (separate cookies, storage and cache).
export async function launch_browser(extra_args = []) {
  // Imported here so that a checkout without node_modules fails with tool_missing's message.
  const { chromium } = await import("playwright-core");
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args: [...CHROMIUM_ARGS, ...extra_args] });
}

export const SMALL = { width: 1280, height: 800 };
export const LARGE = { width: 1920, height: 1080 };

export function new_context(browser, viewport = SMALL) {
  return browser.newContext({ acceptDownloads: true, viewport });
}

/// What the rating screen shows, measured in the page: every visible video element with the
/// rectangle its picture really occupies (object-fit: contain letterboxes a picture whose aspect
/// differs from the element's), split into views — a 32:9 picture is the renderer's composite
/// (reference view left, question view right), a 16:9 one a single view named by its file —
/// and the rectangles of the answer controls and the Continue button.
export async function measure_screen(where) {
  return where.evaluate(() => {
    const rect = (el) => {
      const r = el.getBoundingClientRect();
      return { x: r.left, y: r.top, w: r.width, h: r.height };
    };
    const views = [];
    const videos = [];
    for (const v of document.querySelectorAll("video")) {
      const box = rect(v);
      const style = getComputedStyle(v);
      if (box.w < 1 || box.h < 1 || style.visibility === "hidden" || style.display === "none") continue;
      const aspect = v.videoWidth / v.videoHeight;
      const scale = Math.min(box.w / v.videoWidth, box.h / v.videoHeight);
      const pic = { w: v.videoWidth * scale, h: v.videoHeight * scale };
      pic.x = box.x + (box.w - pic.w) / 2;
      pic.y = box.y + (box.h - pic.h) / 2;
      const src = v.dataset.src || v.currentSrc;
      videos.push({ id: v.id, src, box, picture: pic, played: v.played.length > 0, paused: v.paused,
        ended: v.ended, natural: [v.videoWidth, v.videoHeight] });
      if (Math.abs(aspect - 32 / 9) < 0.1) {
        views.push({ role: "reference", x: pic.x, y: pic.y, w: pic.w / 2, h: pic.h, element: v.id });
        views.push({ role: "question", x: pic.x + pic.w / 2, y: pic.y, w: pic.w / 2, h: pic.h, element: v.id });
      } else {
        views.push({ role: /-ref\.mp4$/.test(src) ? "reference" : "question", ...pic, element: v.id });
      }
    }
    const controls = [...document.querySelectorAll('input[type="radio"]')].map(rect);
    const next = document.querySelector("#jspsych-survey-html-form-next, #jspsych-survey-likert-next");
    return {
      viewport: { w: window.innerWidth, h: window.innerHeight },
      scroll: { x: window.scrollX, y: window.scrollY },
      page_height: document.documentElement.scrollHeight,
      videos, views, controls, next: next ? rect(next) : null,
    };
  });
}

/// The rating-screen requirements (issue 17): the reference and the question view each shown
/// exactly once, each at least 45 % of the window wide (the two side by side span at least 90 %
/// of it: as large as the width allows), and the pictures, every answer control and Continue
/// inside the window without scrolling. Returns the list of failures (empty: the screen is right).
export function screen_problems(m) {
  const problems = [];
  const count = (role) => m.views.filter((v) => v.role === role).length;
  for (const role of ["reference", "question"])
    if (count(role) !== 1) problems.push(role + " view shown " + count(role) + " times (expected once)");
  for (const v of m.views) {
    if (v.w < 0.45 * m.viewport.w)
      problems.push(v.role + " view is " + Math.round(v.w) + " px wide in a " + m.viewport.w +
        " px window (expected >= " + Math.round(0.45 * m.viewport.w) + ")");
  }
  const inside = (r) => r.x >= -0.5 && r.y >= -0.5 && r.x + r.w <= m.viewport.w + 0.5 && r.y + r.h <= m.viewport.h + 0.5;
  for (const v of m.views) if (!inside(v)) problems.push(v.role + " view not inside the window: " + JSON.stringify(v));
  const outside = m.controls.filter((r) => !inside(r)).length;
  if (m.controls.length === 0) problems.push("no answer controls");
  if (outside > 0) problems.push(outside + " of " + m.controls.length + " answer controls outside the window");
  if (!m.next) problems.push("no Continue button");
  else if (!inside(m.next)) problems.push("Continue is outside the window: " + JSON.stringify(m.next));
  if (m.scroll.y !== 0) problems.push("the page is scrolled by " + m.scroll.y + " px");
  for (const v of m.videos) if (!v.played) problems.push("video " + v.id + " has not played");
  return problems;
}

export function temp_dir() {
  return fs.mkdtempSync(path.join(os.tmpdir(), "pdm-site-test-"));
}

/// FNV-1a 32-bit of the UTF-8 bytes: the page's slot choice when the URL names no slot.
export function fnv1a32(text) {
  let h = 0x811c9dc5;
  for (const b of Buffer.from(text, "utf8")) {
    h ^= b;
    h = Math.imul(h, 0x01000193) >>> 0;
  }
  return h >>> 0;
}

/// Runs pdm with `args` and returns its stdout (throws with its output when it fails).
export function pdm(args) {
  return run(find_pdm(), args);
}

/// A read-only SQL query on a study database (Python's sqlite3; Debian's python3 is a build
/// dependency): rows as arrays.
export function sql(db, query) {
  const code = "import json,sqlite3,sys\n" +
    "c=sqlite3.connect('file:'+sys.argv[1]+'?mode=ro',uri=True)\n" +
    "print(json.dumps(c.execute(sys.argv[2]).fetchall()))";
  return JSON.parse(run("python3", ["-c", code, db, query]));
}

/// `pdm study labels --db DB -o OUT` parsed: {video: {n, d, means}} (the comment line skipped).
export function read_labels(db, out, extra = []) {
  pdm(["study", "labels", "--db", db, "-o", out, ...extra]);
  const lines = fs.readFileSync(out, "utf8").split("\n").filter((l) => l && !l.startsWith("#"));
  const header = lines[0].split(",");
  const col = (name) => header.indexOf(name);
  const labels = {};
  for (const line of lines.slice(1)) {
    const c = line.split(",");
    labels[c[col("video")]] = { n: Number(c[col("n_raters")]), d: Number(Number(c[col("d")]).toFixed(9)) };
  }
  return labels;
}

/// The labels the paper's formula gives for the answers `answers_for(slot, n)` of one rater per
/// listed slot: d = ((dominant + confident + (6 - submissive) + (6 - withdrawn)) - 4) / 16 of
/// the item means over raters (items in the order submissive, withdrawn, dominant, confident).
export function expected_labels(slots, slot_numbers, answers_for) {
  const per_video = {};
  for (const number of slot_numbers) {
    const slot = slots.find((s) => s.slot === number);
    answers_for(slot.slot, slot.videos.length).forEach((a, i) => {
      (per_video[slot.videos[i]] ||= []).push(a);
    });
  }
  const labels = {};
  for (const [video, rows] of Object.entries(per_video)) {
    const mean = (q) => rows.reduce((s, r) => s + r[q], 0) / rows.length;
    const d = ((mean(2) + mean(3) + 6 - mean(0) + 6 - mean(1)) - 4) / 16;
    labels[video] = { n: rows.length, d: Number(d.toFixed(9)) };
  }
  return labels;
}

/// Starts `pdm study serve` on 127.0.0.1 (any free port) for `site` on database `db` and
/// resolves once it listens: {origin, process, kill(signal) -> Promise of the exit}.
export async function start_study_server(fixture, site, db, extra = []) {
  const port_file = db + ".port";
  fs.rmSync(port_file, { force: true });
  const log = fs.openSync(db + ".log", "a");
  const child = spawn(find_pdm(), ["study", "serve", fixture.set, "--plan", fixture.plan, "--db", db,
    "--site", site, "--port", "0", "--port-file", port_file, "--rate-limit", "0", ...extra],
  { stdio: ["ignore", log, log] });
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve({ code, signal })));
  const deadline = Date.now() + 30000;
  while (!fs.existsSync(port_file) || !fs.readFileSync(port_file, "utf8").trim()) {
    const done = await Promise.race([exited, new Promise((r) => setTimeout(() => r(null), 100))]);
    if (done) throw new Error("pdm study serve exited (" + JSON.stringify(done) + "):\n" + fs.readFileSync(db + ".log", "utf8"));
    if (Date.now() > deadline) throw new Error("pdm study serve did not start within 30 s");
  }
  const origin = "http://127.0.0.1:" + fs.readFileSync(port_file, "utf8").trim();
  return {
    origin, process: child,
    kill: (signal = "SIGTERM") => {
      child.kill(signal);
      return exited;
    },
  };
}
