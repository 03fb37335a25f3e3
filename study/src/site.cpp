// `pdm study site`: builds the static jsPsych study site from a stimulus set and a plan.
#include "pdm/study/site.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <system_error>

#include "pdm/common/enum_names.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/study/manifest.h"
#include "pdm/study/plan.h"
#include "site_internal.h"

#ifndef PDM_WEB_SOURCE_DIR
#define PDM_WEB_SOURCE_DIR ""
#endif

namespace pdm::study {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using namespace site_detail;

namespace {

constexpr std::string_view kSiteFormat = "pdmkit-study-site";
constexpr std::string_view kProlificCompleteUrl =
    "https://app.prolific.com/submissions/complete?cc=";

/// A browser build copied from web/node_modules into site/lib/.
struct LibraryFile {
  std::string_view package;
  std::string_view source;  ///< path inside the package
  std::string_view target;  ///< name under site/lib/
};

constexpr LibraryFile kLibraryFiles[] = {
    {"jspsych", "dist/index.browser.min.js", "jspsych.min.js"},
    {"jspsych", "css/jspsych.css", "jspsych.css"},
    {"@jspsych/plugin-preload", "dist/index.browser.min.js", "plugin-preload.min.js"},
    {"@jspsych/plugin-html-button-response", "dist/index.browser.min.js",
     "plugin-html-button-response.min.js"},
    {"@jspsych/plugin-survey-likert", "dist/index.browser.min.js", "plugin-survey-likert.min.js"},
    {"@jspsych/plugin-survey-html-form", "dist/index.browser.min.js",
     "plugin-survey-html-form.min.js"},
};

constexpr std::string_view kSiteSources[] = {"index.html", "study.js", "style.css"};

struct Item {
  std::string_view name, label;
};
constexpr Item kItems[] = {{"submissive", "Submissive"},
                           {"withdrawn", "Withdrawn"},
                           {"dominant", "Dominant"},
                           {"confident", "Confident"}};

constexpr std::string_view kDefaultConsent =
    "<h2>Walking behaviour study</h2>"
    "<p>In this study you will watch short computer-animated videos of people walking and say "
    "how you see one of them.</p>"
    "<p>The study takes about ten minutes. Your answers are stored without your name and used "
    "for research only. You may stop at any time by closing this page.</p>"
    "<p>By clicking the button below you confirm that you are at least 18 years old and agree to "
    "take part.</p>";

/// What a rating screen shows and what to rate; replaced only by --instructions.
constexpr std::string_view kDefaultInstructions =
    "<h2>How it works</h2>"
    "<p>Each screen shows one video with two views of the same scene, side by side, playing "
    "together:</p>"
    "<ul><li>the <strong>reference</strong> view (left half): the highlighted person walks in "
    "an ordinary way; this view is the same on every screen;</li>"
    "<li>the <strong>question</strong> view (right half): the same scene, with the highlighted "
    "person walking in their own way.</li></ul>"
    "<p>Watch both views; you may replay the video as often as you like. Then say how well each "
    "of four words (Submissive, Withdrawn, Dominant, Confident) describes the highlighted person "
    "in the question view, from <em>Strongly Disagree</em> to <em>Strongly Agree</em>.</p>";

constexpr std::string_view kAfterPractice =
    "<p>That was the practice screen; its answer is not used.</p>"
    "<p>The study starts now. Every screen works the same way.</p>";

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string dump_json(const Json& j, int indent, std::string_view field) {
  try {
    return j.dump(indent);
  } catch (const nlohmann::json::type_error&) {
    throw InputError("", 0, std::string(field), "text is not valid UTF-8");
  }
}

/// JSON for an HTML <script> element: '<', '>' and '&' only occur inside strings, where the
/// \u escapes mean the same characters, so "</script>" can never end the element early.
std::string script_safe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    if (c == '<')
      out += "\\u003c";
    else if (c == '>')
      out += "\\u003e";
    else if (c == '&')
      out += "\\u0026";
    else
      out += c;
  }
  return out;
}

