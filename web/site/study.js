// pdmkit perception study page (jsPsych 8). The configuration (slots of the study plan, video
// files, rating items, attention check, mode settings) is embedded in index.html by
// `pdm study site`; the same JSON is in study.json. Formats: docs/formats.md ("Site export",
// "MTurk answers"); how to run a study: docs/study-site.md.
(function () {
  "use strict";

  const MODES = ["mturk", "prolific", "local"];
  const EXPORT_FORMAT = "pdmkit-site-export";
  const EXPORT_VERSION = 1;

  let config = null;
  try {
    config = JSON.parse(document.getElementById("pdm-study").textContent);
  } catch (e) {
    fatal("The study configuration in this page is unreadable (" + e.message + ").");
    return;
  }
  const params = new URLSearchParams(window.location.search);
  main();

  function main() {
    const mode = choose_mode();
    if (!mode) return;
    if (mode === "local" && !param("participant")) {
      ask_participant((pid) => start(mode, pid));
      return;
    }
    start(mode, param("participant"));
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

  function start(mode, local_participant) {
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
    window.pdmkit = { mode: ctx.mode, slot: ctx.slot ? ctx.slot.slot : null, preview: ctx.preview };
    if (ctx.preview) {
      jsPsych.run([preview_trial()]);
      return;
    }
    jsPsych.data.addProperties({
      pdm_mode: ctx.mode,
      participant: ctx.participant,
      slot: ctx.slot.slot,
      scenario: ctx.slot.scenario,
    });
    jsPsych.run(build_timeline(jsPsych, ctx));
  }

  // Who is taking part, and which plan slot they get.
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
    const slot = choose_slot(ctx.participant);
    if (slot.error) return { error: slot.error };
    ctx.slot = slot;
    return ctx;
  }

  // ?slot= (MTurk: the project layout passes ${slot}) or, without it, a deterministic choice from
  // the participant id (FNV-1a 32-bit of its UTF-8 bytes, modulo the number of slots).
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

  function build_timeline(jsPsych, ctx) {
    const slot = ctx.slot;
    const reference = config.references[slot.scenario];
    const files = [reference].concat(slot.videos.map((id) => config.videos[id]));
    const timeline = [
      {
        type: jsPsychPreload,
        video: files,
        show_progress_bar: true,
        message: "<p>Loading the videos…</p>",
        continue_after_error: false,
        max_load_time: 180000,
        error_message:
          "<p>The videos could not be loaded. Please check your connection and reload the page.</p>",
      },
      consent_trial(),
    ];
    const n = slot.videos.length;
    const attention_after = Math.max(1, Math.floor(n / 2));
    slot.videos.forEach((video_id, i) => {
      timeline.push(rating_trial(jsPsych, ctx, i + 1, n, video_id, reference));
      if (i + 1 === attention_after) timeline.push(attention_trial());
    });
    timeline.push(demographics_trial());
    return timeline;
  }

  function consent_trial() {
    return {
      type: jsPsychHtmlButtonResponse,
      stimulus: '<div class="pdm-text">' + config.texts.consent_html + "</div>",
      choices: [config.texts.start_label],
      data: { pdm_role: "consent" },
    };
  }

  // MTurk preview: the worker sees what the task is but cannot start before accepting the HIT.
  function preview_trial() {
    return {
      type: jsPsychHtmlButtonResponse,
      stimulus:
        '<div class="pdm-text">' + config.texts.consent_html + "</div>" +
        '<p class="pdm-preview-note" id="pdm-preview-note">This is a preview. Accept the HIT to start.</p>',
      choices: [config.texts.start_label],
      button_html: (choice) => '<button class="jspsych-btn" id="pdm-start" disabled>' + choice + "</button>",
      data: { pdm_role: "preview" },
    };
  }

  function rating_trial(jsPsych, ctx, position, n, video_id, reference) {
    const counts = { plays: 0, ended: 0, reference_plays: 0 };
    const question = config.videos[video_id];
    return {
      type: jsPsychSurveyLikert,
      preamble:
        '<p class="pdm-count">Video ' + position + " of " + n + "</p>" +
        '<div class="pdm-pair">' +
        video_html("pdm-reference", "Reference video", reference) +
        video_html("pdm-question", "Question video", question) +
        "</div>" +
        '<p class="pdm-replay"><button type="button" class="jspsych-btn" id="pdm-play-both">' +
        "Play both from the start</button></p>" +
        '<p class="pdm-ask">' + config.texts.rating_prompt_html + "</p>",
      questions: config.items.map((item) => ({
        prompt: escape_html(item.label),
        name: item.name,
        labels: config.scale.labels,
        required: true,
      })),
      scale_width: 640,
      button_label: "Continue",
      data: { pdm_role: "rating", position: position, video: video_id },
      on_load: () => attach_videos(jsPsych, counts),
      on_finish: (data) => {
        data.plays = counts.plays;
        data.ended = counts.ended;
        data.reference_plays = counts.reference_plays;
        // jsPsych reports the 0-based label index; the study's scale is 1..5.
        data.ratings = {};
        for (const item of config.items) data.ratings[item.name] = data.response[item.name] + 1;
      },
    };
  }

  function video_html(id, caption, src) {
    return (
      '<figure class="pdm-video"><figcaption>' + caption + "</figcaption>" +
      '<video id="' + id + '" data-src="' + escape_html(src) + '" controls muted playsinline ' +
      'preload="auto"></video></figure>'
    );
  }

  // Plays are counted when the question video starts from its beginning (first start, or a
  // replay after it ended or was rewound); pausing and resuming is not a new play.
  function attach_videos(jsPsych, counts) {
    const ref = document.getElementById("pdm-reference");
    const q = document.getElementById("pdm-question");
    for (const v of [ref, q]) {
      const src = v.dataset.src;
      v.src = jsPsych.pluginAPI.getVideoBuffer(src) || src;
    }
    const is_start = (v) => v.currentTime < 0.25 || v.dataset.ended === "1";
    q.addEventListener("play", () => {
      if (is_start(q)) counts.plays += 1;
      q.dataset.ended = "0";
    });
    q.addEventListener("ended", () => {
      counts.ended += 1;
      q.dataset.ended = "1";
    });
    ref.addEventListener("play", () => {
      if (is_start(ref)) counts.reference_plays += 1;
      ref.dataset.ended = "0";
    });
    ref.addEventListener("ended", () => (ref.dataset.ended = "1"));
    document.getElementById("pdm-play-both").addEventListener("click", () => {
      for (const v of [ref, q]) {
        v.pause();
        v.currentTime = 0;
        v.dataset.ended = "1";
      }
      for (const v of [ref, q]) v.play().catch(() => {});
    });
    // Muted autoplay is allowed by browsers; both clips start together once.
    for (const v of [ref, q]) v.play().catch(() => {});
  }

  function attention_trial() {
    const a = config.attention;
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
        },
      };
    }
    return {
      type: jsPsychSurveyHtmlForm,
      html:
        '<p class="pdm-ask"><label for="pdm-attention">' + escape_html(a.text) + "</label></p>" +
        '<p><input type="text" id="pdm-attention" name="attention" required autocomplete="off"></p>',
      button_label: "Continue",
      data: { pdm_role: "attention" },
      on_finish: (data) => {
        data.attention_response = data.response.attention;
        data.attention_passed = same_answer(data.attention_response, a.expected);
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
      r.plays = t.plays;
      return r;
    });
    const att = data.filter({ pdm_role: "attention" }).values()[0];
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
      attention: { passed: att.attention_passed, response: att.attention_response },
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
      f[k + "plays"] = String(r.plays);
    }
    f.attention_passed = exp.attention.passed ? "1" : "0";
    f.attention_response = String(exp.attention.response);
    f.age = String(exp.demographics.age);
    f.gender = String(exp.demographics.gender);
    f.slot = String(exp.slot);
    return f;
  }

  function finish(jsPsych, ctx) {
    if (!ctx || ctx.preview || ctx.error) return;
    const exp = build_export(jsPsych, ctx);
    window.pdmkit.export = exp;
    if (ctx.mode === "mturk") finish_mturk(ctx, exp);
    else if (ctx.mode === "prolific") finish_prolific(exp);
    else finish_local(exp);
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
    const url = config.prolific.completion_url + encodeURIComponent(code);
    show_end('<p id="pdm-status">Thank you! Returning you to Prolific…</p>' +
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

  function finish_local(exp) {
    const text = JSON.stringify(exp, null, 2);
    const name = "pdmkit-" + (exp.participant || "participant").replace(/[^A-Za-z0-9_.-]/g, "_") +
                 "-slot" + exp.slot + ".json";
    const url = URL.createObjectURL(new Blob([text], { type: "application/json" }));
    show_end(
      "<p>Thank you! The session is complete.</p>" +
      '<p><a id="pdm-download" download="' + escape_html(name) + '" href="' + url + '">Save the data (' +
      escape_html(name) + ")</a></p>" +
      '<pre id="pdm-export" class="pdm-export"></pre>');
    document.getElementById("pdm-export").textContent = text;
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

  function fatal(message) {
    document.body.innerHTML = '<div class="pdm-text pdm-fatal" id="pdm-fatal"><p>' + escape_html(message) +
                              "</p><p>Please contact the researcher.</p></div>";
  }

  function ask_participant(done) {
    document.body.innerHTML =
      '<form class="pdm-text" id="pdm-participant-form">' +
      "<p>Experimenter: enter the participant id to start the session.</p>" +
      '<p><label for="pdm-participant">Participant id</label> ' +
      '<input id="pdm-participant" name="participant" required autocomplete="off" pattern="\\S+"></p>' +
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
