// The study-site generator: what it writes, that it is deterministic, and how it rejects bad input.
// The browser behaviour of the written site is tested by web/tests (CTest study_site/browser).
#include "pdm/study/site.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/study/design.h"
#include "pdm/study/manifest.h"
#include "pdm/study/plan.h"
#include "testing.h"

namespace pdm::study {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

/// A fake web/ folder: the real page sources, and node_modules holding stand-in browser builds
/// that end in a CDN source-map comment (so the test can see it stripped).
fs::path fake_web_dir(const fs::path& root) {
  const fs::path web = root / "web";
  fs::create_directories(web / "site");
  for (const char* name : {"index.html", "study.js", "style.css"})
    fs::copy_file(testing::source_dir() / "web" / "site" / name, web / "site" / name,
                  fs::copy_options::overwrite_existing);
  const std::map<std::string, std::string> packages{
      {"jspsych", "8.3.0"},
      {"@jspsych/plugin-preload", "2.1.0"},
      {"@jspsych/plugin-html-button-response", "2.1.0"},
      {"@jspsych/plugin-survey-likert", "2.2.0"},
      {"@jspsych/plugin-survey-html-form", "2.1.0"}};
  Json deps = Json::object();
  for (const auto& [pkg, version] : packages) {
    const fs::path dir = web / "node_modules" / pkg;
    write_file_atomic(dir / "package.json",
                      Json{{"name", pkg}, {"version", version}, {"license", "MIT"}}.dump());
    write_file_atomic(dir / "dist" / "index.browser.min.js",
                      "var x_" + std::to_string(pkg.size()) +
                          "=1;\n//# sourceMappingURL=https://"
                          "unpkg.com/" +
                          pkg + "/dist/index.browser.min.js.map");
    deps[pkg] = version;
  }
  write_file_atomic(web / "node_modules" / "jspsych" / "css" / "jspsych.css", "body{}\n");
  write_file_atomic(web / "package.json", Json{{"dependencies", deps}}.dump());
  return web;
}

struct Fixture {
  fs::path root, set, plan, web;
  Manifest manifest;
  Plan plan_data;
};

/// Two scenarios of 4 question videos each (video bytes are stand-ins; the generator does not
/// decode them), a 5-slot plan of 3 videos each.
Fixture make_fixture(bool record_hashes = true) {
  Fixture f;
  f.root = testing::temp_dir();
  f.set = f.root / "set";
  f.web = fake_web_dir(f.root);
  DesignOptions d;
  d.per_scenario = 4;
  d.seed = 3;
  d.scenarios = {{"pass_through", std::string(64, 'a'), 11},
                 {"corridor", std::string(64, 'b'), 12}};
  f.manifest = design_stimuli(d);
  for (auto& e : f.manifest.entries) {
    write_file_atomic(f.set / e.video, "fake mp4 bytes of " + e.id);
    if (record_hashes) e.video_sha256 = sha256_file(f.set / e.video);
  }
  write_manifest(f.set, f.manifest);
  PlanOptions p;
  p.participants = 5;
  p.per_participant = 3;
  p.seed = 9;
  f.plan_data = make_plan(f.manifest, p);
  f.plan = f.root / "plan.csv";
  write_plan(f.plan, f.plan_data);
  return f;
}

SiteOptions options_for(const Fixture& f, const fs::path& out) {
  SiteOptions o;
  o.set_dir = f.set;
  o.plan_path = f.plan;
  o.out_dir = out;
  o.web_dir = f.web;
  return o;
}

std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = read_file(e.path());
  return files;
}

/// The JSON embedded in index.html between the pdm-study script tags.
Json embedded_config(const fs::path& site) {
  const std::string html = read_file(site / "index.html");
  const std::string open = "<script id=\"pdm-study\" type=\"application/json\">";
  const auto begin = html.find(open);
  const auto end = html.find("</script>", begin);
  EXPECT_NE(begin, std::string::npos);
  return Json::parse(html.substr(begin + open.size(), end - begin - open.size()));
}

