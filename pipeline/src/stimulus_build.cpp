// Stimulus-set build: per scenario, the reference run is simulated and rendered once into a
// FrameSequence, then the reference video and the question composites are rendered in parallel.
// Every finished video is recorded in the shard file right away (resume after interruption).
#include "pdm/pipeline/stimulus_build.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/pipeline/stimulus_analysis.h"
#include "pdm/renderer/character.h"
#include "pdm/renderer/video.h"
#include "pdm/scenarios/run.h"
#include "pdm/scenarios/study.h"
#include "pdm/scenarios/trajectory_io.h"

namespace pdm::pipeline {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

renderer::AgentRole to_render_role(scenarios::Role role) {
  switch (role) {
    case scenarios::Role::standing:
      return renderer::AgentRole::standing;
    case scenarios::Role::highlighted:
      return renderer::AgentRole::highlighted;
    case scenarios::Role::crowd:
      break;
  }
  return renderer::AgentRole::crowd;
}

}  // namespace

renderer::RenderScene render_scene_for(const scenarios::Scenario& s) {
  renderer::RenderScene scene;
  sim::Vec2 lo{1e9F, 1e9F}, hi{-1e9F, -1e9F};
  auto extend = [&](sim::Vec2 p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  };
  for (const auto& o : s.obstacles) {
    scene.walls.push_back(o.vertices);
    for (auto p : o.vertices)
      extend(p);
  }
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    extend(s.agents[i].start);
    if (s.agents[i].goal) extend(*s.agents[i].goal);
    scene.agents.push_back({to_render_role(s.agents[i].role), static_cast<int>(i), {}});
  }
  constexpr float kMarginM = 12.0F;
  scene.ground_min_m = {lo.x - kMarginM, lo.y - kMarginM};
  scene.ground_max_m = {hi.x + kMarginM, hi.y + kMarginM};
  for (int k = 0; k < 3; ++k) {
    scene.camera.eye_m[k] = static_cast<float>(s.camera.eye_m[k]);
    scene.camera.target_m[k] = static_cast<float>(s.camera.target_m[k]);
  }
  scene.camera.vertical_fov_deg = static_cast<float>(s.camera.vertical_fov_deg);
  return scene;
}

namespace {

std::string shard_name(int k, int n) {
  return std::to_string(k) + "-of-" + std::to_string(n);
}

// Hashes recorded by earlier (possibly interrupted) builds: id -> (video_sha256, render JSON).
struct Record {
  std::string video_sha256;
  std::string render_json;
};
using Records = std::map<std::string, Record>;

Records read_shard_file(const fs::path& file) {
  Records out;
  Json j;
  try {
    j = Json::parse(read_file(file));
    for (const auto& e : j.at("entries"))
      out[e.at("id").get<std::string>()] = {e.at("video_sha256").get<std::string>(),
                                            e.at("render").dump()};
  } catch (const Json::exception& ex) {
    throw InputError(file.string(), 0, "entries",
                     std::string("unreadable shard record: ") + ex.what());
  }
  return out;
}

void write_shard_file(const fs::path& file, const std::string& shard, const Records& records) {
  Json j;
  j["shard"] = shard;
  j["entries"] = Json::array();
  for (const auto& [id, r] : records)  // std::map: sorted by id, stable bytes
    j["entries"].push_back(
        {{"id", id}, {"video_sha256", r.video_sha256}, {"render", Json::parse(r.render_json)}});
  write_file_atomic(file, j.dump(2) + "\n");
}

bool output_matches(const fs::path& set_dir, const study::ManifestEntry& e, const Record& r) {
  const fs::path video = set_dir / e.video;
  std::error_code ec;
  return fs::is_regular_file(video, ec) && fs::is_regular_file(set_dir / e.trajectory, ec) &&
         sha256_file(video) == r.video_sha256;
}

// Runs tasks on `jobs` threads; the first exception is rethrown after all threads stop.
void run_parallel(std::vector<std::function<void()>>& tasks, int jobs) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < tasks.size(); i = next++) {
      {
        std::lock_guard lock(error_mutex);
        if (error) return;
      }
      try {
        tasks[i]();
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(tasks.size())));
  std::vector<std::jthread> threads;
  for (int t = 1; t < n; ++t)
    threads.emplace_back(worker);
  worker();
  threads.clear();  // joins
  if (error) std::rethrow_exception(error);
}