bool starts_with_any(std::string_view s, std::initializer_list<std::string_view> prefixes) {
  return std::any_of(prefixes.begin(), prefixes.end(),
                     [&](std::string_view p) { return s.substr(0, p.size()) == p; });
}

/// https:// anywhere; http:// only on the local machine (tests, lab setups).
void check_url(std::string_view url, std::string_view field) {
  const bool ok =
      starts_with_any(url, {"https://", "http://127.0.0.1", "http://localhost", "http://[::1]"});
  const bool clean = std::none_of(url.begin(), url.end(), [](char c) {
    return std::isspace(static_cast<unsigned char>(c)) || c == '"' || c == '<' || c == '>';
  });
  if (!ok || !clean || url.size() < 10)
    throw InputError("", 0, std::string(field),
                     "expected an https:// URL without spaces or quotes (http:// only for "
                     "localhost), got \"" +
                         std::string(url) + "\"");
}

void check_prolific_code(std::string_view code) {
  const bool ok = code.size() <= 64 && std::all_of(code.begin(), code.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c));
                  });
  if (!ok)
    throw InputError("", 0, "--prolific-code",
                     "expected letters and digits only (Prolific's completion code), got \"" +
                         std::string(code) + "\"");
}

Json read_package_json(const fs::path& node_modules, std::string_view package) {
  const fs::path file = node_modules / std::string(package) / "package.json";
  if (!fs::exists(file))
    throw InputError(file.string(), 0, "",
                     "npm package " + std::string(package) + " is not installed; run `npm ci` in " +
                         node_modules.parent_path().string() + " (or pass --web-dir)");
  Json j = Json::parse(read_file(file), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("version") || !j["version"].is_string())
    throw InputError(file.string(), 0, "version", "expected an npm package.json with a version");
  return j;
}

/// Drops a trailing "//# sourceMappingURL=<CDN>" line so the site names no outside address.
std::string strip_source_map(std::string text) {
  const auto pos = text.rfind("\n//# sourceMappingURL=");
  if (pos != std::string::npos && text.find('\n', pos + 1) >= text.size() - 1) text.erase(pos + 1);
  return text;
}

std::string replace_marker(std::string text, std::string_view marker, std::string_view value,
                           const fs::path& file) {
  const auto pos = text.find(marker);
  if (pos == std::string::npos || text.find(marker, pos + 1) != std::string::npos)
    throw InputError(file.string(), 0, std::string(marker), "expected the marker exactly once");
  text.replace(pos, marker.size(), value);
  return text;
}

/// Removes a half-built site when the build fails.
class TempDir {
 public:
  explicit TempDir(fs::path path) : path_(std::move(path)) {
    std::error_code ec;
    fs::remove_all(path_, ec);
    fs::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    if (!released_) fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  void release() { released_ = true; }

 private:
  fs::path path_;
  bool released_ = false;
};

bool is_site_dir(const fs::path& dir) {
  const fs::path file = dir / "study.json";
  if (!fs::is_regular_file(file)) return false;
  Json j = Json::parse(read_file(file), nullptr, false);
  return j.is_object() && j.value("format", "") == kSiteFormat;
}

/// Puts the finished temp folder in place of `out`, which may only be empty or an older site.
void install_dir(TempDir& tmp, const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out)) {
    if (!fs::is_directory(out) || (!fs::is_empty(out) && !is_site_dir(out)))
      throw InputError(out.string(), 0, "-o",
                       "exists and is not a study site written by pdm; refusing to replace it");
    fs::path old =
        out.parent_path() / ("." + out.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::rename(out, old, ec);
    if (ec) throw RuntimeError("cannot move " + out.string() + " aside: " + ec.message());
    fs::rename(tmp.path(), out, ec);
    if (ec) {
      fs::rename(old, out);
      throw RuntimeError("cannot rename the new site into " + out.string() + ": " + ec.message());
    }
    tmp.release();
    fs::remove_all(old, ec);
    return;
  }
  fs::rename(tmp.path(), out, ec);
  if (ec)
    throw RuntimeError("cannot rename the new site into " + out.string() + ": " + ec.message());
  tmp.release();
}

