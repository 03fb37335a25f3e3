// `pdm identify`: per-pedestrian motion parameters and dominance from observed trajectories
// (ETH obsmat, frame-id-x-y text, CSV, PeTrack; metres, cm, mm or pixels with a homography).
// docs/identify.md describes the method and the outputs.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/identify/run.h"
#include "pdm/report/identify_figure.h"
#include "verbs.h"

namespace pdm::cli {

namespace {

struct IdentifyOptions {
  identify::IdentifyRunOptions run;
  std::string format = "auto";
  double fps = 0;
  std::string units;
  std::string homography;
  std::vector<std::string> columns;
  bool quiet = false;
  CLI::Option* fps_option = nullptr;  // set: --fps was given
};

void add_input_options(CLI::App* cmd, IdentifyOptions& o) {
  cmd->add_option("TRAJECTORIES", o.run.input,
                  "obsmat.txt, frame-id-x-y text, CSV or PeTrack id-frame-x-y-z text")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", o.run.out_dir, "output folder")->required();
  cmd->add_option("--format", o.format, "auto|eth|xy4|csv|petrack")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "eth", "xy4", "csv", "petrack"}));
  o.fps_option = cmd->add_option("--fps", o.fps,
                                 "frame-number rate (frames/s); ETH default 15 (seq_eth); "
                                 "petrack: required; xy4/csv: t = frame/fps");
  cmd->add_option("--units", o.units,
                  "m|cm|mm: unit of the positions (default m; petrack: its x/cm header)")
      ->check(CLI::IsMember({"m", "cm", "mm"}));
  cmd->add_option("--homography", o.homography,
                  "H.txt (3 rows of 3): positions are pixels, world = H [x y 1]^T (ETH/UCY)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--dt", o.run.import.dt_s,
                  "seconds between consecutive annotations (xy4/csv without --fps or time column)")
      ->capture_default_str();
  cmd->add_option("--columns", o.columns,
                  "CSV column names, e.g. id=person x=east y=north time=t frame=f")
      ->delimiter(',');
}

void add_estimator_options(CLI::App* cmd, IdentifyOptions& o) {
  cmd->add_option("--model", o.run.model, "paper (built in) or a model.json")
      ->capture_default_str();
  cmd->add_option("--seed", o.run.estimator.seed, "seed (per pedestrian: hash(seed, id))")
      ->capture_default_str();
  cmd->add_option("--threads", o.run.estimator.threads,
                  "worker threads (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_option("--noise", o.run.estimator.measurement_noise_m,
                  "position measurement noise sigma (m)")
      ->capture_default_str();
  cmd->add_option("--window", o.run.estimator.window_s, "evidence memory (s)")
      ->capture_default_str();
  cmd->add_option("--members", o.run.estimator.kinematic_members, "EAKF members per pedestrian")
      ->capture_default_str();
  cmd->add_flag("--orca-kinematics", o.run.estimator.orca_kinematics,
                "EAKF members also move with ORCA among neighbours (worse speed estimates)");
  cmd->add_flag("-q,--quiet", o.quiet, "no progress output");
}

/// --columns key=name pairs into the import's CSV column map.
void apply_column_names(const std::vector<std::string>& columns, identify::ImportOptions& import) {
  for (const auto& c : columns) {
    const auto eq = c.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == c.size())
      throw InputError("--columns: expected key=name (keys: frame, time, id, x, y), got '" + c +
                       "'");
    const std::string key = c.substr(0, eq);
    if (key != "frame" && key != "time" && key != "id" && key != "x" && key != "y")
      throw InputError("--columns: unknown key '" + key + "' (expected frame, time, id, x or y)");
    import.csv_columns[key] = c.substr(eq + 1);
  }
}

void run(IdentifyOptions& o) {
  o.run.import.format = identify::parse_track_format(o.format);
  if (o.fps_option->count() > 0) o.run.import.fps = o.fps;
  if (!o.units.empty()) o.run.import.units = identify::parse_length_unit(o.units);
  if (!o.homography.empty()) o.run.import.homography = identify::read_homography(o.homography);
  apply_column_names(o.columns, o.run.import);
  o.run.progress = !o.quiet;
  o.run.draw_tracks = report::identify_tracks_png;
  const auto report = identify::run_identify(o.run);
  std::fputs(report.summary.c_str(), stdout);
}

}  // namespace

void register_identify(CLI::App& app) {
  auto [cmd, o] = add_verb<IdentifyOptions>(app, "identify", run);
  add_input_options(cmd, o);
  add_estimator_options(cmd, o);
}

}  // namespace pdm::cli
