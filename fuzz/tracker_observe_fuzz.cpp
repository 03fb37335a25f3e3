// libFuzzer target for the streaming Tracker: any sequence of observe() calls and estimate()
// queries must either work or throw pdm::InputError (never crash, hang or throw anything else),
// and a refused call must leave the Tracker usable.
//
// The input is read as a little program, one command per byte group:
//   'f' n t x0 y0 id0 ... : observe one frame of n pedestrians at time t (doubles and ids are
//                           read raw from the bytes, so NaN, inf, duplicates and time going back
//                           all occur)
//   'e' id                : estimate(id) (unknown ids occur)
//   'a'                   : estimates() and take_frame_dominance()
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/identify/tracker.h"
#include "pdm/regression/model.h"

namespace {

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool done() const { return pos_ >= size_; }
  template <typename T>
  T take() {
    T value{};
    if (pos_ + sizeof(T) <= size_) std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

void observe_frame(pdm::identify::Tracker& tracker, Reader& in) {
  const std::size_t n = in.take<std::uint8_t>() % 8;  // small frames keep each run fast
  const double time_s = in.take<double>();
  std::vector<pdm::identify::Observation> frame(n);
  for (auto& o : frame) {
    o.x_m = in.take<double>();
    o.y_m = in.take<double>();
    o.id = in.take<std::int8_t>();
  }
  tracker.observe(time_s, frame);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const pdm::regression::Model model = pdm::regression::load_model("paper");
  pdm::identify::Tracker tracker(model);
  Reader in(data, size);
  for (int command = 0; command < 64 && !in.done(); ++command) {
    try {
      switch (in.take<char>()) {
        case 'f':
          observe_frame(tracker, in);
          break;
        case 'e':
          (void)tracker.estimate(in.take<std::int8_t>());
          break;
        case 'a':
          (void)tracker.estimates();
          (void)tracker.take_frame_dominance();
          break;
        default:
          break;
      }
    } catch (const pdm::InputError&) {
      // Refused: the tracker must stay usable; the next command checks that.
    }
  }
  return 0;
}