struct MediaFile {
  std::string id;
  fs::path source;
  std::string target;  ///< "media/PT-03.mp4"
};

/// The media a plan needs: each slot's question videos and its scenario's reference video,
/// checked against the manifest (file present, SHA-256 when recorded).
std::vector<MediaFile> collect_media(const Manifest& manifest, const Plan& plan,
                                     const std::string& practice_video, const fs::path& set_dir,
                                     const fs::path& manifest_file,
                                     std::vector<std::string>& warnings) {
  std::set<std::string> ids;
  for (const auto& s : plan.slots) {
    ids.insert(reference_video_id(s.scenario));
    ids.insert(s.videos.begin(), s.videos.end());
  }
  if (!practice_video.empty()) {
    const ManifestEntry* e = manifest.find(practice_video);
    if (!e || e->role != VideoRole::question)
      throw InputError(manifest_file.string(), 0, "--practice",
                       "expected the id of a question video of the stimulus set, got \"" +
                           practice_video + "\"");
    ids.insert(practice_video);
  }
  std::vector<MediaFile> media;
  int unhashed = 0;
  for (const auto& id : ids) {
    const ManifestEntry* e = manifest.find(id);
    if (!e)
      throw InputError(manifest_file.string(), 0, "entries",
                       "no entry for video " + id + " that the plan uses");
    const std::string where = "entries (" + id + ").video";
    if (e->video.empty())
      throw InputError(manifest_file.string(), 0, where, "expected a video file path");
    const fs::path source = set_dir / e->video;
    if (!fs::is_regular_file(source))
      throw InputError(manifest_file.string(), 0, where,
                       "file " + source.string() + " not found (run `pdm stimuli build`)");
    if (e->video_sha256) {
      const std::string actual = sha256_file(source);
      if (actual != *e->video_sha256)
        throw InputError(
            manifest_file.string(), 0, "entries (" + id + ").video_sha256",
            source.string() + " has SHA-256 " + actual + ", the manifest says " + *e->video_sha256);
    } else {
      ++unhashed;
    }
    std::string ext = lower(source.extension().string());
    if (ext.empty()) ext = ".mp4";
    media.push_back({id, source, "media/" + id + ext});
  }
  if (unhashed > 0)
    warnings.push_back(std::to_string(unhashed) +
                       " videos have no video_sha256 in the manifest, so their files could not be "
                       "checked (was the set built with `pdm stimuli build`?)");
  return media;
}

Json texts_json(const SiteOptions& o, std::vector<std::string>& warnings) {
  Json t;
  if (o.consent_html.empty()) {
    t["consent_html"] = std::string(kDefaultConsent);
    warnings.push_back(
        "the consent page uses pdmkit's generic text; pass --consent with the "
        "text your ethics board approved");
  } else {
    t["consent_html"] = read_file(o.consent_html);
  }
  t["instructions_html"] = o.instructions_html.empty() ? std::string(kDefaultInstructions)
                                                       : read_file(o.instructions_html);
  t["instructions_label"] = "Start";
  t["after_practice_html"] = std::string(kAfterPractice);
  t["start_label"] = "I agree, start the study";
  t["rating_prompt_html"] =
      "The highlighted person in the <strong>question</strong> view (right) is:";
  t["gender_options"] = {"female", "male", "non-binary", "self-described / other",
                         "prefer not to say"};
  return t;
}

Json attention_json(const AttentionCheck& a) {
  Json j;
  j["text"] = a.text;
  const auto& labels = likert_labels();
  auto label = std::find_if(labels.begin(), labels.end(),
                            [&](const std::string& l) { return lower(l) == lower(a.expected); });
  if (label != labels.end()) {
    j["kind"] = "likert";
    j["expected"] = *label;
  } else {
    j["kind"] = "text";
    j["expected"] = a.expected;
  }
  return j;
}

