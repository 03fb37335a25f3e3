// The requester's MTurk files of a study site: the batch input CSV, a project layout and an
// ExternalQuestion. Field names posted are those of docs/formats.md "MTurk answers".
#include <string>
#include <string_view>

#include "pdm/common/csv.h"
#include "site_internal.h"

namespace pdm::study::site_detail {

std::string batch_input_csv(const Plan& plan) {
  std::string out = "slot,scenario,videos\n";
  for (const auto& s : plan.slots) {
    std::string videos;
    for (const auto& v : s.videos)
      videos += (videos.empty() ? "" : ";") + v;
    out += std::to_string(s.slot) + "," + csv_escape(s.scenario) + "," + csv_escape(videos) + "\n";
  }
  return out;
}

namespace {

// MTurk replaces ${name} anywhere in a layout with the batch CSV's column, so the script below
// must not use JavaScript template literals.
constexpr std::string_view kLayoutHead =
    R"(<!-- pdmkit perception study: MTurk requester-website project layout (written by `pdm study site`).
     Paste it into the project's "Design Layout" in source view; create the batch from
     mturk/batch_input.csv (columns slot, scenario, videos; MaxAssignments 1 per row). MTurk fills
     ${slot} below. The study page runs in the frame and sends its answers here; this layout puts
     them into MTurk's form as the fields of docs/formats.md "MTurk answers" (r<k>_video,
     r<k>_submissive, r<k>_withdrawn, r<k>_dominant, r<k>_confident, r<k>_plays, attention_passed,
     attention_response, age, gender, slot), which come back as Answer.* columns.
     Try it in the requester sandbox before a live batch. -->
<div id="pdmkit-study" data-slot="${slot}" data-scenario="${scenario}" data-videos="${videos}">
  <p id="pdmkit-status" style="font-weight:bold"></p>
  <iframe id="pdmkit-frame" title="Study" allow="autoplay; fullscreen"
          style="width:100%;height:1000px;border:0"></iframe>
</div>
<script>
(function () {
  "use strict";
  var SITE_URL = )";

constexpr std::string_view kLayoutTail = R"(;
  var root = document.getElementById("pdmkit-study");
  var here = new URLSearchParams(window.location.search);
  var site = new URL(SITE_URL, window.location.href);
  var query = new URLSearchParams(site.search);
  query.set("mode", "mturk");
  query.set("submit", "parent");
  query.set("slot", root.getAttribute("data-slot"));
  ["assignmentId", "hitId", "workerId", "turkSubmitTo"].forEach(function (key) {
    if (here.get(key) !== null) query.set(key, here.get(key));
  });
  site.search = query.toString();
  document.getElementById("pdmkit-frame").src = site.toString();

  var submitted = false;
  window.addEventListener("message", function (event) {
    var msg = event.data;
    if (event.origin !== site.origin || submitted) return;
    if (!msg || msg.type !== "pdmkit-mturk-answers" || typeof msg.fields !== "object") return;
    submitted = true;
    // MTurk's own form when the layout sits inside one; otherwise post like an ExternalQuestion.
    var form = document.getElementById("mturk_form") || root.closest("form");
    if (!form) {
      form = document.createElement("form");
      form.method = "POST";
      form.action = (here.get("turkSubmitTo") || "https://www.mturk.com").replace(/\/+$/, "") +
                    "/mturk/externalSubmit";
      document.body.appendChild(form);
    }
    function set_field(name, value) {
      var input = null;
      for (var i = 0; i < form.elements.length; ++i)
        if (form.elements[i].name === name) input = form.elements[i];
      if (!input) {
        input = document.createElement("input");
        input.type = "hidden";
        input.name = name;
        form.appendChild(input);
      }
      input.value = value;
    }
    if (here.get("assignmentId")) set_field("assignmentId", here.get("assignmentId"));
    Object.keys(msg.fields).forEach(function (name) {
      if (/^[A-Za-z0-9_]+$/.test(name)) set_field(name, String(msg.fields[name]));
    });
    document.getElementById("pdmkit-status").textContent = "Submitting your answers...";
    form.submit();
  });
})();
</script>
)";

std::string with_query(std::string_view url, std::string_view query) {
  const bool has_query = url.find('?') != std::string_view::npos;
  return std::string(url) + (has_query ? "&" : "?") + std::string(query);
}

}  // namespace

std::string mturk_layout_html(std::string_view site_url) {
  return std::string(kLayoutHead) + script_safe_json_string(site_url) + std::string(kLayoutTail);
}

std::string external_question_xml(std::string_view site_url) {
  std::string out = R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- pdmkit perception study: ExternalQuestion for HITs created through the MTurk API, one HIT
     per plan slot: set slot= to the HIT's slot (mturk/batch_input.csv lists them). MTurk appends
     assignmentId, hitId, turkSubmitTo and workerId; the page posts the fields of docs/formats.md
     "MTurk answers" to turkSubmitTo/mturk/externalSubmit. FrameHeight 0 fits the worker's window.
     API HITs are read back with ListAssignmentsForHIT (QuestionFormAnswers XML), not as a batch
     results CSV; use mturk/layout.html for a requester-website batch. -->
<ExternalQuestion xmlns="http://mechanicalturk.amazonaws.com/AWSMechanicalTurkDataSchemas/2006-07-14/ExternalQuestion.xsd">
  <ExternalURL>)";
  out += escape_html(with_query(site_url, "mode=mturk&slot=1"));
  out += R"(</ExternalURL>
  <FrameHeight>0</FrameHeight>
</ExternalQuestion>
)";
  return out;
}

}  // namespace pdm::study::site_detail
