#pragma once
// Study-size planning by simulation (docs/model.md "Planning a study's size", `pdm study
// power`): for each cell of a grid of participant counts and videos per scenario, many studies
// are drawn with the synthetic rater panel (uniform design, balanced plan, the truth model) and
// fitted; the cell reports the mean 95 % interval width of every coefficient and the mean LOOCV
// MAE. Squared mean widths are then fitted by w² = a + b / participants per videos-per-scenario
// (label noise falls as 1 / raters, video-level variation does not), which predicts widths
// between and beyond the grid and answers "how many participants for a width of w".
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pdm/regression/model.h"
#include "pdm/regression/panel.h"

namespace pdm::regression {

enum class PowerModel { ols, mixed };

struct PowerOptions {
  std::vector<int> participants{50, 100, 150, 200, 250, 300, 390, 500};
  std::vector<int> videos_per_scenario{12};
  int per_participant = 6;  ///< question videos per participant
  int studies = 100;        ///< simulated studies per grid cell
  Model truth = paper_model();
  RaterModel raters;
  PowerModel model = PowerModel::ols;  ///< ols: the paper's fit; mixed: the LMM (slow LOOCV)
  bool intercept = false;
  double confidence = 0.95;
  std::uint64_t seed = 1;
  int threads = 1;  ///< worker threads; results are bit-identical for any count
};

struct PowerCell {
  int participants = 0;
  int videos_per_scenario = 0;
  std::vector<double> mean_width, sd_width;  ///< per coefficient, over the studies
  double mean_loocv_mae = 0, sd_loocv_mae = 0;
  int studies = 0;
};

/// w² = a + b / participants for one coefficient and one videos-per-scenario value.
struct WidthCurve {
  std::string key;
  int videos_per_scenario = 0;
  double a = 0, b = 0;
  double predict(double participants) const;  ///< sqrt(max(0, a + b / participants))
  /// Smallest participant count with predict(n) <= width; nullopt when a >= width² (more
  /// participants alone cannot reach it: more videos are needed) or it would exceed 1e9.
  std::optional<int> participants_for(double width) const;
};

struct PowerResult {
  std::vector<std::string> keys;  ///< coefficient keys, fit order
  std::vector<PowerCell> cells;   ///< videos_per_scenario major, then participants, as given
  std::vector<WidthCurve> curves;
  const WidthCurve& curve(const std::string& key, int videos_per_scenario) const;
};

/// Runs the grid. `on_study` (optional) is called once per finished study, from any thread.
/// Throws InputError on an empty grid, counts < 1, fewer than 2 studies or a plan the design
/// cannot fill. Same options (any `threads`) => bit-identical result.
PowerResult study_power(const PowerOptions& options,
                        const std::function<void()>& on_study = nullptr);

}  // namespace pdm::regression
