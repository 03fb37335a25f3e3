#pragma once
// The web perception study (`pdm study site`): a static site built from a stimulus set and a
// study plan. It runs jsPsych's browser builds (copied from web/node_modules, never from a CDN)
// and needs no network once built. How researchers use it: docs/study-site.md; the answers it
// posts and exports: docs/formats.md ("MTurk answers", "Site export").
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdm::study {

/// Where a session's answers go: MTurk's externalSubmit, Prolific (data URL + completion
/// redirect), or a JSON file saved in the lab.
enum class SiteMode { mturk, prolific, local };

std::string_view to_string(SiteMode mode);
/// "mturk" | "prolific" | "local", or nullopt.
std::optional<SiteMode> parse_site_mode(std::string_view text);

/// An instructed-response check. When `expected` is one of the five scale labels (or 1..5) the
/// page asks it as one Likert row; otherwise as a text field compared case- and
/// space-insensitively.
struct AttentionCheck {
  std::string text;      ///< shown to the participant (plain text)
  std::string expected;  ///< the answer that passes
};

/// Parses "text|expected answer" (split at the last '|'); throws InputError naming `field`.
AttentionCheck parse_attention_check(std::string_view spec, std::string_view field = "--attention");
/// The check used when the researcher gives none.
AttentionCheck default_attention_check();

/// The five labels of the rating scale, value 1..5 in this order.
const std::vector<std::string>& likert_labels();

struct SiteOptions {
  std::filesystem::path set_dir;    ///< stimulus set folder holding manifest.json and the videos
  std::filesystem::path plan_path;  ///< plan.csv (docs/formats.md "Study plan")
  std::filesystem::path out_dir;    ///< site folder to create (replaced if it is an older site)
  /// Folder with site/{index.html,study.js,style.css} and node_modules/; empty: $PDM_WEB_DIR,
  /// then the source tree's web/.
  std::filesystem::path web_dir;
  SiteMode mode_default = SiteMode::local;  ///< mode when the URL names none
  std::string prolific_code;                ///< Prolific completion code (letters and digits)
  AttentionCheck attention = default_attention_check();
  std::string data_url;  ///< Prolific: the export JSON is POSTed here before the redirect
  /// The site's public index.html address, written into mturk/layout.html and
  /// mturk/external_question.xml; empty: a placeholder to edit.
  std::string site_url;
  std::filesystem::path consent_html;  ///< HTML fragment for the consent page; empty: default
  /// HTML fragment for the instructions page shown after consent (what the reference and the
  /// question view are, how to rate); empty: pdmkit's explanation.
  std::filesystem::path instructions_html;
  /// A question video of the stimulus set shown once, before the study, as a practice screen
  /// whose answer is not used; empty: no practice screen.
  std::string practice_video;
  std::string title = "Walking behaviour study";
  bool copy_media = false;  ///< copy videos even when a hard link would do
};

struct SiteSummary {
  std::filesystem::path out_dir;
  int slots = 0;                       ///< participant slots in the plan
  int videos = 0;                      ///< media files (question + reference videos used)
  int hard_linked = 0;                 ///< of those, hard links to the set's files
  std::uintmax_t media_bytes = 0;      ///< total size of the media files
  std::vector<std::string> libraries;  ///< "jspsych 8.3.0", ...
  std::vector<std::string> warnings;   ///< things the researcher should fix before going live
};

/// Builds the site into a temporary folder beside `out_dir` and renames it into place. Throws
/// InputError for bad inputs (naming file, line and field) and RuntimeError for I/O failures.
/// Same inputs give byte-identical files (no dates, no randomness).
SiteSummary build_site(const SiteOptions& options);

/// The web folder build_site would use for `requested` (see SiteOptions::web_dir).
std::filesystem::path resolve_web_dir(const std::filesystem::path& requested);

}  // namespace pdm::study