void check_options(const StimulusBuildOptions& o) {
  if (o.shard_count < 1 || o.shard_index < 1 || o.shard_index > o.shard_count)
    throw InputError(
        "", 0, "--shard",
        "expected K/N with 1 <= K <= N, got " + shard_name(o.shard_index, o.shard_count));
  if (o.jobs < 0) throw InputError("", 0, "--jobs", "expected 0 (all cores) or more");
}

}  // namespace

std::string render_settings_json(const renderer::RenderSettings& s,
                                 const std::string& character_sha256,
                                 const std::vector<std::string>& overrides) {
  Json j;  // nlohmann's object is a std::map: keys sorted, bytes stable
  j["width"] = s.width;
  j["height"] = s.height;
  j["msaa_samples"] = s.msaa_samples;
  j["fps"] = s.fps;
  j["crf"] = s.crf;
  j["preset"] = s.preset;
  j["encoder_threads"] = s.encoder_threads;
  j["character_sha256"] = character_sha256;
  j["overrides"] = overrides;
  return j.dump();
}

std::vector<std::string> overrides_from_render_json(const std::string& render_json) {
  const Json j = Json::parse(render_json, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("overrides") || !j["overrides"].is_array())
    return {};
  std::vector<std::string> out;
  for (const auto& v : j["overrides"])
    if (v.is_string()) out.push_back(v.get<std::string>());
  return out;
}

scenarios::Scenario entry_scenario(const study::ManifestEntry& entry,
                                   const std::vector<std::string>& overrides,
                                   const std::optional<fs::path>& scenario_dir) {
  scenarios::Scenario s;
  if (scenario_dir) {
    s = scenarios::load_scenario(*scenario_dir / (entry.scenario + ".toml"));
  } else {
    bool found = false;
    for (const auto& f : scenarios::study_scenario_files())
      found = found || f.name == entry.scenario;
    if (!found)
      throw InputError(
          "manifest.json", 0, entry.id + ".scenario",
          "'" + entry.scenario + "' is not a built-in study scenario (pass --scenario-dir)");
    s = scenarios::load_study_scenario(entry.scenario);
  }
  if (!entry.scenario_sha256.empty() && s.sha256 != entry.scenario_sha256)
    throw InputError("manifest.json", 0, entry.id + ".scenario_sha256",
                     "the manifest was designed from another version of " + entry.scenario +
                         " (file " + s.sha256.substr(0, 12) + "..., manifest " +
                         entry.scenario_sha256.substr(0, 12) + "...); pass --scenario-dir");
  if (s.crowd_seed != entry.crowd_seed)
    scenarios::apply_override(s, "seed=" + std::to_string(entry.crowd_seed));
  for (const auto& o : overrides)
    scenarios::apply_override(s, o);
  scenarios::set_highlighted_parameters(s, entry.parameters);
  return s;
}

namespace {

/// One build of a shard: the options, the character, the shard's records and the summary, shared
/// by the phases below (plan -> per scenario: reference sequence, then render and encode every
/// entry in parallel -> record).
struct ShardBuild {
  ShardBuild(const StimulusBuildOptions& options, const study::Manifest& set_manifest,
             const renderer::Character& set_character, std::string settings_json,
             std::string shard_id)
      : o(options),
        manifest(set_manifest),
        character(set_character),
        render_json(std::move(settings_json)),
        shard(std::move(shard_id)) {}

  const StimulusBuildOptions& o;
  const study::Manifest& manifest;
  const renderer::Character& character;
  std::string render_json;
  std::string shard;
  Records records;
  std::mutex records_mutex, summary_mutex;
  StimulusBuildSummary summary;
  std::optional<Progress> progress;

  const fs::path& set() const { return o.set_dir; }

  /// Which entries of this shard need building; an output counts as done when its file has the
  /// hash recorded (manifest or shard file) under the same render settings.
  std::vector<const study::ManifestEntry*> plan() {
    std::vector<const study::ManifestEntry*> todo;
    for (std::size_t i = 0; i < manifest.entries.size(); ++i) {
      if (static_cast<int>(i % o.shard_count) != o.shard_index - 1) continue;
      const auto& e = manifest.entries[i];
      ++summary.entries;
      std::optional<Record> known;
      if (auto it = records.find(e.id); it != records.end())
        known = it->second;
      else if (e.video_sha256 && e.render_json)
        known = Record{*e.video_sha256, *e.render_json};
      if (known && known->render_json == render_json && output_matches(set(), e, *known)) {
        ++summary.skipped;
        records[e.id] = *known;
        continue;
      }
      records.erase(e.id);
      todo.push_back(&e);
    }
    return todo;
  }

