// Colour conversion (swscale), H.264/MP4 encoding (libavcodec/libavformat), PNG export and the
// stimulus composite.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/cpu.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/renderer/video.h"

namespace pdm::renderer {
namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

void check_av(int code, const std::string& what) {
  if (code < 0) throw RuntimeError("video: " + what + ": " + av_error(code));
}

void check_even(int width, int height) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0)
    throw InputError("", 0, "size",
                     "width and height must be positive and even for yuv420p, got " +
                         std::to_string(width) + "x" + std::to_string(height));
}

// BT.709 matrix, limited ("tv") range, for RGB <-> YUV in either direction.
void set_bt709(SwsContext* ctx, bool rgb_to_yuv) {
  const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
  if (rgb_to_yuv)
    sws_setColorspaceDetails(ctx, bt709, 1, bt709, 0, 0, 1 << 16, 1 << 16);
  else
    sws_setColorspaceDetails(ctx, bt709, 0, bt709, 1, 0, 1 << 16, 1 << 16);
}

void copy_half(const YuvFrame& src, YuvFrame& dst, int x_offset) {
  for (int r = 0; r < src.height; ++r)
    std::memcpy(dst.y() + static_cast<std::size_t>(r) * dst.width + x_offset,
                src.y() + static_cast<std::size_t>(r) * src.width,
                static_cast<std::size_t>(src.width));
  const int cw = src.width / 2, dcw = dst.width / 2;
  for (int r = 0; r < src.height / 2; ++r) {
    std::memcpy(dst.u() + static_cast<std::size_t>(r) * dcw + x_offset / 2,
                src.u() + static_cast<std::size_t>(r) * cw, static_cast<std::size_t>(cw));
    std::memcpy(dst.v() + static_cast<std::size_t>(r) * dcw + x_offset / 2,
                src.v() + static_cast<std::size_t>(r) * cw, static_cast<std::size_t>(cw));
  }
}

std::string encode_png(const std::uint8_t* rgb, int linesize, int width, int height) {
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_PNG);
  if (codec == nullptr) throw RuntimeError("video: libavcodec has no PNG encoder");
  AVCodecContext* ctx = avcodec_alloc_context3(codec);
  AVFrame* frame = av_frame_alloc();
  AVPacket* pkt = av_packet_alloc();
  std::string out;
  try {
    ctx->width = width;
    ctx->height = height;
    ctx->pix_fmt = AV_PIX_FMT_RGB24;
    ctx->time_base = {1, 1};
    check_av(avcodec_open2(ctx, codec, nullptr), "open PNG encoder");
    frame->format = AV_PIX_FMT_RGB24;
    frame->width = width;
    frame->height = height;
    check_av(av_frame_get_buffer(frame, 0), "allocate PNG frame");
    for (int r = 0; r < height; ++r)
      std::memcpy(frame->data[0] + static_cast<std::ptrdiff_t>(r) * frame->linesize[0],
                  rgb + static_cast<std::ptrdiff_t>(r) * linesize,
                  static_cast<std::size_t>(width) * 3);
    check_av(avcodec_send_frame(ctx, frame), "encode PNG");
    check_av(avcodec_send_frame(ctx, nullptr), "flush PNG");
    while (avcodec_receive_packet(ctx, pkt) == 0) {
      out.append(reinterpret_cast<const char*>(pkt->data), static_cast<std::size_t>(pkt->size));
      av_packet_unref(pkt);
    }
  } catch (...) {
    av_packet_free(&pkt);
    av_frame_free(&frame);
    avcodec_free_context(&ctx);
    throw;
  }
  av_packet_free(&pkt);
  av_frame_free(&frame);
  avcodec_free_context(&ctx);
  return out;
}

// The x264 SIMD level for the stimulus videos. On CPUs with AVX-512, x264's AVX-512 code wrote a
// different bitstream for identical frames in 1-10 % of encodes when another thread rendered
// or encoded at the same time; limited to AVX2 it wrote the same bytes in every run (measured,
// docs/stimuli.md "Determinism"). The two levels are not bit-exact everywhere: 2 of the 52
// full-size default videos have other bytes at AVX2 than at AVX-512 (each level is
// deterministic on its own). Every CPU
// with AVX-512 has the whole set x264 calls "AVX2" (FMA3, BMI1/2, LZCNT); on other CPUs x264's
// own detection already stays below AVX-512.
std::string x264_cpu_options() {
  if ((av_get_cpu_flags() & AV_CPU_FLAG_AVX512) != 0) return "asm=AVX2";
  return "";
}

