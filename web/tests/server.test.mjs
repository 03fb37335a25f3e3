// Browser test of the study page served by `pdm study serve`: Debian's Chromium takes part in
// every mode (Prolific, lab, MTurk). It checks the rating screen on screen at 1280x800 and
// 1920x1080 in each mode, that every answer reaches the study database as it is given, where
// each mode ends (Prolific: the server's redirect; MTurk: the form post; lab: a thank-you page),
// that `pdm study labels` gives the same labels from the server's database as from importing
// what the page handed over, and the acceptance run of issue 17: three participants complete, a
// fourth abandons, the server is killed with SIGKILL and restarted on the same database, a fifth
// completes and gets the abandoned slot. Run: `node --test tests/` in web/.
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import { after, before, describe, test } from "node:test";

import {
  MTURK_SANDBOX, answers_for, batch_csv, capture_mturk, capture_prolific, check_viewing, run_study,
  watch_errors,
} from "./flow.mjs";
import {
  build_site, expected_labels, launch_browser, make_fixture, new_context, pdm, read_labels, sql,
  start_study_server, temp_dir, tool_missing,
} from "./support.mjs";

const CODE = "SRV1CODE77";
const hex24 = (n) => n.toString(16).padStart(24, "0");

describe("study site served by pdm study serve", () => {
  let tmp, fixture, site, browser;

  before(async () => {
    const missing = tool_missing();
    if (missing) throw new Error("the browser test cannot run: " + missing);
    tmp = temp_dir();
    // A fourth slot, so that the acceptance run's abandoned slot is the only one left unrated.
    fixture = make_fixture(tmp, [{ slot: 4, scenario: "corridor", videos: ["C-01", "C-03", "C-02"] }]);
    site = path.join(tmp, "site");
    build_site(fixture, site, ["--mode-default", "prolific"]);
    browser = await launch_browser();
  });
  after(async () => {
    if (browser) await browser.close();
    if (tmp && !process.env.PDM_KEEP_TMP) fs.rmSync(tmp, { recursive: true, force: true });
  });

  // One participant: opens the address, learns the slot the server gave, answers that slot's
  // pattern. Returns what the page knows at the end (window.pdmkit) and what left it.
  async function take_part(origin, query, opts = {}) {
    const ctx = await new_context(browser);
    const out = { posts: [], redirects: [] };
    try {
      const page = await ctx.newPage();
      const errors = watch_errors(page, [MTURK_SANDBOX, "https://app.prolific.com/"]);
      await capture_mturk(page, out.posts);
      await capture_prolific(page, out.redirects);
      // What the page handed over, read while it waits for the server's completion answer
      // (afterwards it may already be on its way to Prolific or MTurk).
      await page.route("**/api/complete", async (route) => {
        out.export = await page.evaluate(() => window.pdmkit.export);
        await route.continue();
      });
      if (opts.download) page.on("download", () => errors.push("the served page downloaded a file"));
      await page.goto(origin + "/?" + new URLSearchParams(query));
      if (opts.lab_id) {
        await page.fill("#pdm-participant", opts.lab_id);
        await page.click("#pdm-participant-form button");
      }
      await page.waitForFunction(() => window.pdmkit && window.pdmkit.slot, null, { timeout: 20000 });
      out.slot = await page.evaluate(() => window.pdmkit.slot);
      assert.equal(await page.evaluate(() => window.pdmkit.server), true, "the page found the server");
      const n = 3;
      const slot = fixture.slots.find((s) => s.slot === out.slot);
      await run_study(page, page, slot, answers_for(slot.slot, n), {
        check_screen: opts.check_screen, stop_after: opts.stop_after,
        attention: { kind: "likert", answer: "Agree" }, gender: "female", age: "33" });
      if (opts.stop_after) {
        await page.waitForFunction((k) => window.pdmkit.saved === k, opts.stop_after, { timeout: 20000 });
        out.saved = opts.stop_after;
      } else {
        if (opts.end) await page.waitForSelector(opts.end, { timeout: 30000 });
        else await page.waitForFunction(() => window.pdmkit.completed === true, null, { timeout: 30000 });
        assert.ok(out.export, "the page completed through /api/complete");
        out.end_text = await page.textContent("body");
      }
      assert.deepEqual(errors, []);
      return out;
    } finally {
      await ctx.close();
    }
  }

  test("every mode through the server: screen, answers as given, completion, same labels as an import",
    { timeout: 240000 }, async () => {
      const db = path.join(tmp, "modes.db");
      const server = await start_study_server(fixture, site, db, ["--prolific-code", CODE]);
      try {
        const config = await (await fetch(server.origin + "/api/config")).json();
        assert.equal(config.server, true);
        const public_files = ["/study.json", "/", "/study.js"];
        for (const f of public_files)
          assert.doesNotMatch(await (await fetch(server.origin + f)).text(), new RegExp(CODE), f + " holds no completion code");

        const prolific = await take_part(server.origin,
          { PROLIFIC_PID: hex24(0xa1), STUDY_ID: hex24(0xb1), SESSION_ID: hex24(0xc1) },
          { check_screen: "server-prolific", end: "#prolific-ok" });
        assert.equal(prolific.slot, 1, "first arrival: the lowest slot");
        assert.equal(prolific.redirects.length, 1);
        assert.equal(prolific.redirects[0].url, "https://app.prolific.com/submissions/complete?cc=" + CODE);

        const lab = await take_part(server.origin, { mode: "local" },
          { lab_id: "LAB-21", check_screen: "server-lab", download: true });
        assert.equal(lab.slot, 2);
        assert.match(lab.end_text, /Thank you/);
        assert.doesNotMatch(lab.end_text, /pdmkit-site-export|"ratings"|submissive/, "no raw data shown");

        const mturk = await take_part(server.origin,
          { assignmentId: "ASSIGN0000031", hitId: "HIT0000000031", workerId: "A1WORKER00031", turkSubmitTo: MTURK_SANDBOX },
          { check_screen: "server-mturk", end: "#mturk-ok" });
        assert.equal(mturk.slot, 3);
        assert.equal(mturk.posts.length, 1, "the MTurk assignment is submitted to MTurk too");

        // Every answer is in the database, once, with the page's viewing data.
        const rows = sql(db, "SELECT a.slot, p.position, p.video, p.plays, p.plays_ended, p.time_on_screen_ms, " +
          "p.response_time_ms, p.seeks, p.duration_ms FROM positions p JOIN assignments a USING (assignment_id) " +
          "ORDER BY a.slot, p.position");
        assert.equal(rows.length, 9);
        for (const [slot, position, video, ...v] of rows) {
          assert.equal(video, fixture.slots[slot - 1].videos[position - 1]);
          const keys = ["plays_started", "plays_ended", "time_on_screen_ms", "response_time_ms", "seeks", "duration_ms"];
          check_viewing(Object.fromEntries(keys.map((k, i) => [k, v[i]])), "slot " + slot + " position " + position);
        }
        const served = read_labels(db, path.join(tmp, "served-labels.csv"));
        assert.deepEqual(served, expected_labels(fixture.slots, [1, 2, 3], answers_for));

        // The same sessions the other way: the MTurk form post as a batch CSV, the Prolific and
        // lab sessions as site exports, through pdm study import.
        const files = [path.join(tmp, "served-batch.csv"), path.join(tmp, "served-p.json"), path.join(tmp, "served-l.json")];
        fs.writeFileSync(files[0], batch_csv([{ fields: mturk.posts[0], worker: "A1WORKER00031", hit: "HIT0000000031" }], fixture.slots));
        fs.writeFileSync(files[1], JSON.stringify(prolific.export));
        fs.writeFileSync(files[2], JSON.stringify(lab.export));
        const imported_db = path.join(tmp, "imported.db");
        pdm(["study", "import", ...files, "--db", imported_db, "--set", fixture.set, "--plan", fixture.plan]);
        const imported = read_labels(imported_db, path.join(tmp, "imported-labels.csv"));
        assert.deepEqual(imported, served, "pdm study labels: the same labels either way");
      } finally {
        await server.kill("SIGTERM");
      }
    });

  test("MTurk project layout: the served page in MTurk's frame stores the answers, the layout submits them",
    { timeout: 120000 }, async () => {
      const db = path.join(tmp, "layout.db");
      const server = await start_study_server(fixture, site, db);
      // The test's stand-in for MTurk is a public https origin framing a loopback server, which
      // Chromium's local network access checks refuse; a deployed server is public itself.
      const framed = await launch_browser(["--disable-features=LocalNetworkAccessChecks"]);
      try {
        const ctx = await new_context(framed);
        const page = await ctx.newPage();
        const errors = watch_errors(page, [MTURK_SANDBOX]);
        // MTurk serves the project layout from its own origin, which the server's
        // frame-ancestors allows; the layout's site address is the server.
        const layout = fs.readFileSync(path.join(site, "mturk", "layout.html"), "utf8")
          .replaceAll("https://study.example.org/pdmkit-study/index.html", server.origin + "/index.html")
          .replaceAll("${slot}", "1").replaceAll("${scenario}", "pass_through").replaceAll("${videos}", "PT-03;PT-01;PT-04");
        const posts = [];
        await page.route(MTURK_SANDBOX + "/**", (route) => {
          const req = route.request();
          if (req.method() === "POST") {
            posts.push([...new URLSearchParams(req.postData() || "")]);
            return route.fulfill({ status: 200, contentType: "text/html", body: "<p id='mturk-ok'>submitted</p>" });
          }
          return route.fulfill({ status: 200, contentType: "text/html", body: layout });
        });
        const q = new URLSearchParams({ assignmentId: "ASSIGN0000041", hitId: "HIT0000000041",
          workerId: "A1WORKER00041", turkSubmitTo: MTURK_SANDBOX });
        await page.goto(MTURK_SANDBOX + "/projects/hit?" + q);
        const frame = await (await page.waitForSelector("#pdmkit-frame")).contentFrame();
        await frame.waitForFunction(() => window.pdmkit && window.pdmkit.slot, null, { timeout: 20000 });
        assert.equal(await frame.evaluate(() => window.pdmkit.server), true);
        const slot = fixture.slots.find((x) => x.slot === 1);
        const answers = answers_for(slot.slot, 3);
        await run_study(page, frame, slot, answers, { attention: { kind: "likert", answer: "Agree" }, gender: "male", age: "38" });
        await page.waitForSelector("#mturk-ok", { timeout: 30000 });
        assert.equal(posts.length, 1);
        const f = Object.fromEntries(posts[0]);
        assert.equal(f.assignmentId, "ASSIGN0000041");
        assert.equal(f.r1_video, slot.videos[0]);
        assert.equal(Number(f.r3_confident), answers[2][3]);
        assert.deepEqual(sql(db, "SELECT a.session_id, count(*) FROM positions p JOIN assignments a USING (assignment_id) GROUP BY 1"),
          [["ASSIGN0000041", 3]], "the answers are in the database before MTurk gets them");
        assert.deepEqual(sql(db, "SELECT completed_utc IS NOT NULL FROM sessions"), [[1]]);
        assert.deepEqual(errors, []);
        await ctx.close();
      } finally {
        await framed.close();
        await server.kill("SIGTERM");
      }
    });

  test("answers survive a lost request and a lost response; a reload resumes at the next video",
    { timeout: 180000 }, async () => {
      const db = path.join(tmp, "faults.db");
      const server = await start_study_server(fixture, site, db, ["--prolific-code", CODE]);
      try {
        const ctx = await new_context(browser);
        const page = await ctx.newPage();
        const errors = watch_errors(page, ["https://app.prolific.com/"]);
        const redirects = [];
        await capture_prolific(page, redirects);
        // Position 1: the request never reaches the server. Position 2: the server stores it but
        // its answer is lost. The page must retry both, and the retry of 2 is a duplicate.
        const seen = [];
        await page.route("**/api/answer", async (route) => {
          const body = JSON.parse(route.request().postData());
          seen.push(body.position);
          const tries = seen.filter((p) => p === body.position).length;
          if (body.position === 1 && tries === 1) return route.abort("failed");
          if (body.position === 2 && tries === 1) {
            const res = await route.fetch();
            assert.deepEqual((await res.json()).duplicate, false);
            return route.abort("failed");
          }
          const res = await route.fetch();
          const answer = await res.json();
          if (body.position === 2) assert.equal(answer.duplicate, true, "the retry of a stored answer is a duplicate");
          return route.fulfill({ response: res, json: answer });
        });
        const query = { PROLIFIC_PID: hex24(0xf1), STUDY_ID: hex24(0xf2), SESSION_ID: hex24(0xf3) };
        await page.goto(server.origin + "/?" + new URLSearchParams(query));
        await page.waitForFunction(() => window.pdmkit && window.pdmkit.slot);
        const slot = fixture.slots.find((x) => x.slot === 1);
        assert.equal(await page.evaluate(() => window.pdmkit.slot), 1);
        const answers = answers_for(slot.slot, 3);
        const opts = { attention: { kind: "likert", answer: "Agree" }, gender: "male", age: "45" };
        await run_study(page, page, slot, answers, { ...opts, stop_after: 2 });
        await page.waitForFunction(() => window.pdmkit.saved === 2, null, { timeout: 30000 });
        // A reload (or the browser crashing) after two answers: the page resumes at video 3 with
        // the same slot; the attention check answered before the reload is not asked again.
        await page.reload();
        await run_study(page, page, slot, answers, { ...opts, first: 3 });
        await page.waitForSelector("#prolific-ok");
        assert.equal(redirects[0].url, "https://app.prolific.com/submissions/complete?cc=" + CODE);
        assert.deepEqual(seen, [1, 1, 2, 2, 3], "each lost answer sent again, nothing else");
        const rows = sql(db, "SELECT position, plays_ended FROM positions ORDER BY position");
        assert.deepEqual(rows.map((r) => r[0]), [1, 2, 3], "every position stored once");
        assert.deepEqual(sql(db, "SELECT count(*) FROM responses"), [[12]]);
        assert.deepEqual(sql(db, "SELECT attention_passed, age FROM assignments"), [[1, "45"]]);
        assert.deepEqual(errors.filter((e) => !e.includes("Failed to fetch")), []);
        await ctx.close();
      } finally {
        await server.kill("SIGTERM");
      }
    });

  test("acceptance: 3 complete, 1 abandons, SIGKILL and restart, the 5th gets the abandoned slot",
    { timeout: 300000 }, async () => {
      const db = path.join(tmp, "acceptance.db");
      const timeout = ["--timeout", "20s"];
      let server = await start_study_server(fixture, site, db, ["--prolific-code", CODE, ...timeout]);
      const who = (i) => ({ PROLIFIC_PID: hex24(0x100 + i), STUDY_ID: hex24(0xbb), SESSION_ID: hex24(0x200 + i) });
      const slots = [];
      try {
        for (let i = 1; i <= 3; ++i) slots.push((await take_part(server.origin, who(i), { end: "#prolific-ok" })).slot);
        assert.deepEqual(slots, [1, 2, 3]);
        const abandoned_at = Date.now();
        const fourth = await take_part(server.origin, who(4), { stop_after: 1 });
        assert.equal(fourth.slot, 4, "the slot nobody rated yet");
        const killed = await server.kill("SIGKILL");
        assert.equal(killed.signal, "SIGKILL");
        server = await start_study_server(fixture, site, db, ["--prolific-code", CODE, ...timeout]);
        // The fourth's slot returns to the pool once its session is older than the timeout.
        const wait = abandoned_at + 21000 - Date.now();
        if (wait > 0) await new Promise((r) => setTimeout(r, wait));
        const fifth = await take_part(server.origin, who(5), { end: "#prolific-ok" });
        assert.equal(fifth.slot, 4, "the abandoned slot went to the fifth participant");
        // The fourth comes back: told the session timed out, nothing more is asked or stored.
        const ctx = await new_context(browser);
        const page = await ctx.newPage();
        await page.goto(server.origin + "/?" + new URLSearchParams(who(4)));
        assert.match(await (await page.waitForSelector("#pdm-fatal")).textContent(), /timed out/);
        assert.equal(await page.$("video"), null);
        await ctx.close();
      } finally {
        await server.kill("SIGTERM");
      }
      // Labels from the database count exactly the four completed raters.
      const labels = read_labels(db, path.join(tmp, "acceptance-labels.csv"));
      assert.deepEqual(labels, expected_labels(fixture.slots, [1, 2, 3, 4], answers_for));
      const raters = sql(db, "SELECT count(DISTINCT participant) FROM assignments a WHERE NOT EXISTS " +
        "(SELECT 1 FROM exclusions e WHERE e.assignment_id = a.assignment_id)");
      assert.deepEqual(raters, [[4]]);
      // Nothing stored twice: one row per answered position, one response per item.
      assert.deepEqual(sql(db, "SELECT count(*), count(DISTINCT assignment_id || ':' || position) FROM positions"), [[13, 13]]);
      assert.deepEqual(sql(db, "SELECT count(*) FROM responses"), [[13 * 4]]);
    });
});
