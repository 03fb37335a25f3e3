// libFuzzer target for the trajectory importers, the homography reader and the TrackSet
// validator: any bytes must either parse or throw pdm::InputError (never crash, hang or throw
// anything else).
//
// Input layout:
// * "%%T" + bytes: a hand-built TrackSet decoded from the bytes (hostile frame indices, times,
//   ids, positions) goes through validate_tracks; a TrackSet it accepts must survive
//   subsample_tracks.
// * otherwise, optionally "<homography text>\n%%H\n<track text>": the first part is parsed as a
//   3x3 homography and, when it parses, the tracks are read as pixels through it. The track text
//   is tried with format detection and every explicit format, each without and with --units cm
//   and --fps 16. Every TrackSet the importer returns must pass validate_tracks.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string_view>

#include "pdm/common/error.h"
#include "pdm/identify/homography.h"
#include "pdm/identify/tracks.h"

namespace {

using pdm::identify::ImportOptions;
using pdm::identify::LengthUnit;
using pdm::identify::TrackFormat;
using pdm::identify::TrackSet;

// Reads fixed-size values from the front of the bytes; zeros once they run out.
struct ByteReader {
  std::string_view bytes;
  template <typename T>
  T take() {
    T value{};
    const std::size_t n = std::min(sizeof(T), bytes.size());
    std::memcpy(&value, bytes.data(), n);
    bytes.remove_prefix(n);
    return value;
  }
};

TrackSet decode_track_set(std::string_view bytes) {
  ByteReader in{bytes};
  TrackSet set;
  set.source = "fuzz";
  const std::size_t frames = in.take<std::uint8_t>() % 16;
  for (std::size_t k = 0; k < frames; ++k) {
    set.frames.push_back(in.take<std::int8_t>());
    set.times_s.push_back(in.take<double>());
  }
  if (in.take<std::uint8_t>() % 8 == 0 && !set.times_s.empty()) set.times_s.pop_back();
  set.nominal_dt_s = in.take<double>();
  const std::size_t tracks = in.take<std::uint8_t>() % 8;
  for (std::size_t t = 0; t < tracks; ++t) {
    pdm::identify::Track track;
    track.id = in.take<std::int8_t>();
    const std::size_t points = in.take<std::uint8_t>() % 8;
    for (std::size_t p = 0; p < points; ++p) {
      const std::size_t frame_index = in.take<std::uint8_t>();
      track.points.push_back({frame_index, in.take<double>(), in.take<double>()});
    }
    set.tracks.push_back(std::move(track));
  }
  return set;
}

void fuzz_validator(std::string_view bytes) {
  const TrackSet set = decode_track_set(bytes);
  try {
    pdm::identify::validate_tracks(set);
  } catch (const pdm::InputError&) {
    return;
  }
  const TrackSet thinned = pdm::identify::subsample_tracks(set, 0.4);
  pdm::identify::validate_tracks(thinned);  // still valid; an exception here aborts the run
}

void check_parsed(const TrackSet& tracks) {
  try {
    pdm::identify::validate_tracks(tracks);
  } catch (const pdm::InputError&) {
    __builtin_trap();  // the importer returned a TrackSet that breaks the contract
  }
}

void fuzz_import(std::string_view text, const std::optional<pdm::identify::Homography>& h) {
  for (TrackFormat format : {TrackFormat::automatic, TrackFormat::eth, TrackFormat::xy4,
                             TrackFormat::csv, TrackFormat::petrack})
    for (int variant = 0; variant < 2; ++variant) {
      ImportOptions options;
      options.format = format;
      options.homography = h;
      if (variant == 1) {
        options.units = LengthUnit::cm;
        options.fps = 16;
      }
      try {
        check_parsed(pdm::identify::parse_tracks(text, "fuzz.txt", options));
      } catch (const pdm::InputError&) {
      }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  if (text.starts_with("%%T")) {
    fuzz_validator(text.substr(3));
    return 0;
  }
  std::optional<pdm::identify::Homography> homography;
  if (const std::size_t split = text.find("\n%%H\n"); split != std::string_view::npos) {
    try {
      homography = pdm::identify::parse_homography(text.substr(0, split), "H.txt");
    } catch (const pdm::InputError&) {
    }
    if (homography) {
      try {
        (void)homography->inverse();
      } catch (const pdm::InputError&) {
        __builtin_trap();  // parse_homography accepted a matrix it cannot invert
      }
    }
    text.remove_prefix(split + 5);
  }
  fuzz_import(text, homography);
  return 0;
}