Json config_json(const SiteOptions& o, const Plan& plan, const std::vector<MediaFile>& media,
                 const Json& libraries, const std::string& manifest_sha,
                 const std::string& plan_sha, std::vector<std::string>& warnings) {
  Json c;
  c["format"] = kSiteFormat;
  c["format_version"] = kFormatVersion;
  c["tool_version"] = std::string(version());
  c["title"] = o.title;
  c["mode_default"] = std::string(to_string(o.mode_default));
  c["manifest_sha256"] = manifest_sha;
  c["plan_sha256"] = plan_sha;
  c["scale"]["labels"] = likert_labels();
  c["scale"]["values"] = {1, 2, 3, 4, 5};
  c["items"] = Json::array();
  for (const auto& item : kItems)
    c["items"].push_back({{"name", item.name}, {"label", item.label}});
  c["attention"] = attention_json(o.attention);
  c["prolific"]["completion_code"] = o.prolific_code;
  c["prolific"]["completion_url"] = kProlificCompleteUrl;
  c["data_url"] = o.data_url;
  c["texts"] = texts_json(o, warnings);
  std::map<std::string, std::string> file_of;
  for (const auto& m : media)
    file_of[m.id] = m.target;
  Json refs = Json::object(), videos = Json::object();
  Json slots = Json::array();
  for (const auto& s : plan.slots) {
    refs[s.scenario] = file_of.at(reference_video_id(s.scenario));
    for (const auto& v : s.videos)
      videos[v] = file_of.at(v);
    slots.push_back({{"slot", s.slot}, {"scenario", s.scenario}, {"videos", s.videos}});
  }
  c["references"] = refs;
  c["videos"] = videos;
  if (o.practice_video.empty())
    c["practice"] = nullptr;
  else
    c["practice"] = {{"video", o.practice_video}, {"file", file_of.at(o.practice_video)}};
  c["slots"] = slots;
  c["libraries"] = libraries;
  return c;
}

/// Copies the browser builds into lib/ and returns {package: version}.
Json copy_libraries(const fs::path& web_dir, const fs::path& lib_dir,
                    std::vector<std::string>& warnings, std::vector<std::string>& names) {
  const fs::path node_modules = web_dir / "node_modules";
  Json pinned = Json::object();
  if (fs::exists(web_dir / "package.json")) {
    Json pkg = Json::parse(read_file(web_dir / "package.json"), nullptr, false);
    if (pkg.is_object() && pkg.contains("dependencies")) pinned = pkg["dependencies"];
  }
  Json versions = Json::object();
  std::string notice =
      "Browser builds copied by `pdm study site` from web/node_modules. Each is MIT-licensed; "
      "the licence text is at https://opensource.org/license/mit and in each package's "
      "repository.\n\n";
  for (const auto& f : kLibraryFiles) {
    const std::string pkg(f.package);
    if (!versions.contains(pkg)) {
      const Json meta = read_package_json(node_modules, f.package);
      const std::string v = meta["version"].get<std::string>();
      versions[pkg] = v;
      names.push_back(pkg + " " + v);
      if (pinned.contains(pkg) && pinned[pkg].is_string() && pinned[pkg].get<std::string>() != v)
        warnings.push_back(pkg + " " + v + " is installed but web/package.json pins " +
                           pinned[pkg].get<std::string>() + "; run `npm ci` in " +
                           web_dir.string());
      notice +=
          pkg + " " + v + " (licence: " + meta.value("license", "see package") + "; author: " +
          (meta.contains("author") && meta["author"].is_string() ? meta["author"].get<std::string>()
                                                                 : std::string("see package")) +
          ")\n";
    }
    const fs::path source = node_modules / pkg / std::string(f.source);
    if (!fs::is_regular_file(source))
      throw InputError(source.string(), 0, "",
                       "browser build missing; run `npm ci` in " + web_dir.string());
    write_file_atomic(lib_dir / std::string(f.target), strip_source_map(read_file(source)));
  }
  write_file_atomic(lib_dir / "NOTICE.txt", notice);
  return versions;
}

