#include "pdm/renderer/video.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "fixtures.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "testing.h"

namespace pdm::renderer {
namespace {

std::string run(const std::string& cmd) {
  std::FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return "";
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr)
    out += buf;
  pclose(pipe);
  return out;
}

// ffprobe's key=value output for the first video stream (and format duration).
std::map<std::string, std::string> probe(const std::filesystem::path& file) {
  const std::string out =
      run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
          "stream=codec_name,pix_fmt,r_frame_rate,nb_read_frames,width,height,"
          "color_space,color_primaries,color_transfer,color_range:format="
          "duration -of default=noprint_wrappers=1 '" +
          file.string() + "'");
  std::map<std::string, std::string> kv;
  std::size_t start = 0;
  while (start < out.size()) {
    const std::size_t end = out.find('\n', start);
    const std::string line = out.substr(start, end - start);
    if (const auto eq = line.find('='); eq != std::string::npos)
      kv[line.substr(0, eq)] = line.substr(eq + 1);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return kv;
}

// Top-level MP4 box types in file order, parsed from the box headers.
std::vector<std::string> top_level_boxes(const std::filesystem::path& file) {
  const std::string bytes = read_file(file);
  std::vector<std::string> boxes;
  std::size_t at = 0;
  while (at + 8 <= bytes.size()) {
    auto byte = [&](std::size_t i) {
      return static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i]));
    };
    std::uint64_t size = byte(at) << 24 | byte(at + 1) << 16 | byte(at + 2) << 8 | byte(at + 3);
    boxes.push_back(bytes.substr(at + 4, 4));
    if (size == 1 && at + 16 <= bytes.size()) {
      size = 0;
      for (int i = 0; i < 8; ++i)
        size = size << 8 | byte(at + 8 + i);
    } else if (size == 0) {
      size = bytes.size() - at;
    }
    if (size < 8) break;
    at += size;
  }
  return boxes;
}

// Luma planes of every decoded frame (ffmpeg CLI), for checking what the composite shows.
std::vector<std::string> decoded_luma(const std::filesystem::path& file, int width, int height) {
  const auto raw = file.parent_path() / "luma.raw";
  run("ffmpeg -v error -y -i '" + file.string() + "' -f rawvideo -pix_fmt gray '" + raw.string() +
      "'");
  const std::string all = read_file(raw);
  std::vector<std::string> frames;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  for (std::size_t at = 0; at + n <= all.size(); at += n)
    frames.push_back(all.substr(at, n));
  return frames;
}

double mean_abs_diff(const std::string& a, const std::string& b, int width, int x0, int x1) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const int x = static_cast<int>(i % width);
    if (x < x0 || x >= x1) continue;
    sum += std::abs(static_cast<int>(static_cast<unsigned char>(a[i])) -
                    static_cast<int>(static_cast<unsigned char>(b[i])));
    ++count;
  }
  return sum / static_cast<double>(count);
}

class VideoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    settings.width = 160;
    settings.height = 90;
    scene.camera.eye_m = {0.0F, -6.0F, 4.0F};
  }
  Character character = Character::load_default();
  RenderScene scene = testing::three_agent_scene();
  RenderSettings settings;
  StimulusOptions options{std::nullopt, &character, false};
};

TEST_F(VideoTest, StimulusIsBrowserFriendlyH264WithTheLongerRunsLength) {
  const FrameSequence reference =
      render_sequence(scene, testing::three_agents(15), settings, &character);  // 0.5 s
  ASSERT_EQ(reference.size(), 15U);
  const auto out = pdm::testing::temp_dir() / "PT-01.mp4";
  const auto summary =
      render_stimulus(scene, testing::three_agents(31), reference, settings, out, options);
  EXPECT_EQ(summary.frame_count, 31U);  // 1.0 s question: the longer run sets the length
  EXPECT_EQ(summary.width, 320);
  auto info = probe(out);
  EXPECT_EQ(info["codec_name"], "h264");
  EXPECT_EQ(info["pix_fmt"], "yuv420p");
  EXPECT_EQ(info["r_frame_rate"], "30/1");
  EXPECT_EQ(info["nb_read_frames"], "31");
  EXPECT_EQ(info["width"], "320");
  EXPECT_EQ(info["height"], "90");
  EXPECT_EQ(info["color_space"], "bt709");
  EXPECT_EQ(info["color_primaries"], "bt709");
  EXPECT_EQ(info["color_transfer"], "bt709");
  EXPECT_EQ(info["color_range"], "tv");
  ASSERT_FALSE(info["duration"].empty());
  EXPECT_NEAR(std::stod(info["duration"]), 31.0 / 30.0, 0.05);
  const auto boxes = top_level_boxes(out);
  const auto moov = std::find(boxes.begin(), boxes.end(), "moov");
  const auto mdat = std::find(boxes.begin(), boxes.end(), "mdat");
  ASSERT_NE(moov, boxes.end());
  ASSERT_NE(mdat, boxes.end());
  EXPECT_LT(moov - boxes.begin(), mdat - boxes.begin()) << "faststart: moov before mdat";
  // no temporary file left beside the output
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(out.parent_path()))
    files += e.is_regular_file();
  EXPECT_EQ(files, 1U);

  // Reference on the left holds its last frame after 0.5 s; the question on the right moves on.
  const auto luma = decoded_luma(out, 320, 90);
  ASSERT_EQ(luma.size(), 31U);
  EXPECT_LT(mean_abs_diff(luma[16], luma[30], 320, 0, 160), 0.5);
  EXPECT_GT(mean_abs_diff(luma[16], luma[30], 320, 160, 320), 1.0);
  EXPECT_GT(mean_abs_diff(luma[2], luma[12], 320, 0, 160), 1.0);  // reference moved before
}

