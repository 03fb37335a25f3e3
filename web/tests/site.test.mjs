// Browser test of the generated study site: builds a small site with the real generator
// (`pdm study site`), serves it on 127.0.0.1 and drives Debian's Chromium through the whole study
// in each mode, checking what reaches each sink (MTurk externalSubmit, Prolific data URL and
// completion redirect, the lab download). Run: `node --test tests/` in web/ (CTest: study_site/browser).
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import { after, before, describe, test } from "node:test";

import {
  build_site, fnv1a32, launch_browser, make_fixture, new_context, start_server, temp_dir, tool_missing,
} from "./support.mjs";

const missing = tool_missing();
const ITEMS = ["submissive", "withdrawn", "dominant", "confident"];
const LABELS = ["Strongly Disagree", "Disagree", "Neither Agree nor Disagree", "Agree", "Strongly Agree"];
const CODE = "C1X2Y3Z4";

// A different, deterministic answer pattern per mode and position (values 1..5).
const answers_for = (seed, n) =>
  Array.from({ length: n }, (_, k) => ITEMS.map((_, q) => ((seed + 3 * k + 2 * q) % 5) + 1));

describe("study site in headless Chromium", { skip: missing ? "skipped: " + missing : false }, () => {
  let tmp, fixture, server, site1, site2, browser;

  before(() => {
    tmp = temp_dir();
    fixture = make_fixture(tmp);
    site1 = path.join(tmp, "s1");
    site2 = path.join(tmp, "s2");
  });
  before(async () => {
    server = await start_server({ "/s1": site1, "/s2": site2 }, {
      // What MTurk serves for a project HIT: the layout with ${slot} filled from the batch CSV.
      "/hit": () => fs.readFileSync(path.join(site1, "mturk", "layout.html"), "utf8")
        .replaceAll("${slot}", "2").replaceAll("${scenario}", "corridor").replaceAll("${videos}", "C-02;C-03;C-01"),
    });
    build_site(fixture, site1, ["--mode-default", "mturk", "--site-url", server.origin + "/s1/index.html"]);
    build_site(fixture, site2, ["--mode-default", "prolific", "--prolific-code", CODE,
      "--data-url", server.origin + "/data", "--attention", "Please type the word blue here.|blue"]);
    browser = await launch_browser();
  });
  after(async () => {
    if (browser) await browser.close();
    if (server) await server.close();
    if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
  });

  test("the test server answers byte ranges (what video elements ask for)", async () => {
    const res = await fetch(server.origin + "/s1/media/PT-01.mp4", { headers: { Range: "bytes=10-19" } });
    assert.equal(res.status, 206);
    assert.equal((await res.arrayBuffer()).byteLength, 10);
    const whole = fs.readFileSync(path.join(site1, "media", "PT-01.mp4"));
    assert.match(res.headers.get("content-range"), new RegExp("^bytes 10-19/" + whole.length + "$"));
  });

  test("mturk: whole study, answers posted to turkSubmitTo/mturk/externalSubmit", { timeout: 120000 }, async () => {
    const slot = fixture.slots[0];
    const answers = answers_for(1, slot.videos.length);
    const ctx = await new_context(browser);
    try {
      const page = await ctx.newPage();
      const errors = watch_errors(page);
      const q = new URLSearchParams({ assignmentId: "ASSIGN1", hitId: "HIT1", workerId: "WORKER1",
        turkSubmitTo: server.origin, slot: String(slot.slot) });
      await page.goto(server.origin + "/s1/index.html?" + q);
      await run_study(page, slot, answers, { replay_first: true, screenshot: process.env.PDM_SCREENSHOT,
        attention: { kind: "likert", answer: "Agree" }, gender: "female", age: "29" });
      await server.wait_for(() => server.captured.mturk.length === 1);
      const fields = server.captured.mturk[0].fields;
      const names = fields.map(([k]) => k);
      assert.equal(new Set(names).size, names.length, "no field posted twice");
      assert.deepEqual([...names].sort(), expected_fields(slot.videos.length, true).sort());
      const f = Object.fromEntries(fields);
      assert.equal(f.assignmentId, "ASSIGN1");
      check_flat_answers(f, slot, answers);
      assert.equal(f.r1_plays, "2", "autoplay + one replay of the first question video");
      assert.equal(f.attention_passed, "1");
      assert.equal(f.attention_response, "Agree");
      assert.equal(f.gender, "female");
      assert.equal(f.age, "29");
      assert.equal(f.slot, "1");
      await page.waitForSelector("#mturk-ok");  // the browser really navigated to the POST's answer
      assert.deepEqual(errors, []);
    } finally {
      await ctx.close();
    }
  });

  test("mturk preview (ASSIGNMENT_ID_NOT_AVAILABLE): instructions shown, start disabled, no videos loaded",
    { timeout: 60000 }, async () => {
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const before_requests = server.captured.requests.length;
        const q = new URLSearchParams({ assignmentId: "ASSIGNMENT_ID_NOT_AVAILABLE", hitId: "HIT1",
          turkSubmitTo: server.origin, slot: "1" });
        await page.goto(server.origin + "/s1/index.html?" + q);
        await page.waitForSelector("#pdm-preview-note");
        assert.equal(await page.$eval("#pdm-start", (b) => b.disabled), true);
        await page.click("#pdm-start", { force: true }).catch(() => {});
        await page.waitForTimeout(300);
        assert.ok(await page.$("#pdm-preview-note"), "still on the preview page");
        assert.equal(await page.$("video"), null);
        const media = server.captured.requests.slice(before_requests).filter((r) => r.path.includes("/media/"));
        assert.deepEqual(media, []);
      } finally {
        await ctx.close();
      }
    });

  test("mturk project layout: the framed site hands its answers to the layout, which posts them",
    { timeout: 120000 }, async () => {
      const slot = fixture.slots[1];  // the layout page above fills ${slot} = 2
      const answers = answers_for(4, slot.videos.length);
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const errors = watch_errors(page);
        const n_before = server.captured.mturk.length;
        const q = new URLSearchParams({ assignmentId: "ASSIGN2", hitId: "HIT2", workerId: "WORKER2",
          turkSubmitTo: server.origin });
        await page.goto(server.origin + "/hit?" + q);
        const frame = await (await page.waitForSelector("#pdmkit-frame")).contentFrame();
        await run_study(frame, slot, answers, { attention: { kind: "likert", answer: "Agree" }, gender: "male", age: "41" });
        await server.wait_for(() => server.captured.mturk.length === n_before + 1);
        const fields = server.captured.mturk[n_before].fields;
        assert.deepEqual(fields.map(([k]) => k).sort(), expected_fields(slot.videos.length, true).sort());
        const f = Object.fromEntries(fields);
        assert.equal(f.assignmentId, "ASSIGN2");
        check_flat_answers(f, slot, answers);
        assert.equal(f.slot, "2");
        assert.equal(f.age, "41");
        assert.deepEqual(errors, []);
      } finally {
        await ctx.close();
      }
    });

  test("prolific: export POSTed to --data-url, then redirect with the completion code", { timeout: 120000 }, async () => {
    const pid = "5f0c1a2b3c4d5e6f7a8b9c0d";
    // No ?slot=: the page picks one from the participant id (FNV-1a, documented in study.js).
    const slot = fixture.slots[fnv1a32(pid) % fixture.slots.length];
    const answers = answers_for(2, slot.videos.length);
    const ctx = await new_context(browser);
    try {
      const page = await ctx.newPage();
      const errors = watch_errors(page, ["https://app.prolific.com/submissions/complete"]);
      let redirect = null;
      await page.route("https://app.prolific.com/**", (route) => {
        redirect = { url: route.request().url(), at: Date.now() };
        route.fulfill({ status: 200, contentType: "text/html", body: "<p id='prolific-ok'>done</p>" });
      });
      const q = new URLSearchParams({ PROLIFIC_PID: pid, STUDY_ID: "STUDY9", SESSION_ID: "SESS7" });
      await page.goto(server.origin + "/s2/index.html?" + q);
      await run_study(page, slot, answers, { attention: { kind: "text", answer: "  Blue " }, gender: "non-binary", age: "34" });
      await page.waitForSelector("#prolific-ok");
      assert.equal(server.captured.data.length, 1);
      const upload = server.captured.data[0];
      assert.match(upload.type, /^application\/json/);
      assert.equal(redirect.url, "https://app.prolific.com/submissions/complete?cc=" + CODE);
      assert.ok(upload.at <= redirect.at, "data stored before the redirect");
      const exp = JSON.parse(upload.body);
      check_export(exp, slot, answers, { mode: "prolific", participant: pid, study_id: "STUDY9", session_id: "SESS7" });
      assert.deepEqual(exp.attention, { passed: true, response: "  Blue " });
      assert.deepEqual(exp.demographics, { age: 34, gender: "non-binary" });
      assert.deepEqual(errors, []);
    } finally {
      await ctx.close();
    }
  });

  test("local: the export is downloaded as JSON and shown; a failed attention check is recorded",
    { timeout: 120000 }, async () => {
      const slot = fixture.slots[2];
      const answers = answers_for(3, slot.videos.length);
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const errors = watch_errors(page);
        await page.goto(server.origin + "/s1/index.html?mode=local&slot=3");
        await page.fill("#pdm-participant", "LAB-07");  // the experimenter's start screen
        await page.click("#pdm-participant-form button");
        const download = page.waitForEvent("download");
        await run_study(page, slot, answers, { attention: { kind: "likert", answer: "Disagree" }, gender: "prefer not to say", age: "52" });
        const file = await download;
        assert.equal(file.suggestedFilename(), "pdmkit-LAB-07-slot3.json");
        const exp = JSON.parse(fs.readFileSync(await file.path(), "utf8"));
        if (process.env.PDM_EXPORT_DUMP) fs.writeFileSync(process.env.PDM_EXPORT_DUMP, JSON.stringify(exp, null, 1));
        check_export(exp, slot, answers, { mode: "local", participant: "LAB-07", study_id: "", session_id: "" });
        assert.deepEqual(exp.attention, { passed: false, response: "Disagree" });
        assert.deepEqual(exp.demographics, { age: 52, gender: "prefer not to say" });
        const shown = JSON.parse(await page.textContent("#pdm-export"));
        assert.deepEqual(shown, exp);
        assert.deepEqual(errors, []);
      } finally {
        await ctx.close();
      }
    });

  test("a slot not in the plan, or a missing platform id, stops with a message", { timeout: 60000 }, async () => {
    const ctx = await new_context(browser);
    try {
      const page = await ctx.newPage();
      await page.goto(server.origin + "/s2/index.html?PROLIFIC_PID=P1&slot=99");
      const text = await page.textContent("#pdm-fatal");
      assert.match(text, /Slot 99 is not in this study's plan \(3 slots\)/);
      assert.equal(await page.$("video"), null);
      // Prolific mode without Prolific's id would produce an export nobody can attribute.
      await page.goto(server.origin + "/s2/index.html?mode=prolific&slot=1");
      assert.match(await page.textContent("#pdm-fatal"), /without Prolific's PROLIFIC_PID/);
    } finally {
      await ctx.close();
    }
  });
});

