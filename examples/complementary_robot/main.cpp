// complementary_robot: the paper's socially-aware robot in one call. Given the dominance of the
// pedestrians around it, the robot wants d_des = mean_i (1 - d_i) and takes the motion
// parameters closest to its nominal ones that give that dominance under the paper's PDM.
//
//   complementary_robot D1 [D2 ...]     dominances in [0, 1] (e.g. identify_dominance's column)
//   complementary_robot -               the same, whitespace-separated, from standard input
//
// See docs/runtime-api.md.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/motion_parameters.h"
#include "pdm/common/text.h"
#include "pdm/navigation/complementary.h"
#include "pdm/navigation/crowd.h"

namespace {

std::vector<pdm::navigation::ObservedPedestrian> read_dominances(int argc, char** argv) {
  std::vector<std::string> words;
  if (argc == 2 && std::string(argv[1]) == "-") {
    for (std::string w; std::cin >> w;)
      words.push_back(w);
  } else {
    for (int i = 1; i < argc; ++i)
      words.emplace_back(argv[i]);
  }
  if (words.empty()) throw pdm::InputError("usage: complementary_robot D1 [D2 ...] | -");
  std::vector<pdm::navigation::ObservedPedestrian> out;
  for (size_t i = 0; i < words.size(); ++i) {
    const auto d = pdm::parse_double(words[i]);
    if (!d || !(*d >= 0.0 && *d <= 1.0))
      throw pdm::InputError("", 0, "dominance " + std::to_string(i + 1),
                            "expected a number in [0, 1], got \"" + words[i] + "\"");
    out.push_back({*d, 0.0, 0.0});  // distance and bearing only matter with a weighting
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  return pdm::report_errors("complementary_robot", [&] {
    const auto pedestrians = read_dominances(argc, argv);
    const double d_des = *pdm::navigation::desired_dominance(pedestrians);
    const auto paper = pdm::regression::paper_model();  // D = (0.01, -0.07, -0.41, 0.05, 0.14)
    const auto robot = pdm::navigation::CrowdSettings::default_robot_profile();
    const auto solution = pdm::navigation::solve_complementary(paper, robot, d_des);

    std::printf("pedestrians %zu, desired robot dominance d_des = %s\n", pedestrians.size(),
                pdm::format_fixed(d_des, 4).c_str());
    std::printf("%-18s %10s %10s %6s\n", "parameter", "nominal", "robot", "unit");
    for (size_t k = 0; k < pdm::kMotionParameterCount; ++k) {
      const auto& info = pdm::kMotionParameters[k];
      std::printf("%-18s %10s %10s %6s\n", std::string(info.key).c_str(),
                  pdm::format_fixed(robot.nominal[k], 3).c_str(),
                  pdm::format_fixed(solution.parameters[k], 3).c_str(),
                  std::string(info.unit).c_str());
    }
    std::printf("achieved dominance %s (%s; reachable range %s .. %s)\n",
                pdm::format_fixed(solution.achieved_dominance, 4).c_str(),
                solution.reachable ? "reachable" : "NOT reachable, nearest reachable value",
                pdm::format_fixed(solution.reachable_min, 4).c_str(),
                pdm::format_fixed(solution.reachable_max, 4).c_str());
    if (!solution.note.empty()) std::printf("note: %s\n", solution.note.c_str());
    return 0;
  });
}