void place_media(const std::vector<MediaFile>& media, const fs::path& site, bool copy,
                 SiteSummary& summary) {
  fs::create_directories(site / "media");
  for (const auto& m : media) {
    const fs::path target = site / m.target;
    std::error_code ec;
    if (!copy) fs::create_hard_link(m.source, target, ec);
    if (copy || ec) {
      fs::copy_file(m.source, target, fs::copy_options::overwrite_existing, ec);
      if (ec)
        throw RuntimeError("cannot copy " + m.source.string() + " to " + target.string() + ": " +
                           ec.message());
    } else {
      ++summary.hard_linked;
    }
    summary.media_bytes += fs::file_size(target);
    ++summary.videos;
  }
}

void check_options(const SiteOptions& o, std::vector<std::string>& warnings) {
  if (!o.prolific_code.empty()) check_prolific_code(o.prolific_code);
  if (!o.data_url.empty()) check_url(o.data_url, "--data-url");
  if (!o.site_url.empty()) check_url(o.site_url, "--site-url");
  if (o.attention.text.empty() || o.attention.expected.empty())
    throw InputError("", 0, "--attention", "expected \"text|expected answer\"");
  if (!o.consent_html.empty() && !fs::is_regular_file(o.consent_html))
    throw InputError(o.consent_html.string(), 0, "--consent", "file not found");
  if (!o.instructions_html.empty() && !fs::is_regular_file(o.instructions_html))
    throw InputError(o.instructions_html.string(), 0, "--instructions", "file not found");
  if (o.mode_default == SiteMode::prolific && o.prolific_code.empty() && o.data_url.empty())
    warnings.push_back(
        "default mode is prolific without --prolific-code and --data-url: serve the site with "
        "`pdm study serve --prolific-code CODE`, else answers are stored nowhere and "
        "participants get no completion redirect");
  else if (o.mode_default == SiteMode::prolific && o.prolific_code.empty())
    warnings.push_back(
        "default mode is prolific but no --prolific-code is set: participants "
        "get no completion redirect");
  else if (o.mode_default == SiteMode::prolific && o.data_url.empty())
    warnings.push_back(
        "default mode is prolific but no --data-url is set: answers are not stored anywhere "
        "unless the site is served by `pdm study serve`");
  if (!o.prolific_code.empty())
    warnings.push_back(
        "--prolific-code puts the completion code into the public study.json and index.html; "
        "with `pdm study serve` give it to the server (--prolific-code there) instead");
  if (o.site_url.empty())
    warnings.push_back(
        "mturk/layout.html and mturk/external_question.xml use the placeholder "
        "address " +
        std::string(kPlaceholderSiteUrl) + "; pass --site-url");
}

}  // namespace

std::string site_detail::script_safe_json_string(std::string_view text) {
  return script_safe(dump_json(Json(std::string(text)), -1, "text"));
}

constexpr EnumNames<SiteMode, 3> kSiteModeNames{
    {{{SiteMode::mturk, "mturk"}, {SiteMode::prolific, "prolific"}, {SiteMode::local, "local"}}}};

std::string_view to_string(SiteMode mode) {
  return kSiteModeNames.name(mode);
}

std::optional<SiteMode> parse_site_mode(std::string_view text) {
  return kSiteModeNames.parse(text);
}

const std::vector<std::string>& likert_labels() {
  static const std::vector<std::string> labels{
      "Strongly Disagree", "Disagree", "Neither Agree nor Disagree", "Agree", "Strongly Agree"};
  return labels;
}