// x264 and the muxer log statistics for every file at the default level; errors are reported
// through exceptions instead.
void quiet_libav() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_level(AV_LOG_ERROR); });
}

}  // namespace

void YuvFrame::resize(int w, int h) {
  check_even(w, h);
  width = w;
  height = h;
  data.resize(static_cast<std::size_t>(w) * h * 3 / 2);
}

// ---- YuvConverter ------------------------------------------------------------------------

struct YuvConverter::Impl {
  int width, height;
  SwsContext* ctx = nullptr;
  Impl(int w, int h) : width(w), height(h) {
    check_even(w, h);
    ctx = sws_getContext(w, h, AV_PIX_FMT_RGBA, w, h, AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr,
                         nullptr, nullptr);
    if (ctx == nullptr) throw RuntimeError("video: cannot create the colour converter");
    set_bt709(ctx, true);
  }
  ~Impl() { sws_freeContext(ctx); }
};

YuvConverter::YuvConverter(int width, int height) : impl_(std::make_unique<Impl>(width, height)) {}
YuvConverter::YuvConverter(YuvConverter&&) noexcept = default;
YuvConverter& YuvConverter::operator=(YuvConverter&&) noexcept = default;
YuvConverter::~YuvConverter() = default;

void YuvConverter::convert(const Image& image, YuvFrame& out, int x_offset) {
  if (image.width != impl_->width || image.height != impl_->height)
    throw RuntimeError("video: image size differs from the converter's");
  if (x_offset % 2 != 0 || x_offset + image.width > out.width || image.height > out.height)
    throw RuntimeError("video: image does not fit the target frame");
  // Bottom-up rows: start at the last row and walk backwards.
  const std::uint8_t* src[1] = {image.rgba.data() +
                                static_cast<std::size_t>(image.height - 1) * image.width * 4};
  const int src_stride[1] = {-image.width * 4};
  std::uint8_t* dst[3] = {out.y() + x_offset, out.u() + x_offset / 2, out.v() + x_offset / 2};
  const int dst_stride[3] = {out.width, out.width / 2, out.width / 2};
  sws_scale(impl_->ctx, src, src_stride, 0, image.height, dst, dst_stride);
}

// ---- Mp4Writer ---------------------------------------------------------------------------

// The encoder runs on a thread of its own, which overlaps encoding with the caller's rendering
// of the next frame; at most kQueuedFrames frames wait.
struct Mp4Writer::Impl {
  static constexpr std::size_t kQueuedFrames = 3;
  std::filesystem::path path, temp;
  RenderSettings settings;
  int width = 0, height = 0;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* ctx = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  std::size_t written = 0;
  bool finished = false;

  std::mutex mutex;
  std::condition_variable changed;
  std::deque<YuvFrame> queue;
  std::vector<YuvFrame> spare;
  bool opened = false, closing = false, aborting = false, done = false;
  std::exception_ptr error;
  std::thread thread;

  Impl(const std::filesystem::path& out, int w, int h, const RenderSettings& s)
      : path(out), temp(temp_path_for(out)), settings(s), width(w), height(h) {
    check_even(width, height);
    quiet_libav();
    if (s.fps <= 0 || s.fps > 240) throw InputError("", 0, "fps", "must be in 1..240");
    if (s.crf < 0 || s.crf > 51) throw InputError("", 0, "crf", "must be in 0..51");
    if (!out.parent_path().empty()) std::filesystem::create_directories(out.parent_path());
    thread = std::thread([this] { run(); });
    std::unique_lock lock(mutex);
    changed.wait(lock, [&] { return opened || done; });
    if (error) {
      lock.unlock();
      thread.join();
      release();
      std::rethrow_exception(error);
    }
  }

  ~Impl() {
    if (thread.joinable()) {
      {
        std::lock_guard lock(mutex);
        closing = aborting = true;
      }
      changed.notify_all();
      thread.join();
    }
    release();
    if (!finished) {
      std::error_code ec;
      std::filesystem::remove(temp, ec);
    }
  }