template <typename F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(StudySite, WritesThePagesLibrariesMediaAndConfig) {
  const Fixture f = make_fixture();
  const fs::path out = f.root / "site";
  const SiteSummary s = build_site(options_for(f, out));
  EXPECT_EQ(s.slots, 5);
  for (const char* file :
       {"index.html", "study.js", "style.css", "study.json", "lib/jspsych.min.js",
        "lib/jspsych.css", "lib/plugin-preload.min.js", "lib/plugin-html-button-response.min.js",
        "lib/plugin-survey-likert.min.js", "lib/plugin-survey-html-form.min.js", "lib/NOTICE.txt",
        "mturk/batch_input.csv", "mturk/layout.html", "mturk/external_question.xml"})
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;

  // Media: exactly the videos the plan uses, plus the references of its scenarios.
  std::set<std::string> used;
  for (const auto& slot : f.plan_data.slots) {
    used.insert(reference_video_id(slot.scenario));
    used.insert(slot.videos.begin(), slot.videos.end());
  }
  std::set<std::string> media;
  for (const auto& e : fs::directory_iterator(out / "media"))
    media.insert(e.path().stem().string());
  EXPECT_EQ(media, used);
  EXPECT_EQ(s.videos, static_cast<int>(used.size()));
  EXPECT_EQ(read_file(out / "media" / "PT-ref.mp4"), "fake mp4 bytes of PT-ref");

  const Json config = Json::parse(read_file(out / "study.json"));
  EXPECT_EQ(config, embedded_config(out));
  EXPECT_EQ(config["format"], "pdmkit-study-site");
  EXPECT_EQ(config["mode_default"], "local");
  ASSERT_EQ(config["slots"].size(), f.plan_data.slots.size());
  for (size_t i = 0; i < f.plan_data.slots.size(); ++i) {
    const auto& slot = f.plan_data.slots[i];
    EXPECT_EQ(config["slots"][i]["slot"], slot.slot);
    EXPECT_EQ(config["slots"][i]["scenario"], slot.scenario);
    EXPECT_EQ(config["slots"][i]["videos"].get<std::vector<std::string>>(), slot.videos);
    for (const auto& v : slot.videos)
      EXPECT_EQ(config["videos"][v], "media/" + v + ".mp4");
  }
  EXPECT_EQ(config["references"]["corridor"], "media/C-ref.mp4");
  std::vector<std::string> items;
  for (const auto& item : config["items"])
    items.push_back(item["name"]);
  EXPECT_EQ(items, (std::vector<std::string>{"submissive", "withdrawn", "dominant", "confident"}));
  EXPECT_EQ(config["scale"]["labels"].size(), 5u);
  EXPECT_EQ(config["scale"]["labels"][0], "Strongly Disagree");
  EXPECT_EQ(config["attention"]["kind"], "likert");
  EXPECT_EQ(config["libraries"]["@jspsych/plugin-survey-likert"], "2.2.0");
  EXPECT_EQ(config["plan_sha256"], sha256_file(f.plan));

  // No CDN address left in the copied builds; no template markers left in the page.
  EXPECT_EQ(read_file(out / "lib" / "jspsych.min.js"), "var x_7=1;\n");
  EXPECT_EQ(read_file(out / "index.html").find("@PDM_"), std::string::npos);

  std::string batch = "slot,scenario,videos\n";
  for (const auto& slot : f.plan_data.slots) {
    std::string v;
    for (const auto& id : slot.videos)
      v += (v.empty() ? "" : ";") + id;
    batch += std::to_string(slot.slot) + "," + slot.scenario + "," + v + "\n";
  }
  EXPECT_EQ(read_file(out / "mturk" / "batch_input.csv"), batch);
  EXPECT_FALSE(s.warnings.empty());  // generic consent text and placeholder site address
}

TEST(StudySite, SameInputsGiveIdenticalFiles) {
  const Fixture f = make_fixture();
  SiteOptions o = options_for(f, f.root / "a");
  o.mode_default = SiteMode::prolific;
  o.prolific_code = "ABC123";
  o.data_url = "https://data.example.org/submit";
  build_site(o);
  o.out_dir = f.root / "b";
  o.copy_media = true;
  build_site(o);
  const auto a = tree(f.root / "a");
  EXPECT_EQ(a, tree(f.root / "b"));
  EXPECT_GT(a.size(), 20u);
}

TEST(StudySite, ReplacesAnOlderSiteButNotOtherFolders) {
  const Fixture f = make_fixture();
  const fs::path out = f.root / "site";
  build_site(options_for(f, out));
  write_file_atomic(out / "stale.txt", "left from an older build");
  build_site(options_for(f, out));
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_TRUE(fs::exists(out / "study.json"));

  const fs::path other = f.root / "notes";
  write_file_atomic(other / "keep.txt", "not a site");
  const std::string msg = input_error([&] { build_site(options_for(f, other)); });
  EXPECT_NE(msg.find("not a study site written by pdm"), std::string::npos) << msg;
  EXPECT_EQ(read_file(other / "keep.txt"), "not a site");
  // A failed build leaves no temporary folder behind.
  for (const auto& e : fs::directory_iterator(f.root))
    EXPECT_EQ(e.path().filename().string().find(".notes.tmp"), std::string::npos);
}

