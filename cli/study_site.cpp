// pdm study site: builds the static web perception study (jsPsych) from a stimulus set and a plan.
#include <cstdio>
#include <memory>
#include <string>

#include "options.h"
#include "pdm/common/error.h"
#include "pdm/study/site.h"
#include "verbs.h"

namespace pdm::cli {

namespace {

/// The site's options; the paths, the mode and the attention check as the command line gives
/// them (defaults: the options').
struct SiteArgs {
  study::SiteOptions options;
  std::string set_dir, plan, out, web_dir, consent, instructions, attention;
  std::string mode_default{study::to_string(options.mode_default)};
};

void run_site(const SiteArgs& a) {
  study::SiteOptions o = a.options;
  o.set_dir = a.set_dir;
  o.plan_path = a.plan;
  o.out_dir = a.out;
  o.web_dir = a.web_dir;
  const auto mode = study::parse_site_mode(a.mode_default);
  if (!mode)
    throw InputError("", 0, "--mode-default",
                     "expected mturk, prolific or local, got \"" + a.mode_default + "\"");
  o.mode_default = *mode;
  if (!a.attention.empty()) o.attention = study::parse_attention_check(a.attention);
  o.consent_html = a.consent;
  o.instructions_html = a.instructions;

  const study::SiteSummary s = study::build_site(o);
  std::printf("study site: %s (%d slots, %d videos, %.1f MB, %d hard-linked; default mode %s)\n",
              s.out_dir.string().c_str(), s.slots, s.videos,
              static_cast<double>(s.media_bytes) / 1e6, s.hard_linked, a.mode_default.c_str());
  std::string libs;
  for (const auto& l : s.libraries)
    libs += (libs.empty() ? "" : ", ") + l;
  std::printf("libraries: %s\n", libs.c_str());
  for (const auto& w : s.warnings)
    std::printf("warning: %s\n", w.c_str());
}

}  // namespace

void register_study_site(CLI::App& study) {
  auto [cmd, args] = add_verb<SiteArgs>(study, "site", run_site);
  add_set_argument(cmd, args.set_dir);
  add_plan_option(cmd, args.plan);
  cmd->add_option("-o,--output", args.out, "site folder to write (an older site is replaced)")
      ->required();
  cmd->add_option("--mode-default", args.mode_default,
                  "mode when the URL names none: mturk, prolific or local")
      ->check(CLI::IsMember({"mturk", "prolific", "local"}))
      ->capture_default_str();
  cmd->add_option("--prolific-code", args.options.prolific_code,
                  "Prolific completion code (redirect to app.prolific.com ...?cc=CODE)");
  cmd->add_option("--attention", args.attention,
                  "attention check as \"text|expected answer\" (answer 1-5 or a scale label: "
                  "asked as a Likert row; otherwise a text field); default: choose \"Agree\"");
  cmd->add_option("--data-url", args.options.data_url,
                  "static Prolific mode: POST the site export JSON here before the redirect "
                  "(https); not needed with `pdm study serve`");
  cmd->add_option("--site-url", args.options.site_url,
                  "public https address of index.html, used in mturk/layout.html and "
                  "mturk/external_question.xml (default: a placeholder)");
  cmd->add_option("--consent", args.consent, "HTML fragment file for the consent page");
  cmd->add_option("--instructions", args.instructions,
                  "HTML fragment file for the instructions page after consent (default: "
                  "pdmkit's explanation of the reference and question views)");
  cmd->add_option("--practice", args.options.practice_video,
                  "question video id of the set shown once as a practice screen (not stored)");
  cmd->add_option("--title", args.options.title, "page title")->capture_default_str();
  cmd->add_option("--web-dir", args.web_dir,
                  "pdmkit's web/ folder with site/ and node_modules/ (default: $PDM_WEB_DIR, "
                  "then the source tree's web/)");
  cmd->add_flag("--copy-media", args.options.copy_media,
                "copy the videos instead of hard-linking them when possible");
}

}  // namespace pdm::cli
