// pdmkit perception study page (jsPsych 8). The configuration (slots of the study plan, video
// files, rating items, attention check, texts) is embedded in index.html by `pdm study site`;
// the same JSON is in study.json. The page runs in two ways:
// - served by `pdm study serve` (it answers GET api/config): the server gives the slot, every
//   answer is posted as it is given, the completion is posted and the server says where to go;
// - as a static site: the slot comes from the address or the participant id and the answers are
//   sent at the end (MTurk form post, Prolific --data-url, lab download).
// Formats: docs/formats.md ("Site export", "MTurk answers"); HTTP API: docs/study-server.md;
// how to run a study: docs/study-site.md, docs/running-a-study.md.
(function () {
  "use strict";

  const MODES = ["mturk", "prolific", "local"];
  const EXPORT_FORMAT = "pdmkit-site-export";
  const EXPORT_VERSION = 1;
  // The question videos are the renderer's composites: reference view left, question view right.
  const DEFAULT_ASPECT = 32 / 9;

  let config = null;
  try {
    config = JSON.parse(document.getElementById("pdm-study").textContent);
  } catch (e) {
    fatal("The study configuration in this page is unreadable (" + e.message + ").");
    return;
  }
  const params = new URLSearchParams(window.location.search);
  window.pdmkit = { server: false, saved: 0 };
  main();

  async function main() {
    const mode = choose_mode();
    if (!mode) return;
    const server = await detect_server();
    window.pdmkit.server = server;
    if (mode === "local" && !param("participant")) {
      ask_participant((pid) => start(mode, pid, server));
      return;
    }
    start(mode, param("participant"), server);
  }

  // ?mode= wins; otherwise the platform's own URL parameters tell; otherwise the build default.
  function choose_mode() {
    const requested = param("mode");
    if (requested) {
      if (!MODES.includes(requested)) {
        fatal("Unknown mode '" + requested + "' in the address (expected mturk, prolific or local).");
        return null;
      }
      return requested;
    }
    if (param("assignmentId")) return "mturk";
    if (param("PROLIFIC_PID")) return "prolific";
    return config.mode_default;
  }

  // `pdm study serve` answers GET api/config (relative: the page may sit under a proxy prefix);
  // a static host answers 404 and file:// fails, both mean "no server".
  async function detect_server() {
    if (window.location.protocol === "file:") return false;
    const abort = new AbortController();
    const timer = setTimeout(() => abort.abort(), 5000);
    try {
      const res = await fetch("api/config", { cache: "no-store", signal: abort.signal });
      if (!res.ok) return false;
      const body = await res.json();
      return body && body.server === true;
    } catch (e) {
      return false;
    } finally {
      clearTimeout(timer);
    }
  }

  async function start(mode, local_participant, server) {
    let ctx = null;
    const jsPsych = initJsPsych({
      show_progress_bar: true,
      auto_update_progress_bar: true,
      on_finish: () => finish(jsPsych, ctx),
    });
    ctx = identify(mode, jsPsych, local_participant);
    if (ctx.error) {
      fatal(ctx.error);
      return;
    }
    ctx.server = server;
    window.pdmkit.mode = ctx.mode;
    window.pdmkit.preview = ctx.preview;
    if (ctx.preview) {
      jsPsych.run([preview_trial()]);
      return;
    }
    const placed = server ? await join_server(ctx) : choose_slot(ctx.participant);
    if (!placed) return;  // join_server has shown what happened
    if (placed.error) {
      fatal(placed.error);
      return;
    }
    clear_message();
    ctx.slot = placed;
    ctx.first_position = placed.first_position || 1;
    window.pdmkit.slot = ctx.slot.slot;
    jsPsych.data.addProperties({
      pdm_mode: ctx.mode,
      participant: ctx.participant,
      slot: ctx.slot.slot,
      scenario: ctx.slot.scenario,
    });
    jsPsych.run(build_timeline(jsPsych, ctx));
  }

  // Who is taking part (the platform's ids from the address).
  function identify(mode, jsPsych, local_participant) {
    const ctx = { mode, participant: "", study_id: "", session_id: "", preview: false, turk: null };
    if (mode === "mturk") {
      const turk = jsPsych.turk.turkInfo();
      ctx.turk = turk;
      ctx.preview = turk.previewMode;
      ctx.participant = turk.workerId || "";
      ctx.study_id = turk.hitId || "";
      ctx.session_id = turk.assignmentId || "";
      if (ctx.preview) return ctx;
      if (!ctx.participant || !ctx.session_id)
        return { error: "This page was opened without MTurk's workerId and assignmentId parameters." };
      if (!turk.turkSubmitTo && param("submit") !== "parent")
        return { error: "This page was opened without MTurk's turkSubmitTo parameter." };
    } else if (mode === "prolific") {
      ctx.participant = param("PROLIFIC_PID");
      ctx.study_id = param("STUDY_ID");
      ctx.session_id = param("SESSION_ID");
      if (!ctx.participant)
        return { error: "This page was opened without Prolific's PROLIFIC_PID parameter." };
    } else {
      ctx.participant = local_participant || "";
      ctx.study_id = param("study");
      ctx.session_id = param("session");
    }
    return ctx;
  }

  // Static site: ?slot= (MTurk: the project layout passes ${slot}) or, without it, a
  // deterministic choice from the participant id (FNV-1a 32-bit of its UTF-8 bytes, modulo the
  // number of slots).
  function choose_slot(participant) {
    const wanted = param("slot");
    if (wanted) {
      const found = config.slots.find((s) => String(s.slot) === wanted.trim());
      if (!found)
        return { error: "Slot " + wanted + " is not in this study's plan (" + config.slots.length + " slots)." };
      return found;
    }
    if (!participant) return { error: "No slot and no participant id in the address; cannot choose the videos." };
    return config.slots[fnv1a32(participant) % config.slots.length];
  }

  function fnv1a32(text) {
    let h = 0x811c9dc5;
    for (const byte of new TextEncoder().encode(text)) {
      h ^= byte;
      h = Math.imul(h, 0x01000193) >>> 0;
    }
    return h >>> 0;
  }

  // ---- the study server (docs/study-server.md) ----

  function platform_of(mode) {
    return mode === "local" ? "lab" : mode;
  }

  function token_key(ctx) {
    return "pdm-token:" + platform_of(ctx.mode) + ":" + ctx.participant;
  }

  function storage_get(key) {
    try {
      return window.localStorage.getItem(key) || "";
    } catch (e) {
      return "";
    }
  }

  function storage_set(key, value) {
    try {
      window.localStorage.setItem(key, value);
    } catch (e) {
      // private windows may refuse storage; a reload then resumes by session id only
    }
  }

  // POSTs JSON, retrying network failures, 429 and 5xx (except 503 "study full") with backoff.
  // Resolves {status, body}; the same bytes are sent on every attempt, so the server's
  // idempotency makes a retry after a lost answer harmless.
  async function post_json(path, payload, on_retry) {
    const body = JSON.stringify(payload);
    for (let attempt = 1; ; ++attempt) {
      let wait_ms = Math.min(1000 * 2 ** (attempt - 1), 15000);
      try {
        const res = await fetch(path, {
          method: "POST",
          headers: { "Content-Type": "application/json" },
          body: body,
          cache: "no-store",
        });
        let parsed = null;
        try {
          parsed = await res.json();
        } catch (e) {
          parsed = null;
        }
        const transient = res.status === 429 || (res.status >= 500 && res.status !== 503);
        if (!transient) return { status: res.status, body: parsed || {} };
        const after = Number(res.headers.get("Retry-After"));
        if (after > 0) wait_ms = Math.min(after * 1000, 60000);
      } catch (e) {
        // network failure: retry below
      }
      if (on_retry) on_retry(attempt);
      await new Promise((resolve) => setTimeout(resolve, wait_ms));
    }
  }

  function server_error_text(status, body) {
    const said = body && body.error ? " (" + body.error + ")" : "";
    if (status === 409) return "This study is already open in another browser or window" + said + ".";
    if (status === 410)
      return "Your session timed out and its videos were given to another participant" + said +
             ". Please return the study on your platform.";
    if (status === 503) return "All places in this study are taken at the moment. Please try again in a few minutes.";
    return "The study server refused the request: HTTP " + status + said + ".";
  }

  // Joins (or resumes) the study: the server chooses the slot and the next unanswered position.
  async function join_server(ctx) {
    show_message('<p id="pdm-status">Connecting to the study…</p>');
    const request = {
      platform: platform_of(ctx.mode),
      participant_id: ctx.participant,
      study_id: ctx.study_id,
      session_id: ctx.session_id,
      token: storage_get(token_key(ctx)),
    };
    const res = await post_json("api/session", request, (n) =>
      show_message('<p id="pdm-status">Connecting to the study… (attempt ' + (n + 1) + ")</p>"));
    if (res.status !== 200) {
      fatal(server_error_text(res.status, res.body));
      return null;
    }
    const s = res.body;
    ctx.token = s.token;
    window.pdmkit.token = s.token;
    storage_set(token_key(ctx), s.token);
    if (s.completed) {
      if (s.redirect) {
        go_to(s.redirect, "You have already completed this study. Returning you to Prolific…");
      } else {
        show_message('<p id="pdm-status">You have already completed this study. Thank you!</p>');
      }
      return null;
    }
    const videos = s.trials.map((t) => t.video);
    for (const v of videos)
      if (!config.videos[v]) return { error: "The server assigned video " + v + ", which this site does not have." };
    return { slot: s.slot, scenario: s.scenario, videos: videos, first_position: s.next_position };
  }

  // Answers leave in order, one at a time, each retried until the server has it on disk.
  const outbox = { queue: [], busy: false, failure: null, idle: [] };

  function send_answer(ctx, body) {
    outbox.queue.push(body);
    pump_outbox();
  }

  async function pump_outbox() {
    if (outbox.busy) return;
    outbox.busy = true;
    while (outbox.queue.length > 0 && !outbox.failure) {
      const res = await post_json("api/answer", outbox.queue[0]);
      if (res.status === 200 && res.body.stored) {
        outbox.queue.shift();
        window.pdmkit.saved += 1;
      } else {
        outbox.failure = server_error_text(res.status, res.body);
      }
    }
    outbox.busy = false;
    outbox.idle.splice(0).forEach((resolve) => resolve());
  }

  function outbox_drained() {
    if (!outbox.busy && (outbox.queue.length === 0 || outbox.failure)) return Promise.resolve();
    return new Promise((resolve) => outbox.idle.push(resolve));
  }

  // ---- the timeline ----

  function build_timeline(jsPsych, ctx) {
    const slot = ctx.slot;
    const n = slot.videos.length;
    const first = ctx.first_position;
    const attention_after = Math.max(1, Math.floor(n / 2));
    const files = slot.videos.slice(first - 1).map((id) => config.videos[id]);
    if (first === 1 && config.practice) files.unshift(config.practice.file);
    const timeline = [];
    if (files.length > 0)
      timeline.push({
        type: jsPsychPreload,
        video: files,
        show_progress_bar: true,
        message: "<p>Loading the videos…</p>",
        continue_after_error: false,
        max_load_time: 180000,
        error_message:
          "<p>The videos could not be loaded. Please check your connection and reload the page.</p>",
      });
    if (first === 1) {
      timeline.push(text_trial(config.texts.consent_html, config.texts.start_label, "consent"));
      timeline.push(text_trial(config.texts.instructions_html, config.texts.instructions_label, "instructions"));
      if (config.practice) {
        timeline.push(rating_trial(jsPsych, ctx, { practice: true, video: config.practice.video, file: config.practice.file }));
        timeline.push(text_trial(config.texts.after_practice_html, "Start the study", "practice-done"));
      }
    } else {
      const where = first <= n
        ? "You are continuing at video " + first + " of " + n + "."
        : "Every video is rated; a few questions remain.";
      timeline.push(text_trial("<p>Welcome back. " + where + "</p>", "Continue", "resume"));
    }
    const attention_missing = first > attention_after && !stored_attention(ctx);
    if (attention_missing) timeline.push(attention_trial(ctx));
    for (let position = first; position <= n; ++position) {
      const video = slot.videos[position - 1];
      timeline.push(rating_trial(jsPsych, ctx, { position, n, video, file: config.videos[video] }));
      if (position === attention_after) timeline.push(attention_trial(ctx));
    }
    timeline.push(demographics_trial());
    return timeline;
  }

  function text_trial(html, label, role) {
    return {
      type: jsPsychHtmlButtonResponse,
      stimulus: '<div class="pdm-text">' + html + "</div>",
      choices: [label],
      data: { pdm_role: role },
    };
  }

  // MTurk preview: the worker sees what the task is but cannot start before accepting the HIT.
  function preview_trial() {
    return {
      type: jsPsychHtmlButtonResponse,
      stimulus:
        '<div class="pdm-text">' + config.texts.consent_html + config.texts.instructions_html + "</div>" +
        '<p class="pdm-preview-note" id="pdm-preview-note">This is a preview. Accept the HIT to start.</p>',
      choices: [config.texts.start_label],
      button_html: (choice) => '<button class="jspsych-btn" id="pdm-start" disabled>' + choice + "</button>",
      data: { pdm_role: "preview" },
    };
  }

  // One screen: the composite video (reference view left, question view right: one element, so
  // both views play in sync by construction), sized to the window, and the four items as one
  // compact matrix below it, so video, items and Continue fit the window together.
  function rating_trial(jsPsych, ctx, t) {
    const viewing = new_viewing();
    const heading = t.practice
      ? '<span class="pdm-count">Practice screen (this answer is not used)</span>'
      : '<span class="pdm-count">Video ' + t.position + " of " + t.n + "</span>";
    let detach = null;
    return {
      type: jsPsychSurveyHtmlForm,
      preamble:
        '<div class="pdm-bar">' + heading +
        '<button type="button" class="jspsych-btn pdm-replay" id="pdm-play-both">Play again from the start</button>' +
        "</div>" +
        '<figure class="pdm-stage" id="pdm-stage">' +
        '<div class="pdm-captions"><span id="pdm-caption-reference">Reference</span>' +
        '<span id="pdm-caption-question">Question: rate the highlighted person here</span></div>' +
        '<video id="pdm-question" data-src="' + escape_html(t.file) + '" controls muted playsinline preload="auto"></video>' +
        "</figure>",
      html: '<p class="pdm-ask">' + config.texts.rating_prompt_html + "</p>" + matrix_html(),
      button_label: "Continue",
      data: t.practice
        ? { pdm_role: "practice", video: t.video }
        : { pdm_role: "rating", position: t.position, video: t.video },
      on_load: () => {
        detach = attach_video(jsPsych, viewing);
      },
      on_finish: (data) => {
        if (detach) detach();
        data.ratings = {};
        for (const item of config.items) data.ratings[item.name] = Number(data.response[item.name]);
        data.viewing = viewing_summary(viewing);
        data.plays = data.viewing.plays_started;
        if (!t.practice && ctx.server) {
          send_answer(ctx, {
            token: ctx.token,
            position: t.position,
            video: t.video,
            answers: data.ratings,
            viewing: data.viewing,
          });
        }
      },
    };
  }

  function matrix_html() {
    const labels = config.scale.labels;
    const values = config.scale.values;
    let head = '<tr><th class="pdm-item"></th>';
    labels.forEach((label, i) => {
      head += '<th scope="col">' + escape_html(label) + ' <span class="pdm-value">(' + values[i] + ")</span></th>";
    });
    head += "</tr>";
    let rows = "";
    for (const item of config.items) {
      rows += '<tr><th scope="row" class="pdm-item">' + escape_html(item.label) + "</th>";
      values.forEach((value, i) => {
        const id = "pdm-" + item.name + "-" + value;
        rows +=
          '<td><label class="pdm-cell" for="' + id + '"><input type="radio" required id="' + id +
          '" name="' + escape_html(item.name) + '" value="' + value + '" aria-label="' +
          escape_html(item.label + ": " + labels[i]) + '"></label></td>';
      });
      rows += "</tr>";
    }
    return '<table class="pdm-matrix" id="pdm-matrix"><thead>' + head + "</thead><tbody>" + rows + "</tbody></table>";
  }

  // ---- viewing data (docs/formats.md "Site export": viewing) ----

  function new_viewing() {
    return {
      plays_started: 0, plays_ended: 0, seeks: 0, duration_ms: 0,
      shown_at: 0, first_answer_at: 0, submitted_at: 0,
      autoplay_pending: false, own_seek: false,
    };
  }

  function viewing_summary(v) {
    const end = v.submitted_at || performance.now();
    return {
      plays_started: v.plays_started,
      plays_ended: v.plays_ended,
      time_on_screen_ms: Math.max(0, Math.round(end - v.shown_at)),
      response_time_ms: v.first_answer_at ? Math.max(0, Math.round(end - v.first_answer_at)) : 0,
      seeks: v.seeks,
      duration_ms: v.duration_ms,
    };
  }

  // Counts what the participant does with the video. A play counts when the participant starts
  // it from its beginning or after its end (their own replay; the muted autoplay and resuming a
  // pause do not count); an ended event is a play watched to the end; a seek is a `seeking`
  // event that the participant caused (not the rewind of a replay). Returns a function that
  // removes the window listeners.
  function attach_video(jsPsych, v) {
    v.shown_at = performance.now();
    const q = document.getElementById("pdm-question");
    const src = q.dataset.src;
    q.src = jsPsych.pluginAPI.getVideoBuffer(src) || src;
    q.dataset.ended = "0";
    const at_start = () => q.currentTime < 0.25 || q.dataset.ended === "1";
    q.addEventListener("play", () => {
      if (v.autoplay_pending) {
        v.autoplay_pending = false;
        return;
      }
      if (at_start()) v.plays_started += 1;
    });
    q.addEventListener("playing", () => (q.dataset.ended = "0"));
    q.addEventListener("ended", () => {
      v.plays_ended += 1;
      q.dataset.ended = "1";
    });
    q.addEventListener("seeking", () => {
      if (v.own_seek) {
        v.own_seek = false;
        return;
      }
      if (q.dataset.ended === "1" && q.currentTime < 0.25) return;  // a replay's rewind
      v.seeks += 1;
    });
    q.addEventListener("loadedmetadata", () => {
      if (Number.isFinite(q.duration)) v.duration_ms = Math.round(q.duration * 1000);
      fit_stage();
    });
    document.getElementById("pdm-play-both").addEventListener("click", () => {
      q.pause();
      if (q.currentTime !== 0) v.own_seek = true;
      q.currentTime = 0;
      v.autoplay_pending = false;  // the participant asked: this play counts
      q.play().catch(() => {});
    });
    const form = document.getElementById("jspsych-survey-html-form");
    form.addEventListener("change", () => {
      if (!v.first_answer_at) v.first_answer_at = performance.now();
    });
    form.addEventListener("submit", () => (v.submitted_at = performance.now()), { capture: true });
    fit_stage();
    if (document.fonts) document.fonts.ready.then(fit_stage);
    window.addEventListener("resize", fit_stage);
    // Muted autoplay is allowed by browsers; it is not a play the participant started.
    v.autoplay_pending = true;
    q.play().catch(() => (v.autoplay_pending = false));
    return () => window.removeEventListener("resize", fit_stage);
  }

  // Sizes the video as large as the window allows while everything else on the screen (heading,
  // items, Continue, progress bar) stays in view: the width is the window's, unless that would
  // push the rest below the fold, then the height left over decides.
  function fit_stage() {
    const q = document.getElementById("pdm-question");
    const stage = document.getElementById("pdm-stage");
    const content = document.querySelector(".jspsych-content");
    if (!q || !stage || !content) return;
    const aspect = q.videoWidth > 0 && q.videoHeight > 0 ? q.videoWidth / q.videoHeight : DEFAULT_ASPECT;
    const video_h = q.getBoundingClientRect().height;
    const rest = content.getBoundingClientRect().height - video_h;
    const bar = document.getElementById("jspsych-progressbar-container");
    const bar_h = bar ? bar.getBoundingClientRect().height : 0;
    const margin = 16;
    const max_w = document.documentElement.clientWidth - 2 * margin;
    const max_h = window.innerHeight - rest - bar_h - 2 * margin;
    const width = Math.max(160, Math.floor(Math.min(max_w, max_h * aspect)));
    const height = Math.floor(width / aspect);
    stage.style.width = width + "px";
    q.style.width = width + "px";
    q.style.height = height + "px";
  }

  // ---- attention check and demographics ----

  function attention_key(ctx) {
    return "pdm-attention:" + (ctx.token || "");
  }

  function stored_attention(ctx) {
    if (!ctx.server) return null;
    const text = storage_get(attention_key(ctx));
    if (!text) return null;
    try {
      return JSON.parse(text);
    } catch (e) {
      return null;
    }
  }

  function attention_trial(ctx) {
    const a = config.attention;
    const remember = (data) => {
      if (ctx.server)
        storage_set(attention_key(ctx), JSON.stringify({ passed: data.attention_passed, response: data.attention_response }));
    };
    if (a.kind === "likert") {
      return {
        type: jsPsychSurveyLikert,
        preamble: '<p class="pdm-ask">Please read this statement carefully.</p>',
        questions: [{ prompt: escape_html(a.text), name: "attention", labels: config.scale.labels, required: true }],
        scale_width: 640,
        button_label: "Continue",
        data: { pdm_role: "attention" },
        on_finish: (data) => {
          data.attention_response = config.scale.labels[data.response.attention];
          data.attention_passed = same_answer(data.attention_response, a.expected);
          remember(data);
        },
      };
    }
    return {
      type: jsPsychSurveyHtmlForm,
      html:
        '<p class="pdm-ask"><label for="pdm-attention">' + escape_html(a.text) + "</label></p>" +
        '<p><input type="text" id="pdm-attention" name="attention" required autocomplete="off" maxlength="200"></p>',
      button_label: "Continue",
      data: { pdm_role: "attention" },
      on_finish: (data) => {
        data.attention_response = data.response.attention;
        data.attention_passed = same_answer(data.attention_response, a.expected);
        remember(data);
      },
    };
  }

  function same_answer(given, expected) {
    const norm = (s) => String(s).trim().replace(/\s+/g, " ").toLowerCase();
    return norm(given) === norm(expected);
  }

  function demographics_trial() {
    const options = config.texts.gender_options
      .map((g) => '<option value="' + escape_html(g) + '">' + escape_html(g) + "</option>")
      .join("");
    return {
      type: jsPsychSurveyHtmlForm,
      preamble: '<p class="pdm-ask">Finally, a few questions about you.</p>',
      html:
        '<p><label for="pdm-gender">Gender</label> ' +
        '<select id="pdm-gender" name="gender" required><option value="" selected disabled>Choose…</option>' +
        options + "</select></p>" +
        '<p><label for="pdm-age">Age in years</label> ' +
        '<input id="pdm-age" name="age" type="number" min="18" max="120" step="1" required></p>',
      button_label: "Finish",
      data: { pdm_role: "demographics" },
    };
  }

  // ---- the end: build the export and send it to the mode's sink ----

  function build_export(jsPsych, ctx) {
    const data = jsPsych.data.get();
    const ratings = data.filter({ pdm_role: "rating" }).values().map((t) => {
      const r = { position: t.position, video: t.video };
      for (const item of config.items) r[item.name] = t.ratings[item.name];
      r.plays = t.viewing.plays_started;
      r.viewing = t.viewing;
      return r;
    });
    const att = data.filter({ pdm_role: "attention" }).values()[0] || stored_attention(ctx) || null;
    const demo = data.filter({ pdm_role: "demographics" }).values()[0];
    const age = Number(demo.response.age);
    return {
      format: EXPORT_FORMAT,
      format_version: EXPORT_VERSION,
      tool_version: config.tool_version,
      mode: ctx.mode,
      participant: ctx.participant,
      study_id: ctx.study_id,
      session_id: ctx.session_id,
      slot: ctx.slot.slot,
      scenario: ctx.slot.scenario,
      ratings: ratings,
      attention: att
        ? { passed: att.attention_passed !== undefined ? att.attention_passed : att.passed,
            response: att.attention_response !== undefined ? att.attention_response : att.response }
        : null,
      demographics: { age: Number.isInteger(age) ? age : demo.response.age, gender: demo.response.gender },
      jspsych: data.values(),
    };
  }

  // The flat answer fields of docs/formats.md ("MTurk answers"); MTurk prefixes them "Answer.".
  function mturk_fields(exp) {
    const f = {};
    for (const r of exp.ratings) {
      const k = "r" + r.position + "_";
      f[k + "video"] = r.video;
      for (const item of config.items) f[k + item.name] = String(r[item.name]);
      f[k + "plays"] = String(r.viewing.plays_started);
      f[k + "plays_ended"] = String(r.viewing.plays_ended);
      f[k + "time_on_screen_ms"] = String(r.viewing.time_on_screen_ms);
      f[k + "response_time_ms"] = String(r.viewing.response_time_ms);
      f[k + "seeks"] = String(r.viewing.seeks);
      f[k + "duration_ms"] = String(r.viewing.duration_ms);
    }
    f.attention_passed = exp.attention && exp.attention.passed ? "1" : "0";
    f.attention_response = exp.attention ? String(exp.attention.response) : "";
    f.age = String(exp.demographics.age);
    f.gender = String(exp.demographics.gender);
    f.slot = String(exp.slot);
    return f;
  }

  function finish(jsPsych, ctx) {
    if (!ctx || ctx.preview || ctx.error) return;
    const exp = build_export(jsPsych, ctx);
    window.pdmkit.export = exp;
    if (ctx.server) finish_server(ctx, exp);
    else if (ctx.mode === "mturk") finish_mturk(ctx, exp);
    else if (ctx.mode === "prolific") finish_prolific(exp);
    else finish_local(exp);
  }

  // Served: wait until every answer is on the server, post the completion, go where it says.
  async function finish_server(ctx, exp) {
    show_end('<p id="pdm-status">Saving your answers…</p>');
    await outbox_drained();
    if (outbox.failure) {
      show_end('<p id="pdm-status">' + escape_html(outbox.failure) + "</p><p>Please contact the researcher.</p>");
      return;
    }
    const res = await post_json("api/complete", {
      token: ctx.token,
      attention: exp.attention,
      demographics: exp.demographics,
    }, (n) => show_end('<p id="pdm-status">Saving your answers… (attempt ' + (n + 1) + ")</p>"));
    // A retried completion whose first answer was lost is answered 409 with completed: true.
    if (!res.body.completed || (res.status !== 200 && res.status !== 409)) {
      show_end('<p id="pdm-status">' + escape_html(server_error_text(res.status, res.body)) +
               "</p><p>Please contact the researcher.</p>");
      return;
    }
    window.pdmkit.completed = true;
    if (res.body.redirect) {
      go_to(res.body.redirect, "Thank you! Returning you to Prolific…");
    } else if (ctx.mode === "mturk") {
      finish_mturk(ctx, exp);
    } else {
      show_end('<p id="pdm-status">Thank you! The session is complete and your answers are saved.</p>' +
               "<p>Please tell the experimenter that you have finished.</p>");
    }
  }

  function finish_mturk(ctx, exp) {
    const fields = mturk_fields(exp);
    if (param("submit") === "parent") {
      // Inside the requester-site project layout (site/mturk/layout.html): the layout owns the
      // MTurk form and copies these fields into it.
      window.parent.postMessage({ type: "pdmkit-mturk-answers", fields: fields }, "*");
      show_end("<p>Thank you! Your answers are being submitted…</p>");
      return;
    }
    show_end("<p>Thank you! Submitting your answers to MTurk…</p>");
    const form = document.createElement("form");
    form.method = "POST";
    form.action = ctx.turk.turkSubmitTo.replace(/\/+$/, "") + "/mturk/externalSubmit";
    const add = (name, value) => {
      const input = document.createElement("input");
      input.type = "hidden";
      input.name = name;
      input.value = value;
      form.appendChild(input);
    };
    add("assignmentId", ctx.turk.assignmentId);
    for (const [name, value] of Object.entries(fields)) add(name, value);
    document.body.appendChild(form);
    form.submit();
  }

  async function finish_prolific(exp) {
    show_end('<p id="pdm-status">Saving your answers…</p>');
    if (config.data_url) {
      const saved = await upload(exp);
      if (!saved) {
        show_end(
          '<p id="pdm-status">Your answers could not be saved. Please check your connection and try again.</p>' +
          '<p><button class="jspsych-btn" id="pdm-retry">Try again</button></p>');
        document.getElementById("pdm-retry").addEventListener("click", () => finish_prolific(exp));
        return;
      }
    }
    const code = config.prolific.completion_code;
    if (!code) {
      show_end('<p id="pdm-status">Thank you! Please return to Prolific and tell the researcher that this study ' +
               "has no completion code configured.</p>");
      return;
    }
    go_to(config.prolific.completion_url + encodeURIComponent(code), "Thank you! Returning you to Prolific…");
  }

  function go_to(url, message) {
    show_end('<p id="pdm-status">' + escape_html(message) + "</p>" +
             '<p>If nothing happens, <a id="pdm-complete" href="' + escape_html(url) + '">click here</a>.</p>');
    window.location.assign(url);
  }

  async function upload(exp) {
    const body = JSON.stringify(exp);
    for (let attempt = 0; attempt < 3; ++attempt) {
      try {
        const res = await fetch(config.data_url, {
          method: "POST",
          headers: { "Content-Type": "application/json" },
          body: body,
        });
        if (res.ok) return true;
      } catch (e) {
        // network error: retry below
      }
      await new Promise((resolve) => setTimeout(resolve, 1000 * (attempt + 1)));
    }
    return false;
  }

  // Static lab mode: the browser saves the export for the experimenter; the participant sees a
  // thank-you page, not the data.
  function finish_local(exp) {
    const text = JSON.stringify(exp, null, 2);
    const name = "pdmkit-" + (exp.participant || "participant").replace(/[^A-Za-z0-9_.-]/g, "_") +
                 "-slot" + exp.slot + ".json";
    const url = URL.createObjectURL(new Blob([text], { type: "application/json" }));
    show_end(
      '<p id="pdm-status">Thank you! The session is complete.</p>' +
      "<p>Please tell the experimenter that you have finished.</p>" +
      '<p class="pdm-small">Experimenter: the data file <a id="pdm-download" download="' + escape_html(name) +
      '" href="' + url + '">' + escape_html(name) + "</a> was saved to the download folder.</p>");
    document.getElementById("pdm-download").click();
  }

  // ---- small helpers ----

  function param(name) {
    return params.get(name) || "";
  }

  function show_end(html) {
    const target = document.querySelector(".jspsych-content") || document.body;
    target.innerHTML = '<div class="pdm-text pdm-end" id="pdm-end">' + html + "</div>";
  }

  // A note shown before jsPsych has the screen (connecting, already completed).
  function show_message(html) {
    let box = document.getElementById("pdm-message");
    if (!box) {
      box = document.createElement("div");
      box.id = "pdm-message";
      box.className = "pdm-text";
      document.body.appendChild(box);
    }
    box.innerHTML = html;
  }

  function clear_message() {
    const box = document.getElementById("pdm-message");
    if (box) box.remove();
  }

  function fatal(message) {
    document.body.innerHTML = '<div class="pdm-text pdm-fatal" id="pdm-fatal"><p>' + escape_html(message) +
                              "</p><p>Please contact the researcher.</p></div>";
  }

  function ask_participant(done) {
    document.body.innerHTML =
      '<form class="pdm-text" id="pdm-participant-form">' +
      "<p>Experimenter: enter the participant id to start the session.</p>" +
      '<p><label for="pdm-participant">Participant id</label> ' +
      '<input id="pdm-participant" name="participant" required autocomplete="off" pattern="\\S+" maxlength="64"></p>' +
      '<p><button class="jspsych-btn" type="submit">Start</button></p></form>';
    document.getElementById("pdm-participant-form").addEventListener("submit", (e) => {
      e.preventDefault();
      const pid = document.getElementById("pdm-participant").value.trim();
      document.body.innerHTML = "";
      done(pid);
    });
  }

  function escape_html(text) {
    return String(text).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  }
})();
