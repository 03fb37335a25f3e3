#include "pdm/study/manifest.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"

namespace pdm::study {
namespace {

using Json = nlohmann::ordered_json;
constexpr std::string_view kManifestFormat = "pdmkit-stimulus-manifest";

bool is_hex_sha256(std::string_view s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!std::isxdigit(static_cast<unsigned char>(c)) ||
        std::isupper(static_cast<unsigned char>(c)))
      return false;
  return true;
}

// Reads manifest JSON with errors naming "<file>: entries[i] (<id>).<field>".
class EntryReader {
 public:
  EntryReader(std::string_view source, const Json& object, std::string where)
      : source_(source), object_(object), where_(std::move(where)) {}

  [[noreturn]] void fail(std::string_view field, const std::string& message) const {
    throw InputError(std::string(source_), 0, where_ + "." + std::string(field), message);
  }
  const Json& get(std::string_view field) const {
    auto it = object_.find(std::string(field));
    if (it == object_.end()) fail(field, "missing");
    return *it;
  }
  std::string string(std::string_view field) const {
    const Json& v = get(field);
    if (!v.is_string()) fail(field, "expected a string, got " + v.dump());
    return v.get<std::string>();
  }
  std::optional<std::string> optional_string(std::string_view field) const {
    auto it = object_.find(std::string(field));
    if (it == object_.end() || it->is_null()) return std::nullopt;
    if (!it->is_string()) fail(field, "expected a string or null, got " + it->dump());
    return it->get<std::string>();
  }
  double number(std::string_view field) const {
    const Json& v = get(field);
    if (!v.is_number()) fail(field, "expected a number, got " + v.dump());
    return v.get<double>();
  }
  std::uint64_t unsigned_integer(std::string_view field) const {
    const Json& v = get(field);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
      fail(field, "expected a non-negative integer, got " + v.dump());
    return v.get<std::uint64_t>();
  }

 private:
  std::string_view source_;
  const Json& object_;
  std::string where_;
};

// parameters: the five motion parameters, each in its range.
void read_parameters(std::string_view source, const EntryReader& r, const std::string& where,
                     ManifestEntry& e) {
  const Json& params = r.get("parameters");
  if (!params.is_object()) r.fail("parameters", "expected an object");
  EntryReader pr(source, params, where + ".parameters");
  for (size_t k = 0; k < kMotionParameterCount; ++k) {
    const auto& info = kMotionParameters[k];
    const double v = pr.number(info.key);
    if (!(v >= info.min && v <= info.max))
      pr.fail(info.key, "expected a value in [" + format_double(info.min) + ", " +
                            format_double(info.max) + "] " + std::string(info.unit) + ", got " +
                            format_double(v));
    if (info.integer && v != std::floor(v)) pr.fail(info.key, "expected an integer");
    e.parameters[k] = v;
  }
  if (params.size() != kMotionParameterCount)
    r.fail("parameters", "expected exactly the five motion parameters (docs/formats.md)");
}

// x: the normalised parameters, which must match `parameters`.
void read_normalized(const EntryReader& r, ManifestEntry& e) {
  const Json& x = r.get("x");
  if (!x.is_array() || x.size() != kMotionParameterCount)
    r.fail("x", "expected an array of 5 numbers");
  const MotionParameters expected = normalize_motion_parameters(e.parameters);
  for (size_t k = 0; k < kMotionParameterCount; ++k) {
    if (!x[k].is_number()) r.fail("x[" + std::to_string(k) + "]", "expected a number");
    e.x[k] = x[k].get<double>();
    if (std::abs(e.x[k] - expected[k]) > 1e-9)
      r.fail("x[" + std::to_string(k) + "]", "does not match parameters." +
                                                 std::string(kMotionParameters[k].key) +
                                                 " (expected " + format_double(expected[k]) + ")");
  }
}

// The id a role requires: <scenario's reference id>, or <code>-<NN> for a question video.
void check_id(const EntryReader& r, const ManifestEntry& e) {
  if (e.role == VideoRole::reference) {
    const std::string want_id = reference_video_id(e.scenario);
    if (e.id != want_id)
      r.fail("id", "expected \"" + want_id + "\" for the reference of " + e.scenario);
    return;
  }
  const std::string prefix = scenario_code(e.scenario) + "-";
  const auto n = e.id.size() > prefix.size() && e.id.starts_with(prefix)
                     ? parse_int(std::string_view(e.id).substr(prefix.size()))
                     : std::nullopt;
  if (!n || *n < 1) r.fail("id", "expected \"" + prefix + "<NN>\" for a question video");
}

ManifestEntry read_entry(std::string_view source, const Json& j, size_t index) {
  std::string where = "entries[" + std::to_string(index) + "]";
  if (!j.is_object()) throw InputError(std::string(source), 0, where, "expected an object");
  if (auto it = j.find("id"); it != j.end() && it->is_string())
    where += " (" + it->get<std::string>() + ")";
  EntryReader r(source, j, where);
  ManifestEntry e;
  e.id = r.string("id");
  e.scenario = r.string("scenario");
  if (e.scenario.empty()) r.fail("scenario", "must not be empty");
  const std::string role = r.string("role");
  if (role == "question")
    e.role = VideoRole::question;
  else if (role == "reference")
    e.role = VideoRole::reference;
  else
    r.fail("role", "expected \"question\" or \"reference\", got \"" + role + "\"");
  e.scenario_sha256 = r.string("scenario_sha256");
  if (!is_hex_sha256(e.scenario_sha256))
    r.fail("scenario_sha256", "expected 64 lower-case hex digits");
  e.crowd_seed = r.unsigned_integer("crowd_seed");
  read_parameters(source, r, where, e);
  read_normalized(r, e);
  if (e.role == VideoRole::reference && e.parameters != default_motion_parameters())
    r.fail("parameters", "a reference entry must hold the default parameters");
  check_id(r, e);
  e.video = r.string("video");
  e.trajectory = r.string("trajectory");
  e.video_sha256 = r.optional_string("video_sha256");
  if (e.video_sha256 && !is_hex_sha256(*e.video_sha256))
    r.fail("video_sha256", "expected 64 lower-case hex digits or null");
  if (auto it = j.find("render"); it != j.end() && !it->is_null()) e.render_json = it->dump();
  return e;
}

}  // namespace

