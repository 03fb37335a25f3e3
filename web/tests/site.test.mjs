// Browser test of the generated study site as a static site (no study server): builds small
// sites with the real generator (`pdm study site`), serves them on 127.0.0.1 and drives Debian's
// Chromium through the whole study in each mode. It checks what is on screen (the rating screen
// at 1280x800 and 1920x1080, screenshots in $PDM_SCREENSHOT_DIR), what reaches each sink (MTurk
// externalSubmit, Prolific data URL and completion redirect, the lab download) and that
// `pdm study import` stores it: the labels from the database equal the labels computed here
// from the answers given. Run: `node --test tests/` in web/ (CTest: study_site/browser).
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import { after, before, describe, test } from "node:test";

import {
  ITEMS, MTURK_SANDBOX, VIEWING_KEYS, answers_for, batch_csv, capture_mturk,
  capture_prolific, check_viewing, run_study, watch_errors,
} from "./flow.mjs";
import {
  build_site, expected_labels, fnv1a32, launch_browser, make_fixture, new_context, pdm, read_labels,
  sql, start_server, temp_dir, tool_missing,
} from "./support.mjs";

const CODE = "C1X2Y3Z4";

describe("static study site in headless Chromium", () => {
  let tmp, fixture, server, site1, site2, site3, browser;
  // What each mode handed over, for the import round trip at the end.
  const handed = { mturk: [], exports: [] };

  before(async () => {
    const missing = tool_missing();
    if (missing) throw new Error("the browser test cannot run: " + missing);
    tmp = temp_dir();
    fixture = make_fixture(tmp);
    site1 = path.join(tmp, "s1");
    site2 = path.join(tmp, "s2");
    site3 = path.join(tmp, "s3");
    server = await start_server({ "/s1": site1, "/s2": site2, "/s3": site3 }, {
      // What MTurk serves for a project HIT: the layout with ${slot} filled from the batch CSV.
      "/hit": () => fs.readFileSync(path.join(site1, "mturk", "layout.html"), "utf8")
        .replaceAll("${slot}", "2").replaceAll("${scenario}", "corridor").replaceAll("${videos}", "C-02;C-03;C-01"),
    });
    build_site(fixture, site1, ["--mode-default", "mturk", "--site-url", server.origin + "/s1/index.html"]);
    build_site(fixture, site2, ["--mode-default", "prolific", "--prolific-code", CODE,
      "--data-url", server.origin + "/data", "--attention", "Please type the word blue here.|blue"]);
    fs.writeFileSync(path.join(tmp, "consent.html"), "<p id='my-consent'>Approved consent text, protocol 42.</p>");
    fs.writeFileSync(path.join(tmp, "instructions.html"), "<h2>How it works</h2><p id='my-instructions'>Rate the right half.</p>");
    build_site(fixture, site3, ["--consent", path.join(tmp, "consent.html"),
      "--instructions", path.join(tmp, "instructions.html"), "--practice", "PT-05"]);
    browser = await launch_browser();
  });
  after(async () => {
    if (browser) await browser.close();
    if (server) await server.close();
    if (tmp && !process.env.PDM_KEEP_TMP) fs.rmSync(tmp, { recursive: true, force: true });
  });

  test("the test server answers byte ranges (what video elements ask for)", async () => {
    const res = await fetch(server.origin + "/s1/media/PT-01.mp4", { headers: { Range: "bytes=10-19" } });
    assert.equal(res.status, 206);
    assert.equal((await res.arrayBuffer()).byteLength, 10);
    const whole = fs.readFileSync(path.join(site1, "media", "PT-01.mp4"));
    assert.match(res.headers.get("content-range"), new RegExp("^bytes 10-19/" + whole.length + "$"));
  });

  test("mturk: the rating screen fits, answers and viewing data posted to turkSubmitTo/mturk/externalSubmit",
    { timeout: 120000 }, async () => {
      const slot = fixture.slots[0];
      const answers = answers_for(slot.slot, slot.videos.length);
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const errors = watch_errors(page, [MTURK_SANDBOX]);
        const posts = [];
        await capture_mturk(page, posts);
        const q = new URLSearchParams({ assignmentId: "ASSIGN0000001", hitId: "HIT0000000001",
          workerId: "A1WORKER00001", turkSubmitTo: MTURK_SANDBOX, slot: String(slot.slot) });
        await page.goto(server.origin + "/s1/index.html?" + q);
        await run_study(page, page, slot, answers, { replay_first: true, seek_at: 2, check_screen: "static-mturk",
          attention: { kind: "likert", answer: "Agree" }, gender: "female", age: "29" });
        await page.waitForSelector("#mturk-ok");  // the browser really navigated to the POST's answer
        assert.equal(posts.length, 1);
        const names = posts[0].map(([k]) => k);
        assert.equal(new Set(names).size, names.length, "no field posted twice");
        assert.deepEqual([...names].sort(), expected_fields(slot.videos.length, true).sort());
        const f = Object.fromEntries(posts[0]);
        assert.equal(f.assignmentId, "ASSIGN0000001");
        check_flat_answers(f, slot, answers);
        assert.equal(f.r1_plays, "1", "one replay of the first video; the muted autoplay is not a play");
        assert.equal(f.r1_plays_ended, "2", "the autoplay and the replay both reached the end");
        assert.equal(f.r2_plays, "0");
        assert.deepEqual([f.r1_seeks, f.r2_seeks, f.r3_seeks], ["0", "1", "0"],
          "the participant's seek counts; the replay's rewind does not");
        assert.equal(f.attention_passed, "1");
        assert.equal(f.attention_response, "Agree");
        assert.equal(f.gender, "female");
        assert.equal(f.age, "29");
        assert.equal(f.slot, "1");
        assert.deepEqual(errors, []);
        handed.mturk.push({ fields: posts[0], worker: "A1WORKER00001", hit: "HIT0000000001" });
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
          turkSubmitTo: MTURK_SANDBOX, slot: "1" });
        await page.goto(server.origin + "/s1/index.html?" + q);
        await page.waitForSelector("#pdm-preview-note");
        assert.match(await page.textContent(".pdm-text"), /reference/);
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
      const answers = answers_for(slot.slot, slot.videos.length);
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const errors = watch_errors(page, [MTURK_SANDBOX]);
        const posts = [];
        await capture_mturk(page, posts);
        const q = new URLSearchParams({ assignmentId: "ASSIGN0000002", hitId: "HIT0000000002",
          workerId: "A1WORKER00002", turkSubmitTo: MTURK_SANDBOX });
        await page.goto(server.origin + "/hit?" + q);
        const frame = await (await page.waitForSelector("#pdmkit-frame")).contentFrame();
        await run_study(page, frame, slot, answers, { attention: { kind: "likert", answer: "Agree" }, gender: "male", age: "41" });
        await page.waitForSelector("#mturk-ok");
        assert.equal(posts.length, 1);
        assert.deepEqual(posts[0].map(([k]) => k).sort(), expected_fields(slot.videos.length, true).sort());
        const f = Object.fromEntries(posts[0]);
        assert.equal(f.assignmentId, "ASSIGN0000002");
        check_flat_answers(f, slot, answers);
        assert.equal(f.slot, "2");
        assert.equal(f.age, "41");
        assert.deepEqual(errors, []);
      } finally {
        await ctx.close();
      }
    });

  test("prolific: the rating screen fits, export POSTed to --data-url, then redirect with the completion code",
    { timeout: 120000 }, async () => {
      const pid = "5f0c1a2b3c4d5e6f7a8b9c0d";
      const slot = fixture.slots[1];
      const answers = answers_for(slot.slot, slot.videos.length);
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const errors = watch_errors(page, ["https://app.prolific.com/submissions/complete"]);
        const redirects = [];
        await capture_prolific(page, redirects);
        const q = new URLSearchParams({ PROLIFIC_PID: pid, STUDY_ID: "STUDY9", SESSION_ID: "SESS7", slot: "2" });
        await page.goto(server.origin + "/s2/index.html?" + q);
        await run_study(page, page, slot, answers, { check_screen: "static-prolific",
          attention: { kind: "text", answer: "  Blue " }, gender: "non-binary", age: "34" });
        await page.waitForSelector("#prolific-ok");
        assert.equal(server.captured.data.length, 1);
        const upload = server.captured.data[0];
        assert.match(upload.type, /^application\/json/);
        assert.equal(redirects[0].url, "https://app.prolific.com/submissions/complete?cc=" + CODE);
        assert.ok(upload.at <= redirects[0].at, "data stored before the redirect");
        const exp = JSON.parse(upload.body);
        check_export(exp, slot, answers, { mode: "prolific", participant: pid, study_id: "STUDY9", session_id: "SESS7" });
        assert.deepEqual(exp.attention, { passed: true, response: "  Blue " });
        assert.deepEqual(exp.demographics, { age: 34, gender: "non-binary" });
        assert.deepEqual(errors, []);
        handed.exports.push(upload.body);
      } finally {
        await ctx.close();
      }
    });

  test("prolific without ?slot=: the slot comes from the participant id (FNV-1a)", { timeout: 60000 }, async () => {
    const pid = "60aa11bb22cc33dd44ee55ff";
    const slot = fixture.slots[fnv1a32(pid) % fixture.slots.length];
    const ctx = await new_context(browser);
    try {
      const page = await ctx.newPage();
      await page.goto(server.origin + "/s2/index.html?" + new URLSearchParams({ PROLIFIC_PID: pid }));
      await page.waitForFunction(() => window.pdmkit && window.pdmkit.slot);
      assert.equal(await page.evaluate(() => window.pdmkit.slot), slot.slot);
      assert.equal(await page.evaluate(() => window.pdmkit.server), false);
    } finally {
      await ctx.close();
    }
  });

  test("local: the export is downloaded for the experimenter, the participant sees no data",
    { timeout: 120000 }, async () => {
      const slot = fixture.slots[2];
      const answers = answers_for(slot.slot, slot.videos.length);
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const errors = watch_errors(page);
        await page.goto(server.origin + "/s1/index.html?mode=local&slot=3");
        await page.fill("#pdm-participant", "LAB-07");  // the experimenter's start screen
        await page.click("#pdm-participant-form button");
        const download = page.waitForEvent("download");
        await run_study(page, page, slot, answers, { check_screen: "static-lab",
          attention: { kind: "likert", answer: "Disagree" }, gender: "prefer not to say", age: "52" });
        const file = await download;
        assert.equal(file.suggestedFilename(), "pdmkit-LAB-07-slot3.json");
        const text = fs.readFileSync(await file.path(), "utf8");
        const exp = JSON.parse(text);
        check_export(exp, slot, answers, { mode: "local", participant: "LAB-07", study_id: "", session_id: "" });
        assert.deepEqual(exp.attention, { passed: false, response: "Disagree" });
        assert.deepEqual(exp.demographics, { age: 52, gender: "prefer not to say" });
        const shown = await page.textContent("body");
        assert.match(shown, /Thank you/);
        assert.doesNotMatch(shown, /pdmkit-site-export|"ratings"|submissive/, "no raw data on the participant's screen");
        assert.deepEqual(errors, []);
        handed.exports.push(text);
      } finally {
        await ctx.close();
      }
    });

  test("consent and instructions are separate, both configurable; the practice screen is not stored",
    { timeout: 120000 }, async () => {
      const slot = fixture.slots[0];
      const answers = answers_for(slot.slot, slot.videos.length);
      const ctx = await new_context(browser);
      try {
        const page = await ctx.newPage();
        const errors = watch_errors(page);
        await page.goto(server.origin + "/s3/index.html?mode=local&participant=LAB-08&slot=1");
        await page.waitForSelector("#my-consent");
        assert.equal(await page.$("#my-instructions"), null, "instructions are a page of their own");
        const download = page.waitForEvent("download");
        await run_study(page, page, slot, answers, { practice: "PT-05",
          attention: { kind: "likert", answer: "Agree" }, gender: "female", age: "30" });
        const exp = JSON.parse(fs.readFileSync(await (await download).path(), "utf8"));
        assert.deepEqual(exp.ratings.map((r) => r.video), slot.videos, "the practice video is not among the ratings");
        const practice = exp.jspsych.filter((t) => t.pdm_role === "practice");
        assert.equal(practice.length, 1);
        assert.equal(practice[0].video, "PT-05");
        const study = JSON.parse(fs.readFileSync(path.join(site3, "study.json"), "utf8"));
        assert.match(study.texts.instructions_html, /my-instructions/);
        assert.deepEqual(study.practice, { video: "PT-05", file: "media/PT-05.mp4" });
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

  test("round trip: the MTurk batch CSV and the site exports import, and the labels are the answers'",
    { timeout: 60000 }, async () => {
      assert.equal(handed.mturk.length, 1, "the MTurk test ran");
      assert.equal(handed.exports.length, 2, "the Prolific and lab tests ran");
      const files = [path.join(tmp, "batch_results.csv")];
      fs.writeFileSync(files[0], batch_csv(handed.mturk, fixture.slots));
      handed.exports.forEach((text, i) => {
        files.push(path.join(tmp, "export" + i + ".json"));
        fs.writeFileSync(files[i + 1], text);
      });
      const db = path.join(tmp, "static.db");
      pdm(["study", "import", ...files, "--db", db, "--set", fixture.set, "--plan", fixture.plan]);
      // The viewing data the page measured reached the database for every position.
      const rows = sql(db, "SELECT count(*), count(plays_ended), count(time_on_screen_ms), " +
        "count(response_time_ms), count(seeks), count(duration_ms), min(plays_ended) FROM positions");
      assert.deepEqual(rows, [[9, 9, 9, 9, 9, 9, 1]]);
      const labels = read_labels(db, path.join(tmp, "static-labels.csv"), ["--include-excluded"]);
      // Slots 1 (MTurk), 2 (Prolific) and 3 (lab), one rater each, answers_for(slot).
      assert.deepEqual(labels, expected_labels(fixture.slots, [1, 2, 3], answers_for));
    });
});

function expected_fields(n, with_assignment) {
  const f = with_assignment ? ["assignmentId"] : [];
  for (let k = 1; k <= n; ++k)
    for (const s of ["video", ...ITEMS, "plays", "plays_ended", "time_on_screen_ms", "response_time_ms", "seeks", "duration_ms"])
      f.push("r" + k + "_" + s);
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
    const v = {};
    for (const key of VIEWING_KEYS) {
      const name = key === "plays_started" ? "plays" : key;
      assert.match(f["r" + k + "_" + name], /^[0-9]+$/, "r" + k + "_" + name);
      v[key] = Number(f["r" + k + "_" + name]);
    }
    check_viewing(v, "r" + k);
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
    assert.deepEqual(Object.keys(r), ["position", "video", ...ITEMS, "plays", "viewing"]);
    assert.equal(r.position, i + 1);
    assert.equal(r.video, slot.videos[i], "order as planned");
    ITEMS.forEach((item, q) => {
      assert.ok(Number.isInteger(r[item]) && r[item] >= 1 && r[item] <= 5);
      assert.equal(r[item], answers[i][q]);
    });
    assert.equal(r.plays, r.viewing.plays_started);
    check_viewing(r.viewing, "ratings[" + i + "].viewing");
  });
  const raw = exp.jspsych.filter((t) => t.pdm_role === "rating");
  assert.equal(raw.length, slot.videos.length, "raw jsPsych trials included");
  raw.forEach((t, i) => ITEMS.forEach((item, q) => assert.equal(Number(t.response[item]), answers[i][q])));
}

