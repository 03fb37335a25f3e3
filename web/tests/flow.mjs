// One participant's way through the study page, as the browser tests drive it, and the checks
// made on the way: the rating screen measured at 1280x800 and 1920x1080 (and photographed), the
// answers given, the MTurk form post captured.
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";

import { LARGE, SMALL, measure_screen, screen_problems } from "./support.mjs";

export const ITEMS = ["submissive", "withdrawn", "dominant", "confident"];
export const LABELS = ["Strongly Disagree", "Disagree", "Neither Agree nor Disagree", "Agree", "Strongly Agree"];
export const VIEWING_KEYS = ["plays_started", "plays_ended", "time_on_screen_ms", "response_time_ms", "seeks", "duration_ms"];
export const MTURK_SANDBOX = "https://workersandbox.mturk.com";

/// A deterministic answer pattern per slot and position (values 1..5): the same slot gets the
/// same answers whichever way it reaches the database.
export const answers_for = (slot, n) =>
  Array.from({ length: n }, (_, k) => ITEMS.map((_, q) => ((slot + 3 * k + 2 * q) % 5) + 1));

export function screenshot_dir() {
  const dir = process.env.PDM_SCREENSHOT_DIR || path.join(process.env.TMPDIR || "/tmp", "pdm-site-screens");
  fs.mkdirSync(dir, { recursive: true });
  return dir;
}

/// Measures the rating screen at both window sizes (the page is resized in place, as a
/// participant resizing the window would), saves a screenshot of each and asserts the screen
/// requirements; restores the original size.
export async function check_rating_screen(page, where, name) {
  const original = page.viewportSize();
  const seen = [];
  for (const size of [SMALL, LARGE]) {
    await page.setViewportSize(size);
    await where.waitForFunction(
      (w) => {
        const v = document.getElementById("pdm-question");
        return v && v.videoWidth > 0 && Math.abs(v.getBoundingClientRect().width - w) < 0.12 * w && v.played.length > 0;
      },
      size.width, { timeout: 10000 }).catch(() => {});
    await page.waitForTimeout(150);
    const m = await measure_screen(where);
    const file = path.join(screenshot_dir(), name + "-" + size.width + "x" + size.height + ".png");
    await page.screenshot({ path: file });
    assert.deepEqual(screen_problems(m), [], name + " at " + size.width + "x" + size.height + ": " + JSON.stringify(m.views));
    seen.push(m);
  }
  await page.setViewportSize(original);
  return seen;
}

async function click_text_page(where) {
  await where.waitForSelector("#jspsych-html-button-response-btngroup button");
  await where.click("#jspsych-html-button-response-btngroup button");
}

async function answer_matrix(where, values) {
  for (let q = 0; q < ITEMS.length; ++q) await where.check("#pdm-" + ITEMS[q] + "-" + values[q]);
  await where.click("#jspsych-survey-html-form-next");
}

/// Drives one participant through the page. `where` is a Page or Frame, `page` its Page.
/// opts: first (1-based position the page starts at, default 1), stop_after (leave after this
/// position: an abandoned session), practice (a practice screen comes first), check_screen
/// (name for the screen check at the first rating screen), replay_first, seek_at (seek once
/// at this position), attention {kind, answer}, gender, age.
export async function run_study(page, where, slot, answers, opts) {
  const n = slot.videos.length;
  const first = opts.first || 1;
  if (first === 1) {
    await click_text_page(where);  // consent
    await where.waitForSelector("text=How it works");
    await click_text_page(where);  // instructions
    if (opts.practice) {
      await where.waitForFunction(() => document.querySelector(".pdm-count")?.textContent.startsWith("Practice"));
      assert.equal(await where.$eval("#pdm-question", (v) => v.dataset.src), "media/" + opts.practice + ".mp4");
      await answer_matrix(where, [5, 5, 5, 5]);
      await click_text_page(where);
    }
  } else {
    await where.waitForSelector("text=Welcome back");
    await click_text_page(where);
  }
  const attention_after = Math.max(1, Math.floor(n / 2));
  if (opts.attention_first) await answer_attention(where, opts.attention);
  for (let k = first; k <= n; ++k) {
    await where.waitForFunction((t) => document.querySelector(".pdm-count")?.textContent === t, "Video " + k + " of " + n);
    assert.equal(await where.$eval("#pdm-question", (v) => v.dataset.src), "media/" + slot.videos[k - 1] + ".mp4");
    // The participant watches the (autoplaying) video to its end, as the exclusion rules ask.
    await where.evaluate(() => new Promise((resolve) => {
      const v = document.getElementById("pdm-question");
      if (v.ended) resolve();
      else v.addEventListener("ended", resolve, { once: true });
    }));
    if (opts.seek_at === k)  // the participant drags the time bar back into the video
      await where.evaluate(() => {
        document.getElementById("pdm-question").currentTime = 0.5;
      });
    if (k === first) {
      if (opts.check_screen) await check_rating_screen(page, where, opts.check_screen);
      if (opts.replay_first)
        await where.evaluate(() => new Promise((resolve) => {
          document.getElementById("pdm-question").addEventListener("ended", resolve, { once: true });
          document.getElementById("pdm-play-both").click();
        }));
    }
    await answer_matrix(where, answers[k - 1]);
    if (opts.stop_after === k) return;
    if (k === attention_after) await answer_attention(where, opts.attention);
  }
  await where.waitForSelector("#pdm-gender");
  await where.selectOption("#pdm-gender", opts.gender);
  await where.fill("#pdm-age", opts.age);
  await where.click("#jspsych-survey-html-form-next");
}