// Page errors, plus any request that leaves the loopback server (the site must need no CDN);
// `allowed` names outside addresses the test intercepts itself.
function watch_errors(page, allowed = []) {
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("request", (r) => {
    const url = r.url();
    const local = url.startsWith("http://127.0.0.1:") || url.startsWith("blob:") || url.startsWith("data:");
    if (!local && !allowed.some((a) => url.startsWith(a))) errors.push("outside request: " + url);
  });
  return errors;
}

function expected_fields(n, with_assignment) {
  const f = with_assignment ? ["assignmentId"] : [];
  for (let k = 1; k <= n; ++k) for (const s of ["video", ...ITEMS, "plays"]) f.push("r" + k + "_" + s);
  return f.concat(["attention_passed", "attention_response", "age", "gender", "slot"]);
}

function check_flat_answers(f, slot, answers) {
  slot.videos.forEach((video, i) => {
    const k = i + 1;
    assert.equal(f["r" + k + "_video"], video, "position " + k + " shows the planned video");
    ITEMS.forEach((item, q) => {
      assert.match(f["r" + k + "_" + item], /^[1-5]$/);
      assert.equal(Number(f["r" + k + "_" + item]), answers[i][q], "r" + k + "_" + item);
    });
    assert.match(f["r" + k + "_plays"], /^[1-9][0-9]*$/, "the question video started at least once");
  });
}