TEST(StudySite, TextsCannotBreakOutOfTheEmbeddedScript) {
  const Fixture f = make_fixture();
  SiteOptions o = options_for(f, f.root / "site");
  o.title = "A & B </title><script>alert(1)</script>";
  o.attention = parse_attention_check("Type </script><b>x</b> & press|</script>");
  build_site(o);
  const std::string html = read_file(f.root / "site" / "index.html");
  EXPECT_NE(html.find("<title>A &amp; B &lt;/title&gt;&lt;script&gt;"), std::string::npos);
  const Json config = embedded_config(f.root / "site");
  EXPECT_EQ(config["attention"]["text"], "Type </script><b>x</b> & press");
  EXPECT_EQ(config["attention"]["expected"], "</script>");
  EXPECT_EQ(config["attention"]["kind"], "text");
}

TEST(StudySite, MturkFilesUseTheSiteAddress) {
  const Fixture f = make_fixture();
  SiteOptions o = options_for(f, f.root / "site");
  o.site_url = "https://host.example.org/study/index.html?lab=1";
  build_site(o);
  const std::string xml = read_file(f.root / "site" / "mturk" / "external_question.xml");
  EXPECT_NE(
      xml.find("<ExternalURL>https://host.example.org/study/index.html?lab=1&amp;mode=mturk&amp;"
               "slot=1</ExternalURL>"),
      std::string::npos)
      << xml;
  const std::string layout = read_file(f.root / "site" / "mturk" / "layout.html");
  EXPECT_NE(layout.find("var SITE_URL = \"https://host.example.org/study/index.html?lab=1\";"),
            std::string::npos);
  // MTurk substitutes every ${name}; only the batch CSV's columns may appear.
  for (size_t pos = layout.find("${"); pos != std::string::npos; pos = layout.find("${", pos + 1)) {
    const std::string var = layout.substr(pos, layout.find('}', pos) - pos + 1);
    EXPECT_TRUE(var == "${slot}" || var == "${scenario}" || var == "${videos}") << var;
  }
}

TEST(StudySite, AttentionCheckSpecs) {
  AttentionCheck a = parse_attention_check("Choose the fourth point|4");
  EXPECT_EQ(a.text, "Choose the fourth point");
  EXPECT_EQ(a.expected, "Agree");
  a = parse_attention_check("Type a|b here | a|b ");
  EXPECT_EQ(a.text, "Type a|b here | a");  // split at the last bar
  EXPECT_EQ(a.expected, "b");
  EXPECT_NE(input_error([] { parse_attention_check("no bar"); }).find("--attention"),
            std::string::npos);
  EXPECT_NE(input_error([] { parse_attention_check("text| "); }).find("non-empty"),
            std::string::npos);
  EXPECT_EQ(parse_site_mode("prolific"), SiteMode::prolific);
  EXPECT_EQ(parse_site_mode("Prolific"), std::nullopt);
}

TEST(StudySite, RejectsBadOptions) {
  const Fixture f = make_fixture();
  SiteOptions o = options_for(f, f.root / "site");
  o.prolific_code = "ABC 123";
  EXPECT_NE(input_error([&] { build_site(o); }).find("--prolific-code"), std::string::npos);
  o = options_for(f, f.root / "site");
  o.data_url = "http://data.example.org/x";
  EXPECT_NE(input_error([&] { build_site(o); }).find("--data-url: expected an https:// URL"),
            std::string::npos);
  o = options_for(f, f.root / "site");
  o.web_dir = f.root / "nowhere";
  EXPECT_NE(input_error([&] { build_site(o); }).find("--web-dir"), std::string::npos);
  o = options_for(f, f.root / "site");
  fs::remove_all(f.web / "node_modules" / "@jspsych" / "plugin-survey-likert");
  EXPECT_NE(input_error([&] { build_site(o); }).find("run `npm ci`"), std::string::npos);
  EXPECT_FALSE(fs::exists(f.root / "site"));
}

