// libFuzzer target for the trajectory importers: any bytes must either parse or throw
// pdm::InputError (never crash, hang or throw anything else). Each input is tried with format
// detection and with every explicit format.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pdm/common/error.h"
#include "pdm/identify/tracks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  using pdm::identify::TrackFormat;
  for (TrackFormat format :
       {TrackFormat::automatic, TrackFormat::eth, TrackFormat::xy4, TrackFormat::csv}) {
    pdm::identify::ImportOptions options;
    options.format = format;
    try {
      const auto tracks = pdm::identify::parse_tracks(text, "fuzz.txt", options);
      // Invariants of a successful parse.
      for (const auto& t : tracks.tracks)
        for (std::size_t k = 1; k < t.points.size(); ++k)
          if (t.points[k].frame_index <= t.points[k - 1].frame_index) __builtin_trap();
      if (tracks.frames.size() != tracks.times_s.size()) __builtin_trap();
    } catch (const pdm::InputError&) {
    }
  }
  return 0;
}