export async function answer_attention(where, a) {
  if (a.kind === "likert") {
    await where.waitForSelector("text=Please read this statement carefully.");
    await where.check('input[name="Q0"][value="' + LABELS.indexOf(a.answer) + '"]');
    await where.click("#jspsych-survey-likert-next");
  } else {
    await where.waitForSelector("#pdm-attention");
    await where.fill("#pdm-attention", a.answer);
    await where.click("#jspsych-survey-html-form-next");
  }
}

/// Intercepts MTurk's externalSubmit (the sandbox address) and records each form post.
export async function capture_mturk(page, captured) {
  await page.route(MTURK_SANDBOX + "/**", (route) => {
    const req = route.request();
    if (req.method() === "POST" && new URL(req.url()).pathname === "/mturk/externalSubmit")
      captured.push([...new URLSearchParams(req.postData() || "")]);
    route.fulfill({ status: 200, contentType: "text/html", body: "<p id='mturk-ok'>submitted</p>" });
  });
}

/// Intercepts Prolific's completion address and records where the page went.
export async function capture_prolific(page, captured) {
  await page.route("https://app.prolific.com/**", (route) => {
    captured.push({ url: route.request().url(), at: Date.now() });
    route.fulfill({ status: 200, contentType: "text/html", body: "<p id='prolific-ok'>done</p>" });
  });
}

/// Page errors, plus any request that leaves the loopback server (the site must need no CDN);
/// `allowed` names outside addresses the test intercepts itself.
export function watch_errors(page, allowed = []) {
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("request", (r) => {
    const url = r.url();
    const local = url.startsWith("http://127.0.0.1:") || url.startsWith("blob:") || url.startsWith("data:");
    if (!local && !allowed.some((a) => url.startsWith(a))) errors.push("outside request: " + url);
  });
  return errors;
}

/// An MTurk batch results CSV (docs/formats.md) holding the given form posts: the columns
/// pdm study import reads, every cell quoted, the Answer columns in byte order as MTurk writes
/// them.
export function batch_csv(posts, slots) {
  const answer_names = [...new Set(posts.flatMap((p) => p.fields.map(([k]) => k)))]
    .filter((k) => k !== "assignmentId").sort();
  const header = ["HITId", "AssignmentId", "WorkerId", "AssignmentStatus", "WorkTimeInSeconds",
    "Input.slot", "Input.scenario", "Input.videos", ...answer_names.map((k) => "Answer." + k)];
  const q = (v) => '"' + String(v).replaceAll('"', '""') + '"';
  const rows = posts.map((p) => {
    const f = Object.fromEntries(p.fields);
    const slot = slots.find((s) => String(s.slot) === f.slot);
    return [p.hit, f.assignmentId, p.worker, "Submitted", "300", slot.slot, slot.scenario,
      slot.videos.join(";"), ...answer_names.map((k) => f[k] ?? "")].map(q).join(",");
  });
  return [header.map(q).join(","), ...rows].join("\r\n") + "\r\n";
}

export function check_viewing(v, where) {
  assert.deepEqual(Object.keys(v), VIEWING_KEYS, where);
  for (const k of VIEWING_KEYS) assert.ok(Number.isInteger(v[k]) && v[k] >= 0, where + "." + k + " = " + v[k]);
  assert.ok(v.plays_ended >= 1, where + ": the video was watched to its end");
  assert.ok(v.time_on_screen_ms >= 1000, where + ": at least the 1 s video was on screen");
  assert.ok(v.response_time_ms > 0 && v.response_time_ms <= v.time_on_screen_ms, where + ": response time");
  assert.ok(Math.abs(v.duration_ms - 1000) <= 100, where + ": the 1 s clip's duration, got " + v.duration_ms);
}
