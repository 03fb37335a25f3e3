#include "pdm/identify/run.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <map>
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

struct Rgb {
  double r, g, b;
};

// Dominance colour ramp (blue = submissive, yellow = dominant; after viridis' end points).
Rgb ramp(double d) {
  static const Rgb stops[] = {{0.27, 0.00, 0.33}, {0.13, 0.57, 0.55}, {0.99, 0.91, 0.14}};
  d = std::clamp(d, 0.0, 1.0) * 2.0;
  const int i = std::min(1, static_cast<int>(d));
  const double t = d - i;
  return {stops[i].r + t * (stops[i + 1].r - stops[i].r),
          stops[i].g + t * (stops[i + 1].g - stops[i].g),
          stops[i].b + t * (stops[i + 1].b - stops[i].b)};
}

cairo_status_t append_png(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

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

std::string tracks_png(const IdentifyResult& result, const TrackSet& tracks) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& r : result.frames) {
    x0 = std::min(x0, r.x_m), x1 = std::max(x1, r.x_m);
    y0 = std::min(y0, r.y_m), y1 = std::max(y1, r.y_m);
  }
  if (result.frames.empty()) x0 = y0 = 0, x1 = y1 = 1;
  const int width = 900, height = 760, margin = 40, bar = 70;
  const double span = std::max({x1 - x0, y1 - y0, 1.0});
  const double scale = std::min((width - 2.0 * margin - bar) / std::max(x1 - x0, 1e-9),
                                (height - 2.0 * margin) / std::max(y1 - y0, 1e-9));
  const double s = std::min(scale, (width - 2.0 * margin - bar) / span * 4.0);
  auto px = [&](double x) { return margin + (x - x0) * s; };
  auto py = [&](double y) { return height - margin - (y - y0) * s; };  // y up
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  // Segments between consecutive frames of the same pedestrian (frames are sorted by frame, id).
  std::map<std::int64_t, const FrameDominance*> previous;
  for (const auto& r : result.frames) {
    auto it = previous.find(r.id);
    if (it != previous.end()) {
      const Rgb c = ramp(r.dominance);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_move_to(cr, px(it->second->x_m), py(it->second->y_m));
      cairo_line_to(cr, px(r.x_m), py(r.y_m));
      cairo_stroke(cr);
    }
    previous[r.id] = &r;
  }
  // Colour bar with labels.
  const double bx = width - bar + 10, by0 = margin, by1 = height - margin;
  for (int i = 0; i < 100; ++i) {
    const Rgb c = ramp(i / 99.0);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    const double ya = by1 - (by1 - by0) * (i + 1) / 100.0;
    cairo_rectangle(cr, bx, ya, 18, (by1 - by0) / 100.0 + 0.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, bx + 22, by0 + 10);
  cairo_show_text(cr, "d=1");
  cairo_move_to(cr, bx + 22, by1);
  cairo_show_text(cr, "d=0");
  // 1 m and 5 m scale bar.
  const double len = s * 5.0;
  cairo_set_line_width(cr, 1.5);
  cairo_move_to(cr, margin, height - 15);
  cairo_line_to(cr, margin + len, height - 15);
  cairo_stroke(cr);
  cairo_move_to(cr, margin + len + 6, height - 11);
  cairo_show_text(cr, "5 m");
  (void)tracks;
  cairo_destroy(cr);
  std::string png;
  cairo_surface_write_to_png_stream(surface, append_png, &png);
  cairo_surface_destroy(surface);
  return png;
}

IdentifyRunReport run_identify(const IdentifyRunOptions& options) {
  ensure_writable_directory(options.out_dir);
  const std::string text = read_file(options.input);
  const TrackSet parsed = parse_tracks(text, options.input.string(), options.import);
  const regression::Model model = regression::load_model(options.model);
  IdentifyRunReport report;
  {
    Progress::set_quiet(!options.progress);
    Progress progress("identify", static_cast<long>(parsed.frames.size()));
    progress.set_unit_name("frames");
    // The Tracker thins denser input to kAnnotationStepS, the step the filter is tuned for.
    report.result = identify_tracks(parsed, model, options.estimator, &progress);
    progress.finish();
  }
  report.tracks = report.result.pedestrians.size();
  report.frames = report.result.timing.frames;
  const bool thinned = report.frames < parsed.frames.size();
  const auto& s = options.estimator;
  std::ostringstream prov;
  prov << "# pdmkit identify format_version=" << kFormatVersion << " tool=pdm " << version() << '\n'
       << "# source=" << options.input.filename().string() << " sha256=" << sha256_hex(text)
       << " model=" << model.name << " seed=" << s.seed
       << " kinematic_members=" << s.kinematic_members
       << " parameter_particles=" << s.parameter_particles
       << " measurement_noise_m=" << format_double(s.measurement_noise_m)
       << " window_s=" << format_double(s.window_s) << '\n';
  auto write = [&](const std::string& name, const std::string& content) {
    const auto path = options.out_dir / name;
    write_file_atomic(path, content);
    report.files.push_back(path);
  };
  write("pedestrians.csv", pedestrians_csv(report.result, prov.str()));
  write("frames.csv", frames_csv(report.result, parsed, prov.str()));
  write("tracks.png", tracks_png(report.result, parsed));
  write("timing.csv", timing_csv(report.result.timing, options.input.filename().string()));

  std::ostringstream out;
  std::size_t counts[3] = {0, 0, 0};
  for (const auto& e : report.result.pedestrians)
    ++counts[static_cast<int>(e.parameters[2].identifiability)];
  out << "identify: " << report.tracks << " pedestrians, " << report.frames << " frames ("
      << track_format_name(options.import.format == TrackFormat::automatic
                               ? detect_track_format(text, options.input.string())
                               : options.import.format)
      << " input, dt " << format_fixed(thinned ? kAnnotationStepS : parsed.nominal_dt_s, 3)
      << " s), model " << model.name << ", seed " << s.seed << "\n";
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
    out << line;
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
  out << line << "wrote " << options.out_dir.string()
      << "/{pedestrians.csv, frames.csv, tracks.png, timing.csv}\n";
  report.summary = out.str();
  return report;
}

}  // namespace pdm::identify
