#pragma once
// Per-video dominance labels from the imported ratings (paper, "Analysis"), with a confidence
// interval and the scale's reliability. Format: docs/formats.md "Labels".
#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pdm/common/motion_parameters.h"
#include "pdm/study/progress.h"

namespace pdm::study {

/// One rater's answers to one video (kRatingItems order; nullopt = not answered).
struct RatingRecord {
  std::string participant;
  std::string video;
  std::array<std::optional<int>, 4> values;
};

/// What labels need to know about a video.
struct VideoInfo {
  std::string id;
  std::string scenario;
  MotionParameters parameters = default_motion_parameters();
};

struct VideoLabel {
  std::string video;
  std::string scenario;
  int n_raters = 0;               ///< raters with at least one answer to this video
  int n_complete = 0;             ///< raters who answered all four items
  std::array<double, 4> means{};  ///< item means over the available answers
  double d = 0;                   ///< ((V_dom + V_conf + 6 - V_sub + 6 - V_with) - 4) / 16
  /// 95 % CI: d ± t(0.975, n-1) · sd(d_r) / sqrt(n) over the complete raters' own d_r (same
  /// formula on one rater's four answers); nullopt when fewer than two complete raters.
  std::optional<double> ci_low, ci_high;
  MotionParameters parameters = default_motion_parameters();
};

/// Scale and inter-rater reliability over a set of videos.
struct Reliability {
  std::string scope;  ///< scenario id, or "all"
  int videos = 0;
  int ratings = 0;  ///< complete (rater, video) records
  int raters = 0;   ///< distinct participants
  /// Cronbach's alpha of the four items over the complete records, Submissive and Withdrawn
  /// reversed (6 - x); sample variances.
  std::optional<double> cronbach_alpha;
  /// One-way random-effects ICC over videos (targets) with each rater's d_r as the measure,
  /// unbalanced (raters differ per video; Shrout & Fleiss 1979 ICC(1) with the effective group
  /// size k0 = (N - Σn_i²/N)/(a-1)): icc1 = ICC(1,1), reliability of a single rating;
  /// icc1k = ICC(1,k) = (MSB - MSW)/MSB, reliability of a video's mean rating.
  std::optional<double> icc1, icc1k;
  double k0 = 0;
};

struct Labels {
  std::vector<VideoLabel> videos;        ///< videos with at least one rating, input order
  std::vector<std::string> unrated;      ///< videos nobody rated (not in labels.csv)
  std::vector<Reliability> reliability;  ///< per scenario (input order), then "all"
};

/// Pure computation (tested against hand calculations).
Labels compute_labels(std::span<const VideoInfo> videos, std::span<const RatingRecord> ratings);

struct LabelOptions {
  std::filesystem::path db = "study.db";
  bool include_excluded = false;  ///< also use flagged assignments
  std::optional<std::filesystem::path> labels_csv;
  std::optional<std::filesystem::path> ratings_csv;  ///< long form participant,video,item,value
  /// Exclusion rules to store before labelling (else the stored ones, else the defaults).
  std::optional<ExclusionRules> rules;
};

/// Recomputes the flags (pdm/study/progress.h rules), reads the database's question stimuli and
/// responses (flagged assignments left out unless include_excluded), computes labels, stores them
/// (tables labels, reliability) and writes the requested CSVs atomically.
Labels make_labels(const LabelOptions& options);

std::string labels_csv_text(const Labels& labels, bool include_excluded);
std::string ratings_csv_text(std::span<const RatingRecord> ratings);

/// Two-sided Student t quantile: the x with P(T <= x) = p for `dof` degrees of freedom.
double student_t_quantile(double p, double dof);

}  // namespace pdm::study
