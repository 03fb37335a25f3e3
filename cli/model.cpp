// `pdm model predict|show`: dominance from motion parameters with a PDM model file (or the
// built-in paper model). Predictions are reported raw; docs/model.md gives the clamping policy.
#include "pdm/regression/model.h"

#include <cstdio>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "verbs.h"

namespace pdm::cli {

namespace {

struct PredictArgs {
  std::string model = "paper", set, params, scenario;
};

void run_predict(const PredictArgs& o) {
  const auto m = regression::load_model(o.model);
  if (!o.set.empty() && !o.params.empty())
    throw InputError("give either --set or --params, not both");
  const auto p = o.params.empty() ? regression::parse_parameter_assignments(o.set, m)
                                  : regression::parse_parameter_list(o.params);
  const auto r = regression::predict(m, p, o.scenario);
  std::printf("d = %s\n", format_double(r.d).c_str());
  std::string x;
  for (double v : r.x)
    x += (x.empty() ? "" : ", ") + format_fixed(v, 4);
  std::printf("x = (%s)\n", x.c_str());
  if (r.outside_unit)
    std::printf(
        "note: d is outside [0, 1] (raw value reported; uses that need a [0, 1] "
        "dominance clamp it to %s)\n",
        format_double(regression::clamp_dominance(r.d)).c_str());
  for (const auto& key : r.outside_range)
    std::printf("note: %s is outside the study's range (extrapolation)\n", key.c_str());
}

struct ShowArgs {
  std::string model = "paper";
};

void run_show(const ShowArgs& o) {
  std::fputs(regression::describe_model(regression::load_model(o.model)).c_str(), stdout);
}

}  // namespace

void register_model(CLI::App& app) {
  auto& model = noun(app, "model");
  auto [predict, o] = add_verb<PredictArgs>(model, "predict", run_predict);
  predict->add_option("--model", o.model, "paper (built in) or a model.json")
      ->capture_default_str();
  predict->add_option("--set", o.set,
                      "key=value list, e.g. planning_horizon=4,pref_speed=2 (others: defaults)");
  predict->add_option("--params", o.params,
                      "all five values: neighbor_dist,max_neighbors,planning_horizon,radius,"
                      "pref_speed");
  predict->add_option("--scenario", o.scenario, "use this scenario's fit when the model has one");
  auto [show, s] = add_verb<ShowArgs>(model, "show", run_show);
  show->add_option("--model", s.model, "paper (built in) or a model.json")->capture_default_str();
}

}  // namespace pdm::cli