  void record_done(const study::ManifestEntry& e, long frames) {
    const std::string hash = sha256_file(set() / e.video);
    {
      std::lock_guard lock(records_mutex);
      records[e.id] = {hash, render_json};
      write_shard_file(summary.shard_file, shard, records);
    }
    progress->advance(1, static_cast<double>(frames));
  }

  /// The scenario's reference entry (or, in a set without one, the defaults).
  study::ManifestEntry reference_entry(const std::string& scenario_id,
                                       const study::ManifestEntry& first) const {
    for (const auto& e : manifest.entries)
      if (e.scenario == scenario_id && e.role == study::VideoRole::reference) return e;
    study::ManifestEntry fallback = first;
    fallback.parameters = default_motion_parameters();
    return fallback;
  }

  /// The reference video: the cached sequence encoded alone (and its frames as PNG).
  void encode_reference(const study::ManifestEntry& e, const scenarios::Scenario& scenario,
                        const scenarios::RunResult& run, const renderer::FrameSequence& frames) {
    scenarios::write_trajectory_csv(set() / e.trajectory, scenario, run);
    const auto enc_t0 = Clock::now();
    const auto s = renderer::encode_sequence(frames, o.settings, set() / e.video);
    {
      std::lock_guard lock(summary_mutex);
      summary.reference_encode_s += seconds_since(enc_t0);
      summary.reference_encoded_frames += static_cast<long>(s.frame_count);
    }
    if (o.frames) {
      const fs::path frames_dir = set() / "frames" / e.id;
      fs::create_directories(frames_dir);
      for (std::size_t f = 0; f < frames.size(); ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05zu.png", f);
        renderer::write_png(frames_dir / name, frames.frames[f]);
      }
    }
    record_done(e, 0);
  }

  /// A question video: simulated, rendered beside the cached reference half and encoded.
  void render_question(const study::ManifestEntry& e, const renderer::FrameSequence& reference) {
    const auto scenario = entry_scenario(e, o.overrides, o.scenario_dir);
    const auto run = scenarios::run_scenario(scenario);
    scenarios::write_trajectory_csv(set() / e.trajectory, scenario, run);
    renderer::StimulusOptions so;
    so.character = &character;
    so.progress = false;
    if (o.frames) {
      const fs::path frames_dir = set() / "frames" / e.id;
      fs::create_directories(frames_dir);
      so.frames_dir = frames_dir;
    }
    const auto s = renderer::render_stimulus(render_scene_for(scenario), run.trajectory, reference,
                                             o.settings, set() / e.video, so);
    {
      std::lock_guard lock(summary_mutex);
      summary.frames_rendered += static_cast<long>(s.frame_count);
    }
    record_done(e, static_cast<long>(s.frame_count));
  }

  /// Every entry of `todo` in one scenario: the reference sequence once, then the videos.
  void build_scenario(const std::string& scenario_id,
                      const std::vector<const study::ManifestEntry*>& todo, int jobs) {
    std::vector<const study::ManifestEntry*> mine;
    for (const auto* e : todo)
      if (e->scenario == scenario_id) mine.push_back(e);
    if (mine.empty()) return;
    const auto ref_scenario =
        entry_scenario(reference_entry(scenario_id, *mine.front()), o.overrides, o.scenario_dir);
    const auto ref_run = scenarios::run_scenario(ref_scenario);
    const auto ref_t0 = Clock::now();
    const renderer::FrameSequence reference = renderer::render_sequence(
        render_scene_for(ref_scenario), ref_run.trajectory, o.settings, &character);
    summary.reference_render_s += seconds_since(ref_t0);
    summary.reference_frames += static_cast<long>(reference.size());
    summary.frames_rendered += static_cast<long>(reference.size());
    progress->advance(0, static_cast<double>(reference.size()));

    std::vector<std::function<void()>> tasks;
    for (const auto* e : mine)
      tasks.emplace_back([&, e] {
        if (e->role == study::VideoRole::reference)
          encode_reference(*e, ref_scenario, ref_run, reference);
        else
          render_question(*e, reference);
      });
    run_parallel(tasks, jobs);
    summary.built += mine.size();
  }
};

int build_jobs(const StimulusBuildOptions& o) {
  const int jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  // Several renderers at once: one llvmpipe rasteriser thread each (docs/stimuli.md).
  // llvmpipe reads this once per process; frames are identical for any value.
  if (jobs > 1) ::setenv("LP_NUM_THREADS", "1", 0);
  return jobs;
}

}  // namespace

