#include "pdm/identify/run.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/identify/tracker.h"
#include "pdm/regression/model.h"

namespace pdm::identify {
namespace {

std::string f6(double v) {
  return format_double(std::round(v * 1e6) / 1e6);
}

}  // namespace

std::string identify_provenance(const std::string& source_name, std::string_view source_text,
                                const std::string& model_name, const EstimatorSettings& s) {
  std::ostringstream prov;
  prov << "# pdmkit identify format_version=" << kFormatVersion << " tool=pdm " << version() << '\n'
       << "# source=" << source_name << " sha256=" << sha256_hex(source_text)
       << " model=" << model_name << " seed=" << s.seed
       << " kinematic_members=" << s.kinematic_members
       << " measurement_noise_m=" << format_double(s.measurement_noise_m)
       << " window_s=" << format_double(s.window_s) << '\n';
  return prov.str();
}

std::string pedestrians_csv(const IdentifyResult& result, const std::string& provenance) {
  std::ostringstream out;
  out << provenance;
  out << "id,frames_seen,first_time_s,last_time_s,observed_speed_mps";
  for (const auto& info : kMotionParameters)
    out << ',' << info.key << ',' << info.key << "_sd," << info.key << "_evidence";
  out << ",outside_study_box,dominance,dominance_sd,dominance_p05,dominance_p95\n";
  for (const auto& e : result.pedestrians) {
    out << e.id << ',' << e.frames_seen << ',' << f6(e.first_time_s) << ',' << f6(e.last_time_s)
        << ',' << f6(e.mean_speed_mps);
    std::string outside;
    for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
      const auto& p = e.parameters[k];
      out << ',' << f6(p.mean) << ',' << f6(p.sd) << ',' << identifiability_name(p.identifiability);
      if (p.outside_study_box) {
        if (!outside.empty()) outside += ';';
        outside += kMotionParameters[k].key;
      }
    }
    out << ',' << outside << ',' << f6(e.dominance) << ',' << f6(e.dominance_sd) << ','
        << f6(e.dominance_low) << ',' << f6(e.dominance_high) << '\n';
  }
  return out.str();
}

std::string frames_csv(const IdentifyResult& result, const TrackSet& tracks,
                       const std::string& provenance) {
  std::ostringstream out;
  out << provenance << "frame,time_s,id,x,y,d,d_sd\n";
  for (const auto& r : result.frames)
    out << tracks.frames[r.frame_index] << ',' << f6(tracks.times_s[r.frame_index]) << ',' << r.id
        << ',' << format_double(r.x_m) << ',' << format_double(r.y_m) << ',' << f6(r.dominance)
        << ',' << f6(r.dominance_sd) << '\n';
  return out.str();
}

std::string timing_csv(const IdentifyTiming& timing, const std::string& scenario) {
  std::ostringstream out;
  out << "scenario,analysed_pedestrians,input_frames,avg_time_motion_model_s,"
         "avg_time_dominance_s,threads,orca_evaluations\n"
      << csv_escape(scenario) << ',' << timing.pedestrians << ',' << timing.frames << ','
      << format_double(timing.motion_model_s_per_frame) << ','
      << format_double(timing.dominance_s_per_frame) << ',' << timing.threads << ','
      << timing.orca_evaluations << '\n';
  return out.str();
}

