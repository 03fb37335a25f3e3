#pragma once
// What the PDM is fitted to: one row per question video (its five motion parameters and its
// dominance label d), and optionally the individual ratings the labels came from (for the
// rater-cluster bootstrap). Readers for the labels and long-ratings CSVs of docs/formats.md.
#include <array>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/common/motion_parameters.h"

namespace pdm::regression {

/// One question video with its label.
struct Observation {
  std::string video;            ///< e.g. "PT-03"
  std::string scenario;         ///< e.g. "pass_through"
  MotionParameters parameters;  ///< raw values in the units of docs/study-design.md
  double d = 0;                 ///< dominance label (nominally in [0, 1])
  long line = 0;                ///< source line, for error messages (0 when not from a file)
};

struct Dataset {
  std::vector<Observation> rows;
  std::string source;  ///< file name for error messages
  std::string sha256;  ///< SHA-256 of the source bytes (empty when built in memory)
};

/// The four rating items in the paper's order; values are 1..5.
enum class Item { submissive = 0, withdrawn = 1, dominant = 2, confident = 3 };
inline constexpr std::array<std::string_view, 4> kItemKeys{"submissive", "withdrawn", "dominant",
                                                           "confident"};

/// One answer of one participant to one item of one video (long form).
struct Rating {
  std::string participant;
  std::string video;
  Item item = Item::dominant;
  int value = 3;  ///< 1..5
};

/// d = ((V_dom + V_conf + 6 - V_sub + 6 - V_with) - 4) / 16 from the four item means (paper,
/// "Analysis"). Means are on the 1..5 scale; the result is in [0, 1] when they are.
double dominance_label(double mean_submissive, double mean_withdrawn, double mean_dominant,
                       double mean_confident);

/// Item means per video; videos with no ratings of some item are absent.
struct ItemMeans {
  std::array<double, 4> mean{};  ///< by Item
  std::array<int, 4> count{};
  double d() const { return dominance_label(mean[0], mean[1], mean[2], mean[3]); }
};
std::map<std::string, ItemMeans> item_means(std::span<const Rating> ratings);

/// Parses a labels CSV (docs/formats.md "Labels"): needs the columns video, scenario, d and the
/// five parameter keys; other columns are ignored. Throws InputError naming file, line and field.
Dataset parse_labels_csv(std::string_view text, std::string_view source);
Dataset read_labels_csv(const std::string& path);

/// Parses a long ratings CSV `participant,video,item,value`. Throws InputError on bad rows.
std::vector<Rating> parse_ratings_csv(std::string_view text, std::string_view source);
std::vector<Rating> read_ratings_csv(const std::string& path);

}  // namespace pdm::regression