StimulusBuildSummary build_stimuli(const StimulusBuildOptions& o) {
  const auto t0 = Clock::now();
  check_options(o);
  const study::Manifest manifest = study::read_manifest(o.set_dir / "manifest.json");
  for (const char* sub : {"videos", "trajectories", "shards"})
    ensure_writable_directory(o.set_dir / sub);
  const renderer::Character character = o.settings.character.empty()
                                            ? renderer::Character::load_default()
                                            : renderer::Character::load(o.settings.character);
  const std::string character_sha = sha256_file(
      o.settings.character.empty() ? renderer::Character::default_path() : o.settings.character);
  const int jobs = build_jobs(o);

  ShardBuild b(o, manifest, character, render_settings_json(o.settings, character_sha, o.overrides),
               shard_name(o.shard_index, o.shard_count));
  b.summary.shard_file = o.set_dir / "shards" / (b.shard + ".json");
  if (fs::exists(b.summary.shard_file)) b.records = read_shard_file(b.summary.shard_file);
  const auto todo = b.plan();
  b.progress.emplace("stimuli", static_cast<long>(todo.size()));
  b.progress->set_unit_name("frames");
  for (const std::string& scenario_id : manifest.scenarios())
    b.build_scenario(scenario_id, todo, jobs);
  // A shard file exists even when nothing was left to build (the merge looks for it).
  write_shard_file(b.summary.shard_file, b.shard, b.records);
  b.progress->finish();

  StimulusBuildSummary summary = std::move(b.summary);
  if (o.shard_count == 1) {
    merge_stimuli(o.set_dir);
    summary.merged = true;
    if (o.analyse) {
      AnalysisOptions ao;
      ao.scenario_dir = o.scenario_dir;
      summary.analysis = analyse_stimuli(o.set_dir, ao);
    }
  }
  summary.wall_s = seconds_since(t0);
  return summary;
}

MergeSummary merge_stimuli(const fs::path& set_dir) {
  study::Manifest manifest = study::read_manifest(set_dir / "manifest.json");
  MergeSummary summary;
  std::vector<Records> shard_records;
  std::vector<fs::path> shard_files;
  std::error_code ec;
  if (fs::is_directory(set_dir / "shards", ec))
    for (const auto& f : fs::directory_iterator(set_dir / "shards"))
      if (f.path().extension() == ".json") shard_files.push_back(f.path());
  std::sort(shard_files.begin(), shard_files.end());  // fixed order, whatever the directory says
  for (const auto& f : shard_files)
    shard_records.push_back(read_shard_file(f));
  summary.shard_files = shard_files.size();

  std::vector<std::string> missing;
  for (auto& e : manifest.entries) {
    const fs::path video = set_dir / e.video;
    const std::string actual = fs::is_regular_file(video, ec) ? sha256_file(video) : std::string();
    std::optional<Record> verified;
    for (const auto& records : shard_records)
      if (auto it = records.find(e.id); it != records.end() && it->second.video_sha256 == actual)
        verified = it->second;
    if (!verified && e.video_sha256 && e.render_json && *e.video_sha256 == actual)
      verified = Record{*e.video_sha256, *e.render_json};
    if (actual.empty() || !verified) {
      missing.push_back(e.id);
      continue;
    }
    e.video_sha256 = verified->video_sha256;
    e.render_json = verified->render_json;
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 8; ++i)
      list += (i ? ", " : "") + missing[i];
    if (missing.size() > 8) list += ", ...";
    throw InputError((set_dir / "manifest.json").string(), 0, "video_sha256",
                     std::to_string(missing.size()) +
                         " entries have no video matching a recorded hash (" + list +
                         "); build them (pdm stimuli build --shard K/N) before merging");
  }
  study::write_manifest(set_dir, manifest);
  summary.entries = manifest.entries.size();
  return summary;
}

}  // namespace pdm::pipeline