function check_export(exp, slot, answers, who) {
  assert.equal(exp.format, "pdmkit-site-export");
  assert.equal(exp.format_version, 1);
  assert.equal(exp.mode, who.mode);
  assert.equal(exp.participant, who.participant);
  assert.equal(exp.study_id, who.study_id);
  assert.equal(exp.session_id, who.session_id);
  assert.equal(exp.slot, slot.slot);
  assert.equal(exp.scenario, slot.scenario);
  assert.equal(exp.ratings.length, slot.videos.length);
  exp.ratings.forEach((r, i) => {
    assert.deepEqual(Object.keys(r), ["position", "video", ...ITEMS, "plays"]);
    assert.equal(r.position, i + 1);
    assert.equal(r.video, slot.videos[i], "order as planned");
    ITEMS.forEach((item, q) => {
      assert.ok(Number.isInteger(r[item]) && r[item] >= 1 && r[item] <= 5);
      assert.equal(r[item], answers[i][q]);
    });
    assert.ok(Number.isInteger(r.plays) && r.plays >= 1);
  });
  const likert = exp.jspsych.filter((t) => t.trial_type === "survey-likert" && t.pdm_role === "rating");
  assert.equal(likert.length, slot.videos.length, "raw jsPsych trials included");
  // jsPsych's own 0-based indices, converted to 1..5 in exactly one place.
  likert.forEach((t, i) => ITEMS.forEach((item, q) => assert.equal(t.response[item] + 1, answers[i][q])));
}

