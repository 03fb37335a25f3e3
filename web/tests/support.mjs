// Shared pieces of the study-site browser tests: a fixture stimulus set with real H.264 videos
// (ffmpeg), the `pdm study site` generator, a loopback HTTP server that serves the site with
// Range support and captures submissions, and Debian's Chromium driven by playwright-core.
import { spawnSync } from "node:child_process";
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
  const candidates = [process.env.PDM_BIN, path.join(WEB_DIR, "..", "build", "release", "bin", "pdm")];
  for (const c of candidates) if (c && fs.existsSync(c)) return c;
  return null;
}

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

/// A stimulus set with two scenarios (pass_through: PT-01..04, corridor: C-01..03, each with its
/// reference) of 1 s 160x90 H.264 clips, and a three-slot plan.
export function make_fixture(dir) {
  const set = path.join(dir, "set");
  fs.mkdirSync(path.join(set, "videos"), { recursive: true });
  const scenarios = { pass_through: ["PT", 4], corridor: ["C", 3] };
  const entries = [];
  let hue = 0;
  for (const [scenario, [code, n]] of Object.entries(scenarios)) {
    const ids = [code + "-ref"];
    for (let i = 1; i <= n; ++i) ids.push(code + "-0" + i);
    for (const id of ids) {
      const file = path.join(set, "videos", id + ".mp4");
      run("ffmpeg", ["-hide_banner", "-loglevel", "error", "-y", "-f", "lavfi", "-i",
        "testsrc=duration=1:size=160x90:rate=25", "-vf", "hue=h=" + (hue += 40),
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
export async function launch_browser() {
  // Imported here so that a checkout without node_modules skips with a message instead.
  const { chromium } = await import("playwright-core");
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS });
}

export function new_context(browser) {
  return browser.newContext({ acceptDownloads: true, viewport: { width: 1280, height: 900 } });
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