TEST(StudySite, ConsentAndInstructionsAreSeparatePagesAndThePracticeVideoIsIncluded) {
  const Fixture f = make_fixture();
  write_file_atomic(f.root / "consent.html", "<p>Approved consent, protocol 42.</p>");
  SiteOptions o = options_for(f, f.root / "site");
  o.consent_html = f.root / "consent.html";
  // The default instructions explain the two views even with the researcher's consent text.
  Json texts = embedded_config(build_site(o).out_dir)["texts"];
  EXPECT_EQ(texts["consent_html"], "<p>Approved consent, protocol 42.</p>");
  EXPECT_NE(texts["instructions_html"].get<std::string>().find("reference</strong> view (left"),
            std::string::npos);

  write_file_atomic(f.root / "instructions.html", "<p>Rate the right half.</p>");
  o.instructions_html = f.root / "instructions.html";
  // A question video in no slot of the plan (here: a one-slot plan) is carried for the practice
  // screen.
  Plan one_slot = f.plan_data;
  one_slot.slots.resize(1);
  o.plan_path = f.root / "plan1.csv";
  write_plan(o.plan_path, one_slot);
  std::set<std::string> planned;
  for (const auto& slot : one_slot.slots)
    planned.insert(slot.videos.begin(), slot.videos.end());
  const auto unused = std::find_if(
      f.manifest.entries.begin(), f.manifest.entries.end(),
      [&](const auto& e) { return e.role == VideoRole::question && !planned.count(e.id); });
  ASSERT_NE(unused, f.manifest.entries.end()) << "the fixture plan uses every question video";
  o.practice_video = unused->id;
  const Json config = embedded_config(build_site(o).out_dir);
  EXPECT_EQ(config["texts"]["instructions_html"], "<p>Rate the right half.</p>");
  EXPECT_EQ(config["practice"]["video"], unused->id);
  EXPECT_EQ(config["practice"]["file"], "media/" + unused->id + ".mp4");
  EXPECT_TRUE(fs::is_regular_file(f.root / "site" / "media" / (unused->id + ".mp4")));

  o.practice_video = "PT-99";
  EXPECT_NE(
      input_error([&] { build_site(o); }).find("--practice: expected the id of a question video"),
      std::string::npos);
  o.practice_video = reference_video_id("pass_through");
  EXPECT_NE(input_error([&] { build_site(o); }).find("--practice"), std::string::npos);
  o.practice_video.clear();
  o.instructions_html = f.root / "missing.html";
  EXPECT_NE(input_error([&] { build_site(o); }).find("--instructions: file not found"),
            std::string::npos);
}

TEST(StudySite, ACompletionCodeInThePublicFilesIsWarnedAbout) {
  const Fixture f = make_fixture();
  SiteOptions o = options_for(f, f.root / "site");
  o.mode_default = SiteMode::prolific;
  o.prolific_code = "ABC123";
  const SiteSummary s = build_site(o);
  EXPECT_NE(read_file(f.root / "site" / "study.json").find("ABC123"), std::string::npos);
  bool warned = false;
  for (const auto& w : s.warnings)
    warned |= w.find("public study.json") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(StudySite, RejectsPlansAndSetsThatDoNotMatch) {
  const Fixture f = make_fixture();
  const fs::path out = f.root / "site";
  write_file_atomic(f.plan, "slot,scenario,videos\n1,pass_through,PT-01;PT-02\n2,corridor,PT-03\n");
  std::string msg = input_error([&] { build_site(options_for(f, out)); });
  EXPECT_NE(msg.find(f.plan.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("PT-03"), std::string::npos) << msg;

  write_plan(f.plan, f.plan_data);
  const std::string video = f.plan_data.slots[0].videos[0];
  write_file_atomic(f.set / "videos" / (video + ".mp4"), "changed after the build");
  msg = input_error([&] { build_site(options_for(f, out)); });
  EXPECT_NE(msg.find("entries (" + video + ").video_sha256"), std::string::npos) << msg;

  fs::remove(f.set / "videos" / (video + ".mp4"));
  msg = input_error([&] { build_site(options_for(f, out)); });
  EXPECT_NE(msg.find("entries (" + video + ").video: file"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
}

TEST(StudySite, WarnsWhenVideosWereNeverHashed) {
  const Fixture f = make_fixture(/*record_hashes=*/false);
  const SiteSummary s = build_site(options_for(f, f.root / "site"));
  bool warned = false;
  for (const auto& w : s.warnings)
    warned |= w.find("no video_sha256") != std::string::npos;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace pdm::study