AttentionCheck parse_attention_check(std::string_view spec, std::string_view field) {
  const auto bar = spec.rfind('|');
  if (bar == std::string_view::npos)
    throw InputError("", 0, std::string(field),
                     "expected \"text|expected answer\", got \"" + std::string(spec) + "\"");
  AttentionCheck a{std::string(trim(spec.substr(0, bar))), std::string(trim(spec.substr(bar + 1)))};
  if (a.text.empty() || a.expected.empty())
    throw InputError("", 0, std::string(field),
                     "expected non-empty text and answer in \"text|expected answer\"");
  // "1".."5" name a scale point; the page asks such checks as a Likert row.
  if (const auto n = parse_int(a.expected); n && *n >= 1 && *n <= 5)
    a.expected = likert_labels()[static_cast<size_t>(*n - 1)];
  return a;
}

AttentionCheck default_attention_check() {
  return {"To show that you are reading the statements, please choose \"Agree\" here.", "Agree"};
}

fs::path resolve_web_dir(const fs::path& requested) {
  if (!requested.empty()) return requested;
  if (const char* env = std::getenv("PDM_WEB_DIR"); env && *env) return fs::path(env);
  return fs::path(PDM_WEB_SOURCE_DIR);
}

SiteSummary build_site(const SiteOptions& o) {
  SiteSummary summary;
  check_options(o, summary.warnings);
  const fs::path web_dir = resolve_web_dir(o.web_dir);
  if (web_dir.empty() || !fs::is_regular_file(web_dir / "site" / "index.html"))
    throw InputError(web_dir.string(), 0, "--web-dir",
                     "expected pdmkit's web/ folder (site/index.html and node_modules/)");
  const fs::path manifest_file =
      fs::is_directory(o.set_dir) ? o.set_dir / "manifest.json" : o.set_dir;
  const fs::path set_dir = manifest_file.parent_path();
  const Manifest manifest = read_manifest(manifest_file);
  const Plan plan = read_plan(o.plan_path, manifest);
  if (plan.slots.empty()) throw InputError(o.plan_path.string(), 0, "", "the plan has no slots");
  const std::vector<MediaFile> media =
      collect_media(manifest, plan, o.practice_video, set_dir, manifest_file, summary.warnings);

  fs::path out = o.out_dir;
  if (out.filename().empty()) out = out.parent_path();  // "site/" -> "site"
  if (out.empty()) throw InputError("", 0, "-o", "expected an output folder");
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  ensure_writable_directory(parent);
  TempDir tmp(parent / ("." + out.filename().string() + ".tmp-" + std::to_string(::getpid())));

  const Json libraries =
      copy_libraries(web_dir, tmp.path() / "lib", summary.warnings, summary.libraries);
  const Json config = config_json(o, plan, media, libraries, sha256_file(manifest_file),
                                  sha256_file(o.plan_path), summary.warnings);
  const std::string config_text = dump_json(config, 2, "--attention/--consent/--title") + "\n";
  write_file_atomic(tmp.path() / "study.json", config_text);

  for (const auto name : kSiteSources) {
    const fs::path source = web_dir / "site" / std::string(name);
    std::string text = read_file(source);
    if (name == "index.html") {
      text = replace_marker(std::move(text), "@PDM_TITLE@", escape_html(o.title), source);
      text =
          replace_marker(std::move(text), "@PDM_STUDY_JSON@", script_safe(config.dump()), source);
    }
    write_file_atomic(tmp.path() / std::string(name), text);
  }
  place_media(media, tmp.path(), o.copy_media, summary);

  const std::string site_url = o.site_url.empty() ? std::string(kPlaceholderSiteUrl) : o.site_url;
  write_file_atomic(tmp.path() / "mturk" / "batch_input.csv", batch_input_csv(plan));
  write_file_atomic(tmp.path() / "mturk" / "layout.html", mturk_layout_html(site_url));
  write_file_atomic(tmp.path() / "mturk" / "external_question.xml",
                    external_question_xml(site_url));

  install_dir(tmp, out);
  summary.out_dir = out;
  summary.slots = static_cast<int>(plan.slots.size());
  return summary;
}

}  // namespace pdm::study
