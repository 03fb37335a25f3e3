#include "rater_study.h"

#include <nlohmann/json.hpp>

#include "pdm/common/csv.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "testing.h"

namespace pdm::regression::testing {

namespace {

std::vector<PanelVideo> manifest_videos(const std::filesystem::path& path) {
  const auto j = nlohmann::json::parse(read_file(path));
  std::vector<PanelVideo> out;
  for (const auto& e : j.at("entries")) {
    if (e.at("role") != "question") continue;
    PanelVideo v;
    v.id = e.at("id");
    v.scenario = e.at("scenario");
    for (size_t k = 0; k < kMotionParameterCount; ++k)
      v.parameters[k] = e.at("parameters").at(std::string(kMotionParameters[k].key));
    out.push_back(v);
  }
  return out;
}

std::vector<PlanSlot> plan_slots(const std::filesystem::path& path) {
  const CsvTable t = parse_csv_table(read_file(path), path.string());
  std::vector<PlanSlot> out;
  for (const auto& row : t.rows) {
    PlanSlot s;
    s.slot = static_cast<int>(*parse_int(row.fields.at(0)));
    s.scenario = row.fields.at(1);
    for (auto id : split(row.fields.at(2), ';'))
      s.videos.emplace_back(id);
    out.push_back(s);
  }
  return out;
}

}  // namespace

RaterData quick_run_study() {
  const auto tables = pdm::testing::source_dir() / "tests" / "reproduce" / "reference" / "tables";
  const auto videos = manifest_videos(tables / "manifest.json");
  const auto plan = plan_slots(tables / "plan.csv");
  const auto panel = simulate_panel(videos, plan, paper_model(), RaterModel{}, 1);
  const auto ratings = panel_ratings(panel);
  return join_ratings(panel_dataset(videos, ratings), ratings);
}

RaterData synthetic_study(int per_scenario, int participants, int per_participant,
                          const Model& truth, const RaterModel& raters, std::uint64_t seed) {
  const auto videos = uniform_design(per_scenario, seed);
  const auto plan = balanced_plan(videos, participants, per_participant, seed);
  const auto panel = simulate_panel(videos, plan, truth, raters, seed);
  const auto ratings = panel_ratings(panel);
  return join_ratings(panel_dataset(videos, ratings), ratings);
}

void write_cells_csv(const RaterData& data, const std::filesystem::path& path) {
  std::string out = "rater,video,x1,x2,x3,x4,x5,d,submissive,withdrawn,dominant,confident\n";
  for (const auto& c : data.cells) {
    const auto x =
        normalize_motion_parameters(data.videos.rows[static_cast<size_t>(c.video)].parameters);
    out.append(data.raters[static_cast<size_t>(c.rater)])
        .append(",")
        .append(data.videos.rows[static_cast<size_t>(c.video)].video);
    for (double v : x)
      out.append(",").append(format_double(v));
    out.append(",").append(format_double(c.d));
    for (int v : c.items)
      out.append(",").append(std::to_string(v));
    out.append("\n");
  }
  write_file_atomic(path, out);
}

}  // namespace pdm::regression::testing