  void release() {
    av_packet_free(&pkt);
    av_frame_free(&frame);
    avcodec_free_context(&ctx);
    if (fmt != nullptr) {
      if (fmt->pb != nullptr) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
      fmt = nullptr;
    }
  }

  // ---- on the encoder thread ----

  void run() {
    try {
      open();
      {
        std::lock_guard lock(mutex);
        opened = true;
      }
      changed.notify_all();
      for (;;) {
        YuvFrame next;
        {
          std::unique_lock lock(mutex);
          changed.wait(lock, [&] { return !queue.empty() || closing; });
          if (aborting) break;
          if (queue.empty()) break;  // closing and nothing left
          next = std::move(queue.front());
          queue.pop_front();
        }
        changed.notify_all();
        encode(next);
        std::lock_guard lock(mutex);
        spare.push_back(std::move(next));
      }
      bool flush = false;
      {
        std::lock_guard lock(mutex);
        flush = !aborting;
      }
      if (flush) {
        check_av(avcodec_send_frame(ctx, nullptr), "flush encoder");
        drain();
        check_av(av_write_trailer(fmt), "write MP4 index");
        avio_closep(&fmt->pb);
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex);
      done = true;
    }
    changed.notify_all();
  }

  void open() {
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (codec == nullptr) throw RuntimeError("video: libavcodec was built without libx264");
    check_av(avformat_alloc_output_context2(&fmt, nullptr, "mp4", temp.string().c_str()),
             "create MP4 muxer");
    fmt->flags |= AVFMT_FLAG_BITEXACT;  // no library version strings that change the bytes
    ctx = avcodec_alloc_context3(codec);
    ctx->width = width;
    ctx->height = height;
    ctx->pix_fmt = AV_PIX_FMT_YUV420P;
    ctx->time_base = {1, settings.fps};
    ctx->framerate = {settings.fps, 1};
    ctx->gop_size = 2 * settings.fps;
    ctx->color_range = AVCOL_RANGE_MPEG;
    ctx->colorspace = AVCOL_SPC_BT709;
    ctx->color_primaries = AVCOL_PRI_BT709;
    ctx->color_trc = AVCOL_TRC_BT709;
    ctx->thread_count = std::max(1, settings.encoder_threads);
    if ((fmt->oformat->flags & AVFMT_GLOBALHEADER) != 0) ctx->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary* opts = nullptr;
    av_dict_set(&opts, "preset", settings.preset.c_str(), 0);
    av_dict_set(&opts, "crf", std::to_string(settings.crf).c_str(), 0);
    av_dict_set(&opts, "profile", "high", 0);
    if (const std::string cpu = x264_cpu_options(); !cpu.empty())
      av_dict_set(&opts, "x264-params", cpu.c_str(), 0);
    const int open = avcodec_open2(ctx, codec, &opts);
    av_dict_free(&opts);
    if (open < 0)
      throw InputError("", 0, "preset",
                       "x264 rejected preset '" + settings.preset + "' or crf " +
                           std::to_string(settings.crf) + ": " + av_error(open));
    stream = avformat_new_stream(fmt, nullptr);
    check_av(avcodec_parameters_from_context(stream->codecpar, ctx), "stream parameters");
    stream->time_base = ctx->time_base;
    stream->avg_frame_rate = ctx->framerate;
    check_av(avio_open(&fmt->pb, temp.string().c_str(), AVIO_FLAG_WRITE), "open " + temp.string());
    AVDictionary* mux = nullptr;
    av_dict_set(&mux, "movflags", "+faststart", 0);
    const int header = avformat_write_header(fmt, &mux);
    av_dict_free(&mux);
    check_av(header, "write MP4 header");
    frame = av_frame_alloc();
    frame->format = AV_PIX_FMT_YUV420P;
    frame->width = width;
    frame->height = height;
    frame->color_range = AVCOL_RANGE_MPEG;
    frame->colorspace = AVCOL_SPC_BT709;
    check_av(av_frame_get_buffer(frame, 0), "allocate frame");
    pkt = av_packet_alloc();
  }