std::string_view to_string(VideoRole role) {
  return role == VideoRole::reference ? "reference" : "question";
}

const ManifestEntry* Manifest::find(std::string_view id) const {
  for (const auto& e : entries)
    if (e.id == id) return &e;
  return nullptr;
}

std::vector<std::string> Manifest::scenarios() const {
  std::vector<std::string> out;
  for (const auto& e : entries)
    if (std::find(out.begin(), out.end(), e.scenario) == out.end()) out.push_back(e.scenario);
  return out;
}

std::vector<const ManifestEntry*> Manifest::questions(std::string_view scenario) const {
  std::vector<const ManifestEntry*> out;
  for (const auto& e : entries)
    if (e.scenario == scenario && e.role == VideoRole::question) out.push_back(&e);
  return out;
}

std::string scenario_code(std::string_view scenario_id) {
  if (scenario_id == "pass_through") return "PT";
  if (scenario_id == "corridor") return "C";
  if (scenario_id == "standing_group") return "SG";
  if (scenario_id == "narrow_exit") return "NE";
  std::string code;
  bool start = true;
  for (char c : scenario_id) {
    if (c == '_' || c == '-') {
      start = true;
    } else if (start) {
      code.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
      start = false;
    }
  }
  return code.empty() ? "X" : code;
}

std::string question_video_id(std::string_view scenario_id, int index) {
  std::string n = std::to_string(index);
  if (n.size() < 2) n.insert(0, 1, '0');
  return scenario_code(scenario_id) + "-" + n;
}

std::string reference_video_id(std::string_view scenario_id) {
  return scenario_code(scenario_id) + "-ref";
}