TEST_F(VideoTest, SameInputsGiveByteIdenticalMp4) {
  const FrameSequence reference =
      render_sequence(scene, testing::three_agents(12), settings, &character);
  const auto dir = pdm::testing::temp_dir();
  render_stimulus(scene, testing::three_agents(12), reference, settings, dir / "a.mp4", options);
  render_stimulus(scene, testing::three_agents(12), reference, settings, dir / "b.mp4", options);
  EXPECT_EQ(sha256_file(dir / "a.mp4"), sha256_file(dir / "b.mp4"));
  settings.encoder_threads = 2;  // a different fixed count is reproducible too
  render_stimulus(scene, testing::three_agents(12), reference, settings, dir / "c.mp4", options);
  render_stimulus(scene, testing::three_agents(12), reference, settings, dir / "d.mp4", options);
  EXPECT_EQ(sha256_file(dir / "c.mp4"), sha256_file(dir / "d.mp4"));
}

// x264's AVX-512 code wrote other bytes for the same frames in about 1 % of encodes while another
// thread rendered and encoded (docs/stimuli.md, "Determinism"); stimulus builds do exactly that.
TEST_F(VideoTest, EncodesAreByteIdenticalWhileAnotherThreadRendersAndEncodes) {
  settings.width = 192;
  settings.height = 108;
  settings.msaa_samples = 1;
  const FrameSequence frames =
      render_sequence(scene, testing::three_agents(45), settings, &character);
  const auto dir = pdm::testing::temp_dir();
  std::atomic<bool> stop{false};
  std::jthread busy([&] {
    for (int k = 0; !stop; ++k) {
      const FrameSequence other =
          render_sequence(scene, testing::three_agents(4 + k % 5), settings, &character);
      render_stimulus(scene, testing::three_agents(4 + k % 5), other, settings, dir / "busy.mp4",
                      options);
    }
  });
  std::map<std::string, int> hashes;
  for (int i = 0; i < 300; ++i) {
    encode_sequence(frames, settings, dir / "same.mp4");
    ++hashes[sha256_file(dir / "same.mp4")];
  }
  stop = true;
  EXPECT_EQ(hashes.size(), 1U) << "the same frames gave " << hashes.size()
                               << " different MP4s in 300 encodes";
}

TEST_F(VideoTest, FramesCanBeExportedAsPng) {
  const FrameSequence reference =
      render_sequence(scene, testing::three_agents(5), settings, &character);
  const auto dir = pdm::testing::temp_dir();
  options.frames_dir = dir / "frames";
  render_stimulus(scene, testing::three_agents(5), reference, settings, dir / "v.mp4", options);
  for (int f = 0; f < 5; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", f);
    const std::string png = read_file(dir / "frames" / name);
    ASSERT_GT(png.size(), 100U);
    EXPECT_EQ(png.substr(1, 3), "PNG");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "frames" / "frame_00005.png"));
}

TEST_F(VideoTest, MismatchedReferenceIsAnInputError) {
  const FrameSequence reference =
      render_sequence(scene, testing::three_agents(3), settings, &character);
  settings.width = 200;
  EXPECT_THROW(render_stimulus(scene, testing::three_agents(3), reference, settings,
                               pdm::testing::temp_dir() / "x.mp4", options),
               InputError);
}

TEST_F(VideoTest, OddSizeIsAnInputError) {
  settings.width = 161;
  EXPECT_THROW((void)render_sequence(scene, testing::three_agents(3), settings, &character),
               InputError);
}

}  // namespace
}  // namespace pdm::renderer