  void drain() {
    for (;;) {
      const int r = avcodec_receive_packet(ctx, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      check_av(r, "encode");
      av_packet_rescale_ts(pkt, ctx->time_base, stream->time_base);
      pkt->stream_index = stream->index;
      check_av(av_interleaved_write_frame(fmt, pkt), "write packet");
    }
  }

  void encode(const YuvFrame& in) {
    check_av(av_frame_make_writable(frame), "frame buffer");
    const std::uint8_t* planes[3] = {in.y(), in.u(), in.v()};
    for (int p = 0; p < 3; ++p) {
      const int w = p == 0 ? in.width : in.width / 2, h = p == 0 ? in.height : in.height / 2;
      for (int r = 0; r < h; ++r)
        std::memcpy(frame->data[p] + static_cast<std::ptrdiff_t>(r) * frame->linesize[p],
                    planes[p] + static_cast<std::ptrdiff_t>(r) * w, static_cast<std::size_t>(w));
    }
    frame->pts = frame_pts++;
    check_av(avcodec_send_frame(ctx, frame), "encode");
    drain();
  }
  std::int64_t frame_pts = 0;

  // ---- on the caller's thread ----

  void write(const YuvFrame& in) {
    if (finished) throw RuntimeError("video: write after finish");
    if (in.width != width || in.height != height)
      throw RuntimeError("video: frame size differs from the video's");
    std::unique_lock lock(mutex);
    changed.wait(lock, [&] { return queue.size() < kQueuedFrames || done; });
    if (error) std::rethrow_exception(error);
    if (done) throw RuntimeError("video: encoder stopped");
    YuvFrame copy;
    if (!spare.empty()) {
      copy = std::move(spare.back());
      spare.pop_back();
    }
    lock.unlock();
    copy.width = in.width;
    copy.height = in.height;
    copy.data.assign(in.data.begin(), in.data.end());
    lock.lock();
    queue.push_back(std::move(copy));
    ++written;
    lock.unlock();
    changed.notify_all();
  }

  void finish() {
    if (finished) return;
    {
      std::lock_guard lock(mutex);
      closing = true;
    }
    changed.notify_all();
    thread.join();
    if (error) std::rethrow_exception(error);
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec)
      throw RuntimeError("video: cannot rename " + temp.string() + " to " + path.string() + ": " +
                         ec.message());
    finished = true;
  }
};

Mp4Writer::Mp4Writer(const std::filesystem::path& path, int width, int height,
                     const RenderSettings& settings)
    : impl_(std::make_unique<Impl>(path, width, height, settings)) {}
Mp4Writer::Mp4Writer(Mp4Writer&&) noexcept = default;
Mp4Writer& Mp4Writer::operator=(Mp4Writer&&) noexcept = default;
Mp4Writer::~Mp4Writer() = default;
void Mp4Writer::write(const YuvFrame& frame) {
  impl_->write(frame);
}
void Mp4Writer::finish() {
  impl_->finish();
}
std::size_t Mp4Writer::frames_written() const {
  return impl_->written;
}

// ---- PNG -----------------------------------------------------------------------------------

void write_png(const std::filesystem::path& path, const YuvFrame& frame) {
  SwsContext* ctx =
      sws_getContext(frame.width, frame.height, AV_PIX_FMT_YUV420P, frame.width, frame.height,
                     AV_PIX_FMT_RGB24, SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (ctx == nullptr) throw RuntimeError("video: cannot create the PNG colour converter");
  set_bt709(ctx, false);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(frame.width) * frame.height * 3);
  const std::uint8_t* src[3] = {frame.y(), frame.u(), frame.v()};
  const int src_stride[3] = {frame.width, frame.width / 2, frame.width / 2};
  std::uint8_t* dst[1] = {rgb.data()};
  const int dst_stride[1] = {frame.width * 3};
  sws_scale(ctx, src, src_stride, 0, frame.height, dst, dst_stride);
  sws_freeContext(ctx);
  write_file_atomic(path, encode_png(rgb.data(), frame.width * 3, frame.width, frame.height));
}

void write_png(const std::filesystem::path& path, const Image& image) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(image.width) * image.height * 3);
  for (int r = 0; r < image.height; ++r)
    for (int x = 0; x < image.width; ++x) {
      const auto p = image.pixel(x, r);
      std::memcpy(&rgb[(static_cast<std::size_t>(r) * image.width + x) * 3], p.data(), 3);
    }
  write_file_atomic(path, encode_png(rgb.data(), image.width * 3, image.width, image.height));
}