Manifest parse_manifest(std::string_view json_text, std::string_view source) {
  const std::string src(source);
  Json j = Json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw InputError(src, 0, "", "not valid JSON");
  if (!j.is_object()) throw InputError(src, 0, "", "expected a JSON object");
  EntryReader r(source, j, "manifest");
  if (r.string("format") != kManifestFormat)
    r.fail("format", "expected \"" + std::string(kManifestFormat) + "\"");
  if (r.unsigned_integer("format_version") != static_cast<unsigned>(kFormatVersion))
    r.fail("format_version", "expected " + std::to_string(kFormatVersion));
  Manifest m;
  m.tool_version = r.string("tool_version");
  m.seed = r.unsigned_integer("seed");
  m.sampler = r.string("sampler");
  if (m.sampler != "uniform" && m.sampler != "lhs")
    r.fail("sampler", "expected \"uniform\" or \"lhs\"");
  m.per_scenario = static_cast<int>(r.unsigned_integer("per_scenario"));
  const Json& entries = r.get("entries");
  if (!entries.is_array()) r.fail("entries", "expected an array");
  for (size_t i = 0; i < entries.size(); ++i) {
    ManifestEntry e = read_entry(source, entries[i], i);
    if (m.find(e.id))
      throw InputError(src, 0, "entries[" + std::to_string(i) + "].id",
                       "duplicate video id \"" + e.id + "\"");
    m.entries.push_back(std::move(e));
  }
  // Reference and question videos of a scenario must share the scenario file and crowd seed.
  for (const auto& e : m.entries) {
    const auto* ref = m.find(reference_video_id(e.scenario));
    if (!ref)
      throw InputError(src, 0, "entries (" + e.id + ")",
                       "scenario " + e.scenario + " has no reference entry");
    if (ref->scenario_sha256 != e.scenario_sha256 || ref->crowd_seed != e.crowd_seed)
      throw InputError(src, 0, "entries (" + e.id + ")",
                       "scenario_sha256/crowd_seed differ from its reference entry");
  }
  return m;
}

Manifest read_manifest(const std::filesystem::path& path) {
  std::filesystem::path file = path;
  if (std::filesystem::is_directory(path)) file = path / "manifest.json";
  return parse_manifest(read_file(file), file.string());
}

std::string manifest_json_text(const Manifest& m) {
  Json j;
  j["format"] = kManifestFormat;
  j["format_version"] = kFormatVersion;
  j["tool_version"] = m.tool_version.empty() ? std::string(version()) : m.tool_version;
  j["seed"] = m.seed;
  j["sampler"] = m.sampler;
  j["per_scenario"] = m.per_scenario;
  Json entries = Json::array();
  for (const auto& e : m.entries) {
    Json je;
    je["id"] = e.id;
    je["scenario"] = e.scenario;
    je["role"] = to_string(e.role);
    je["scenario_sha256"] = e.scenario_sha256;
    je["crowd_seed"] = e.crowd_seed;
    Json params;
    for (size_t k = 0; k < kMotionParameterCount; ++k) {
      if (kMotionParameters[k].integer)
        params[std::string(kMotionParameters[k].key)] = static_cast<long long>(e.parameters[k]);
      else
        params[std::string(kMotionParameters[k].key)] = e.parameters[k];
    }
    je["parameters"] = params;
    je["x"] = e.x;
    je["video"] = e.video;
    je["trajectory"] = e.trajectory;
    je["video_sha256"] = e.video_sha256 ? Json(*e.video_sha256) : Json(nullptr);
    je["render"] = e.render_json ? Json::parse(*e.render_json) : Json(nullptr);
    entries.push_back(std::move(je));
  }
  j["entries"] = std::move(entries);
  return j.dump(2) + "\n";
}

std::string manifest_csv_text(const Manifest& m) {
  std::ostringstream out;
  out << "id,scenario,role,crowd_seed";
  for (const auto& info : kMotionParameters)
    out << ',' << info.key;
  out << ",x1,x2,x3,x4,x5,video,video_sha256\n";
  for (const auto& e : m.entries) {
    out << csv_escape(e.id) << ',' << csv_escape(e.scenario) << ',' << to_string(e.role) << ','
        << e.crowd_seed;
    for (double p : e.parameters)
      out << ',' << format_double(p);
    for (double x : e.x)
      out << ',' << format_double(x);
    out << ',' << csv_escape(e.video) << ',' << (e.video_sha256 ? *e.video_sha256 : "") << '\n';
  }
  return out.str();
}

void write_manifest(const std::filesystem::path& dir, const Manifest& manifest) {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "manifest.json", manifest_json_text(manifest));
  write_file_atomic(dir / "manifest.csv", manifest_csv_text(manifest));
}

}  // namespace pdm::study