// Drives one participant from the consent page to the last form. `where` is a Page or Frame.
async function run_study(where, slot, answers, opts) {
  await where.waitForSelector("#jspsych-html-button-response-btngroup button");
  await where.click("#jspsych-html-button-response-btngroup button");
  const n = slot.videos.length;
  const attention_after = Math.max(1, Math.floor(n / 2));
  for (let k = 1; k <= n; ++k) {
    await where.waitForFunction((t) => document.querySelector(".pdm-count")?.textContent === t, "Video " + k + " of " + n);
    const shown = await where.$eval("#pdm-question", (v) => v.dataset.src);
    assert.equal(shown, "media/" + slot.videos[k - 1] + ".mp4");
    if (k === 1) {
      // Playback really reaches the end of the (autoplaying) question video.
      await where.evaluate(() => new Promise((resolve) => {
        const v = document.getElementById("pdm-question");
        if (v.ended) resolve();
        else v.addEventListener("ended", resolve, { once: true });
      }));
      if (opts.screenshot && where.screenshot) await where.screenshot({ path: opts.screenshot, fullPage: true });
      if (opts.replay_first)
        await where.evaluate(() => new Promise((resolve) => {
          document.getElementById("pdm-question").addEventListener("ended", resolve, { once: true });
          document.getElementById("pdm-play-both").click();
        }));
    }
    for (let q = 0; q < ITEMS.length; ++q)
      await where.check('input[name="Q' + q + '"][value="' + (answers[k - 1][q] - 1) + '"]');
    await where.click("#jspsych-survey-likert-next");
    if (k === attention_after) await answer_attention(where, opts.attention);
  }
  await where.waitForSelector("#pdm-gender");
  await where.selectOption("#pdm-gender", opts.gender);
  await where.fill("#pdm-age", opts.age);
  await where.click("#jspsych-survey-html-form-next");
}

async function answer_attention(where, a) {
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