// ---- sequences and stimuli ---------------------------------------------------------------

FrameSequence render_sequence(const RenderScene& scene, const sim::Trajectory& trajectory,
                              const RenderSettings& settings, const Character* character) {
  std::optional<Character> owned;
  if (character == nullptr) {
    owned.emplace(settings.character.empty() ? Character::load_default()
                                             : Character::load(settings.character));
    character = &*owned;
  }
  const AnimationPlan plan = plan_animation(scene, trajectory, *character, settings.fps);
  Renderer renderer(settings, *character);
  YuvConverter converter(settings.width, settings.height);
  FrameSequence seq;
  seq.width = settings.width;
  seq.height = settings.height;
  seq.fps = settings.fps;
  seq.frames.resize(plan.frame_count());
  Image image;
  for (std::size_t f = 0; f < plan.frame_count(); ++f) {
    renderer.render(scene, plan, f, image);
    seq.frames[f].resize(settings.width, settings.height);
    converter.convert(image, seq.frames[f]);
  }
  return seq;
}

StimulusSummary render_stimulus(const RenderScene& question_scene,
                                const sim::Trajectory& question_trajectory,
                                const FrameSequence& reference, const RenderSettings& settings,
                                const std::filesystem::path& out_path,
                                const StimulusOptions& options) {
  if (reference.width != settings.width || reference.height != settings.height ||
      reference.fps != settings.fps)
    throw InputError("", 0, "reference",
                     "cached reference frames are " + std::to_string(reference.width) + "x" +
                         std::to_string(reference.height) + " at " + std::to_string(reference.fps) +
                         " fps, settings ask for " + std::to_string(settings.width) + "x" +
                         std::to_string(settings.height) + " at " + std::to_string(settings.fps) +
                         " fps");
  if (reference.size() == 0) throw InputError("", 0, "reference", "has no frames");
  const Character* character = options.character;
  std::optional<Character> owned;
  if (character == nullptr) {
    owned.emplace(settings.character.empty() ? Character::load_default()
                                             : Character::load(settings.character));
    character = &*owned;
  }
  const AnimationPlan plan =
      plan_animation(question_scene, question_trajectory, *character, settings.fps);
  if (options.frames_dir) ensure_writable_directory(*options.frames_dir);
  Renderer renderer(settings, *character);
  YuvConverter converter(settings.width, settings.height);
  const std::size_t frames = std::max(plan.frame_count(), reference.size());
  YuvFrame composite;
  composite.resize(2 * settings.width, settings.height);
  Mp4Writer writer(out_path, composite.width, composite.height, settings);
  std::optional<Progress> progress;
  if (options.progress) {
    progress.emplace("render " + out_path.filename().string(), static_cast<long>(frames));
    progress->set_unit_name("frames");
  }
  Image image;
  for (std::size_t f = 0; f < frames; ++f) {
    // The shorter run holds its last frame: the question half is simply not redrawn.
    if (f < plan.frame_count()) {
      renderer.render(question_scene, plan, f, image);
      converter.convert(image, composite, settings.width);
    }
    copy_half(reference.frames[std::min(f, reference.size() - 1)], composite, 0);
    writer.write(composite);
    if (options.frames_dir) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05zu.png", f);
      write_png(*options.frames_dir / name, composite);
    }
    if (progress) progress->advance(1, 1);
  }
  writer.finish();
  return {frames, static_cast<double>(frames) / settings.fps, composite.width, composite.height};
}

StimulusSummary encode_sequence(const FrameSequence& sequence, const RenderSettings& settings,
                                const std::filesystem::path& out_path) {
  if (sequence.size() == 0) throw InputError("", 0, "sequence", "has no frames");
  RenderSettings s = settings;
  s.fps = sequence.fps;
  Mp4Writer writer(out_path, sequence.width, sequence.height, s);
  for (const auto& f : sequence.frames)
    writer.write(f);
  writer.finish();
  return {sequence.size(), static_cast<double>(sequence.size()) / s.fps, sequence.width,
          sequence.height};
}

}  // namespace pdm::renderer
