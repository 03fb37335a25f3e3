// `pdm stimuli build` on a tiny set: 2 scenarios x 2 question variants + 2 references, 160x90
// halves, runs cut to 2 s. Checks outputs, resume, determinism, sharding, the MP4 stream and
// the one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/sha256.h"
#include "pdm/pipeline/stimulus_build.h"
#include "pdm/scenarios/run.h"
#include "pdm/scenarios/study.h"
#include "pdm/study/design.h"
#include "testing.h"

namespace pdm {
namespace {
namespace fs = std::filesystem;

study::Manifest tiny_manifest() {
  study::DesignOptions o;
  o.per_scenario = 2;
  o.seed = 11;
  for (const auto& f : scenarios::study_scenario_files()) {
    if (f.name != "standing_group" && f.name != "narrow_exit") continue;
    const auto s = scenarios::load_study_scenario(f.name);
    o.scenarios.push_back({std::string(f.name), sha256_hex(f.text), s.crowd_seed});
  }
  return study::design_stimuli(o);
}

fs::path designed_set(const fs::path& dir) {
  study::write_manifest(dir, tiny_manifest());
  return dir;
}

pipeline::StimulusBuildOptions tiny_options(const fs::path& set, int jobs) {
  Progress::set_quiet(true);
  pipeline::StimulusBuildOptions o;
  o.set_dir = set;
  o.settings.width = 160;
  o.settings.height = 90;
  o.jobs = jobs;
  o.overrides = {"duration=2"};
  return o;
}

std::map<std::string, std::string> hashes_under(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& f : fs::recursive_directory_iterator(dir))
    if (f.is_regular_file()) out[fs::relative(f.path(), dir).string()] = sha256_file(f.path());
  return out;
}

std::string run_command(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  std::string out;
  std::array<char, 256> buf{};
  while (pipe && std::fgets(buf.data(), buf.size(), pipe.get()))
    out += buf.data();
  return out;
}

// MD5 of every decoded frame of every video (ffmpeg's framemd5 muxer), one line per frame;
// empty when ffmpeg is not installed.
std::map<std::string, std::string> decoded_frame_hashes(const fs::path& set) {
  std::map<std::string, std::string> out;
  if (run_command("command -v ffmpeg").empty()) return out;
  for (const auto& e : study::read_manifest(set).entries) {
    const std::string lines =
        run_command("ffmpeg -v error -i '" + (set / e.video).string() + "' -f framemd5 -");
    std::string frames;  // drop the header comments (they name the software version)
    std::size_t at = 0;
    while (at < lines.size()) {
      const std::size_t end = std::min(lines.find('\n', at), lines.size());
      if (lines[at] != '#') frames += lines.substr(at, end - at + 1);
      at = end + 1;
    }
    out[e.id] = frames;
  }
  return out;
}

TEST(StimuliBuild, BuildsRerunSkipsAndFreshBuildIsIdentical) {
  const fs::path root = testing::temp_dir();
  const fs::path a = designed_set(root / "a");
  auto oa = tiny_options(a, 1);
  oa.frames = true;
  const auto sa = pipeline::build_stimuli(oa);
  EXPECT_EQ(sa.entries, 6U);
  EXPECT_EQ(sa.built, 6U);
  EXPECT_TRUE(sa.merged);

  const auto m = study::read_manifest(a);
  ASSERT_EQ(m.entries.size(), 6U);
  for (const auto& e : m.entries) {
    ASSERT_TRUE(e.video_sha256.has_value()) << e.id;
    EXPECT_EQ(*e.video_sha256, sha256_file(a / e.video)) << e.id;
    EXPECT_TRUE(fs::is_regular_file(a / e.trajectory)) << e.id;
    ASSERT_TRUE(e.render_json.has_value());
    EXPECT_NE(e.render_json->find("\"width\":160"), std::string::npos) << *e.render_json;
    EXPECT_NE(e.render_json->find("duration=2"), std::string::npos) << *e.render_json;
  }
  for (const char* f : {"exit_times.csv", "exit_times.png", "exit_times.svg", "trajectories_SG.png",
                        "trajectories_SG.svg", "trajectories_NE.png", "trajectories_NE.svg"})
    EXPECT_TRUE(fs::is_regular_file(a / "analysis" / f)) << f;

  // Rerun: everything is found with its recorded hash, nothing changes.
  const std::string manifest_a = read_file(a / "manifest.json");
  const auto rerun = pipeline::build_stimuli(tiny_options(a, 1));
  EXPECT_EQ(rerun.built, 0U);
  EXPECT_EQ(rerun.skipped, 6U);
  EXPECT_EQ(read_file(a / "manifest.json"), manifest_a);

  // A fresh folder built with two jobs (and a third folder with two jobs again): the same
  // manifest bytes, including every video_sha256, the same video bytes, decoded frames,
  // trajectories, PNG frames and analyses.
  const auto decoded_a = decoded_frame_hashes(a);
  for (const char* name : {"b", "c"}) {
    const fs::path b = designed_set(root / name);
    auto ob = tiny_options(b, 2);
    ob.frames = true;
    pipeline::build_stimuli(ob);
    EXPECT_EQ(read_file(b / "manifest.json"), manifest_a) << name;
    EXPECT_EQ(read_file(b / "manifest.csv"), read_file(a / "manifest.csv")) << name;
    for (const char* sub : {"videos", "trajectories", "frames", "analysis"})
      EXPECT_EQ(hashes_under(b / sub), hashes_under(a / sub)) << name << " " << sub;
    const auto decoded_b = decoded_frame_hashes(b);
    EXPECT_EQ(decoded_b, decoded_a) << name;
    for (const auto& [id, frames] : decoded_b)
      EXPECT_GT(std::count(frames.begin(), frames.end(), '\n'), 50) << id;
  }
  EXPECT_GT(hashes_under(a / "frames").size(), 6U * 50U);
}

TEST(StimuliBuild, ShardedBuildAndMergeEqualTheSingleBuild) {
  const fs::path root = testing::temp_dir();
  const fs::path single = designed_set(root / "single");
  pipeline::build_stimuli(tiny_options(single, 1));

  const fs::path sharded = designed_set(root / "sharded");
  auto o1 = tiny_options(sharded, 1);
  o1.shard_index = 1;
  o1.shard_count = 2;
  const auto s1 = pipeline::build_stimuli(o1);
  EXPECT_EQ(s1.entries, 3U);
  EXPECT_FALSE(s1.merged);
  EXPECT_TRUE(fs::is_regular_file(sharded / "shards" / "1-of-2.json"));
  // Half the set is missing: the merge refuses and names what is missing.
  try {
    pipeline::merge_stimuli(sharded);
    ADD_FAILURE() << "merge with a missing shard succeeded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("3 entries have no video"), std::string::npos) << e.what();
  }
  auto o2 = o1;
  o2.shard_index = 2;
  pipeline::build_stimuli(o2);
  const auto merged = pipeline::merge_stimuli(sharded);
  EXPECT_EQ(merged.entries, 6U);
  EXPECT_EQ(merged.shard_files, 2U);
  EXPECT_EQ(read_file(sharded / "manifest.json"), read_file(single / "manifest.json"));
  EXPECT_EQ(hashes_under(sharded / "videos"), hashes_under(single / "videos"));
  EXPECT_EQ(hashes_under(sharded / "trajectories"), hashes_under(single / "trajectories"));
  // Every merged hash is the hash of the file beside it.
  for (const auto& e : study::read_manifest(sharded).entries)
    EXPECT_EQ(e.video_sha256.value_or(""), sha256_file(sharded / e.video)) << e.id;
}

TEST(StimuliBuild, Mp4StreamIsH264Yuv420p30FpsWithTheRunsFrames) {
  ASSERT_FALSE(run_command("command -v ffprobe").empty())
      << "ffprobe is not installed (Debian package ffmpeg, tools/debian-packages.txt)";
  const fs::path set = designed_set(testing::temp_dir() / "set");
  const auto o = tiny_options(set, 1);
  pipeline::build_stimuli(o);
  const auto m = study::read_manifest(set);
  const auto* ref = m.find(study::reference_video_id("standing_group"));
  ASSERT_NE(ref, nullptr);
  const auto run = scenarios::run_scenario(pipeline::entry_scenario(*ref, o.overrides, {}));
  const std::string probe = run_command(
      "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
      "stream=codec_name,pix_fmt,r_frame_rate,nb_read_frames,width,height -of "
      "default=noprint_wrappers=1 '" +
      (set / ref->video).string() + "'");
  EXPECT_NE(probe.find("codec_name=h264"), std::string::npos) << probe;
  EXPECT_NE(probe.find("pix_fmt=yuv420p"), std::string::npos) << probe;
  EXPECT_NE(probe.find("r_frame_rate=30/1"), std::string::npos) << probe;
  EXPECT_NE(probe.find("width=160"), std::string::npos) << probe;
  EXPECT_NE(probe.find("nb_read_frames=" + std::to_string(run.trajectory.frame_count())),
            std::string::npos)
      << probe << " expected " << run.trajectory.frame_count() << " frames";
  // A question video is the side-by-side composite.
  const auto* q = m.questions("standing_group").front();
  EXPECT_NE(run_command("ffprobe -v error -select_streams v:0 -show_entries stream=width -of "
                        "default=noprint_wrappers=1 '" +
                        (set / q->video).string() + "'")
                .find("width=320"),
            std::string::npos);
}

TEST(StimuliBuild, InterruptedBuildResumesWithOnlyTheMissingVideo) {
  const fs::path set = designed_set(testing::temp_dir() / "set");
  pipeline::build_stimuli(tiny_options(set, 1));
  const std::string manifest = read_file(set / "manifest.json");
  const auto m = study::read_manifest(set);
  const auto& victim = *m.questions("narrow_exit").back();
  const std::string original = sha256_file(set / victim.video);
  fs::remove(set / victim.video);
  // What a killed writer leaves behind: a temporary file beside the output.
  std::string stale_name = ".";  // appends: gcc 12 -Wrestrict (GCC bug 105651)
  stale_name += fs::path(victim.video).filename().string();
  stale_name += ".tmp1-0";
  const fs::path stale = set / "videos" / stale_name;
  write_file_atomic(stale, "half a video");
  // The manifest of an interrupted whole-set build has no hashes yet: only the shard record.
  study::Manifest unmerged = m;
  for (auto& e : unmerged.entries)
    e.video_sha256.reset(), e.render_json.reset();
  study::write_manifest(set, unmerged);

  const auto s = pipeline::build_stimuli(tiny_options(set, 1));
  EXPECT_EQ(s.built, 1U);
  EXPECT_EQ(s.skipped, 5U);
  // The rebuilt video has the bytes of the original; the merged manifest is the same.
  EXPECT_EQ(read_file(set / "manifest.json"), manifest);
  EXPECT_EQ(sha256_file(set / victim.video), original);
  for (const auto& e : study::read_manifest(set).entries)
    EXPECT_EQ(e.video_sha256.value_or(""), sha256_file(set / e.video)) << e.id;
}

std::string one_line_error(const pipeline::StimulusBuildOptions& o) {
  try {
    pipeline::build_stimuli(o);
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "build did not fail";
  return {};
}

TEST(StimuliBuild, BadInputsGiveOneLineErrors) {
  const fs::path root = testing::temp_dir();
  {  // a parameter outside its range (Pref Speed 5 m/s; the range is 1.2..2.2)
    study::Manifest m = tiny_manifest();
    m.entries[1].parameters[4] = 5.0;
    write_file_atomic(root / "range" / "manifest.json", study::manifest_json_text(m));
    const std::string msg = one_line_error(tiny_options(root / "range", 1));
    EXPECT_NE(msg.find("manifest.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(m.entries[1].id), std::string::npos) << msg;
  }
  {  // a missing character model
    auto o = tiny_options(designed_set(root / "character"), 1);
    o.settings.character = root / "no-such-character.glb";
    const std::string msg = one_line_error(o);
    EXPECT_NE(msg.find("no-such-character.glb"), std::string::npos) << msg;
  }
  {  // an output folder that cannot be created (a file is in the way)
    const fs::path set = designed_set(root / "unwritable");
    write_file_atomic(set / "videos", "not a folder");
    const std::string msg = one_line_error(tiny_options(set, 1));
    EXPECT_NE(msg.find("videos"), std::string::npos) << msg;
  }
  {  // a bad shard
    auto o = tiny_options(designed_set(root / "shard"), 1);
    o.shard_index = 3;
    o.shard_count = 2;
    EXPECT_NE(one_line_error(o).find("--shard"), std::string::npos);
  }
}

}  // namespace
}  // namespace pdm