namespace {

IdentifyResult estimate_with_progress(const TrackSet& parsed, const regression::Model& model,
                                      const IdentifyRunOptions& options) {
  // Progress is this call's own: other calls and the process-wide quiet flag are untouched.
  std::optional<Progress> progress;
  if (options.progress) {
    progress.emplace("identify", static_cast<long>(parsed.frames.size()));
    progress->set_unit_name("frames");
  }
  // The Tracker thins denser input to kAnnotationStepS, the step the filter is tuned for.
  IdentifyResult result =
      identify_tracks(parsed, model, options.estimator, progress ? &*progress : nullptr);
  if (progress) progress->finish();
  return result;
}

void write_outputs(const IdentifyRunOptions& options, const std::string& text,
                   const TrackSet& parsed, const regression::Model& model,
                   IdentifyRunReport& report) {
  const std::string provenance =
      identify_provenance(options.input.filename().string(), text, model.name, options.estimator);
  auto write = [&](const std::string& name, const std::string& content) {
    const auto path = options.out_dir / name;
    write_file_atomic(path, content);
    report.files.push_back(path);
  };
  write("pedestrians.csv", pedestrians_csv(report.result, provenance));
  write("frames.csv", frames_csv(report.result, parsed, provenance));
  if (options.draw_tracks) write("tracks.png", options.draw_tracks(report.result, parsed));
  write("timing.csv", timing_csv(report.result.timing, options.input.filename().string()));
}

// One table row: preferred speed, horizon and radius as mean±sd with the evidence mark, then d.
std::string pedestrian_line(const PedestrianEstimate& e) {
  auto param = [&](std::size_t k, int decimals) {
    const auto& p = e.parameters[k];
    std::string t = format_fixed(p.mean, decimals) + "±" + format_fixed(p.sd, decimals);
    t += p.identifiability == Identifiability::identified ? "  "
         : p.identifiability == Identifiability::weak     ? " ~"
                                                          : " -";
    return t;
  };
  char line[200];
  std::snprintf(line, sizeof line, "%5lld %6zu  %-16s  %-16s  %-14s %.2f [%.2f, %.2f]\n",
                static_cast<long long>(e.id), e.frames_seen, param(4, 2).c_str(),
                param(2, 1).c_str(), param(3, 2).c_str(), e.dominance, e.dominance_low,
                e.dominance_high);
  return line;
}

std::string run_summary(const IdentifyRunOptions& options, const std::string& text,
                        const TrackSet& parsed, const regression::Model& model,
                        const IdentifyRunReport& report) {
  const bool thinned = report.frames < parsed.frames.size();
  std::ostringstream out;
  std::size_t counts[3] = {0, 0, 0};
  for (const auto& e : report.result.pedestrians)
    ++counts[static_cast<int>(e.parameters[2].identifiability)];
  out << "identify: " << report.tracks << " pedestrians, " << report.frames << " frames ("
      << track_format_name(options.import.format == TrackFormat::automatic
                               ? detect_track_format(text, options.input.string())
                               : options.import.format)
      << " input, dt " << format_fixed(thinned ? kAnnotationStepS : parsed.nominal_dt_s, 3)
      << " s), model " << model.name << ", seed " << options.estimator.seed << "\n";
  if (thinned)
    out << "  input thinned from " << parsed.frames.size() << " frames (dt "
        << format_fixed(parsed.nominal_dt_s, 3) << " s) to one frame per "
        << format_fixed(kAnnotationStepS, 1)
        << " s: the filter is tuned for that annotation rate (docs/identify.md)\n";
  out << "   id frames  pref_speed        horizon           radius         d [5%, 95%]\n";
  std::size_t shown = 0;
  for (const auto& e : report.result.pedestrians) {
    if (shown++ == 12) {
      out << "  ... (" << report.result.pedestrians.size() - 12 << " more in pedestrians.csv)\n";
      break;
    }
    out << pedestrian_line(e);
  }
  out << "  (~ weak evidence, - no evidence: posterior is the prior)\n";
  out << "  planning horizon identified for " << counts[2] << ", weak " << counts[1] << ", none "
      << counts[0] << "\n";
  const auto& t = report.result.timing;
  char line[200];
  std::snprintf(line, sizeof line,
                "timing: %zu pedestrians, %zu frames, motion model %.3g s/frame, dominance %.3g "
                "s/frame (%d threads)\n",
                t.pedestrians, t.frames, t.motion_model_s_per_frame, t.dominance_s_per_frame,
                t.threads);
  out << line << "wrote " << options.out_dir.string() << "/{";
  for (std::size_t i = 0; i < report.files.size(); ++i)
    out << (i > 0 ? ", " : "") << report.files[i].filename().string();
  out << "}\n";
  return out.str();
}

}  // namespace

IdentifyRunReport run_identify(const IdentifyRunOptions& options) {
  // Read -> estimate -> write -> summarise.
  ensure_writable_directory(options.out_dir);
  const std::string text = read_file(options.input);
  const TrackSet parsed = parse_tracks(text, options.input.string(), options.import);
  const regression::Model model = regression::load_model(options.model);
  IdentifyRunReport report;
  report.result = estimate_with_progress(parsed, model, options);
  report.tracks = report.result.pedestrians.size();
  report.frames = report.result.timing.frames;
  write_outputs(options, text, parsed, model, report);
  report.summary = run_summary(options, text, parsed, model, report);
  return report;
}

}  // namespace pdm::identify
