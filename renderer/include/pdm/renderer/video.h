#pragma once
// Frames to video: YUV 4:2:0 frame sequences, the side-by-side stimulus composite (reference on
// the left, question on the right), in-process H.264 encoding to MP4, and PNG frame export.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pdm/renderer/character.h"
#include "pdm/renderer/renderer.h"
#include "pdm/renderer/scene.h"
#include "pdm/sim/trajectory.h"

namespace pdm::renderer {

/// One frame in YUV 4:2:0 (BT.709, limited range): planes Y (width x height), then U and V
/// (width/2 x height/2 each), packed without padding. Width and height are even.
struct YuvFrame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;
  void resize(int w, int h);
  std::uint8_t* y() { return data.data(); }
  std::uint8_t* u() { return data.data() + static_cast<std::size_t>(width) * height; }
  std::uint8_t* v() { return u() + static_cast<std::size_t>(width / 2) * (height / 2); }
  const std::uint8_t* y() const { return data.data(); }
  const std::uint8_t* u() const { return data.data() + static_cast<std::size_t>(width) * height; }
  const std::uint8_t* v() const { return u() + static_cast<std::size_t>(width / 2) * (height / 2); }
};

/// Converts rendered RGBA (bottom-up rows) to YUV 4:2:0 BT.709 limited range with swscale
/// (the flip is free: swscale reads through a negative stride).
class YuvConverter {
 public:
  YuvConverter(int width, int height);
  YuvConverter(YuvConverter&&) noexcept;
  YuvConverter& operator=(YuvConverter&&) noexcept;
  ~YuvConverter();
  /// Writes `image` into `out` at column `x_offset` (even); `out` must be large enough.
  void convert(const Image& image, YuvFrame& out, int x_offset = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A rendered half-frame sequence, kept in memory as YUV 4:2:0: width*height*1.5 bytes per frame
/// (960x540: 0.78 MB; a 20 s reference at 30 fps: 467 MB). It is rendered once per scenario and
/// copied, without re-rendering or re-converting, into each of the scenario's question videos.
struct FrameSequence {
  int width = 0;
  int height = 0;
  int fps = 30;
  std::vector<YuvFrame> frames;
  std::size_t size() const { return frames.size(); }
};

/// Renders every frame of a scene + trajectory (one half of the stimulus).
/// `character` = nullptr loads settings.character (or the default character).
FrameSequence render_sequence(const RenderScene& scene, const sim::Trajectory& trajectory,
                              const RenderSettings& settings, const Character* character = nullptr);

/// H.264 (libx264, yuv420p, BT.709 tags, High profile, GOP 60) in MP4 with +faststart, written to
/// a temporary name beside `path` and renamed on finish(). With a fixed encoder thread count the
/// bytes depend only on the frames and settings (on AVX-512 CPUs x264 is held at its AVX2 level,
/// because its AVX-512 code at times writes other bytes while another encoder runs).
class Mp4Writer {
 public:
  Mp4Writer(const std::filesystem::path& path, int width, int height,
            const RenderSettings& settings);
  Mp4Writer(Mp4Writer&&) noexcept;
  Mp4Writer& operator=(Mp4Writer&&) noexcept;
  ~Mp4Writer();  ///< without finish(), removes the temporary file
  void write(const YuvFrame& frame);
  /// Flushes the encoder, writes the index (moved before the media data) and renames the file.
  void finish();
  std::size_t frames_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a YUV frame as an RGB PNG (libavcodec's PNG encoder), atomically.
void write_png(const std::filesystem::path& path, const YuvFrame& frame);
/// Writes a rendered RGBA image as an RGB PNG, atomically.
void write_png(const std::filesystem::path& path, const Image& image);

struct StimulusOptions {
  std::optional<std::filesystem::path> frames_dir;  ///< also write frame_NNNNN.png here
  const Character* character = nullptr;             ///< nullptr = load from settings
  bool progress = true;                             ///< TTY-aware progress on stderr
};

struct StimulusSummary {
  std::size_t frame_count = 0;
  double duration_s = 0;
  int width = 0;  ///< composite width (2 x settings.width)
  int height = 0;
};

/// Renders the question half for every frame, composes it beside the cached reference half
/// (reference left, question right, same frame time) and encodes the MP4 to `out_path`.
/// When the runs differ in length the shorter side holds its last frame; the video lasts as long
/// as the longer. Throws InputError when the reference's size or fps differs from `settings`.
StimulusSummary render_stimulus(const RenderScene& question_scene,
                                const sim::Trajectory& question_trajectory,
                                const FrameSequence& reference, const RenderSettings& settings,
                                const std::filesystem::path& out_path,
                                const StimulusOptions& options = {});

/// Encodes one frame sequence on its own (e.g. the reference video).
StimulusSummary encode_sequence(const FrameSequence& sequence, const RenderSettings& settings,
                                const std::filesystem::path& out_path);

}  // namespace pdm::renderer
