// Reader of the study site's JSON export (docs/formats.md "Site export").
#include <nlohmann/json.hpp>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/study/import.h"

namespace pdm::study {
namespace {

using Json = nlohmann::json;

class ExportReader {
 public:
  ExportReader(std::string_view source, size_t record, size_t count) : source_(source) {
    if (count > 1) {
      where_ = "[";
      where_ += std::to_string(record);
      where_ += "].";
    }
  }

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(std::string(source_), 0, where_ + field, message);
  }
  const Json* find(const Json& object, const std::string& key) const {
    auto it = object.find(key);
    return it == object.end() || it->is_null() ? nullptr : &*it;
  }
  std::string text(const Json& object, const std::string& key, const std::string& field,
                   bool required) const {
    const Json* v = find(object, key);
    if (!v) {
      if (required) fail(field, "missing");
      return "";
    }
    if (v->is_string()) return std::string(trim(v->get<std::string>()));
    if (v->is_number()) return v->dump();
    fail(field, "expected a string, got " + v->dump());
  }
  std::optional<int> integer(const Json& object, const std::string& key, const std::string& field,
                             int lo, int hi) const {
    const Json* v = find(object, key);
    if (!v || (v->is_string() && trim(v->get<std::string>()).empty())) return std::nullopt;
    std::optional<long long> n;
    if (v->is_number_integer())
      n = v->get<long long>();
    else if (v->is_string())
      n = parse_int(v->get<std::string>());
    if (!n || *n < lo || *n > hi)
      fail(field, "expected an integer " + std::to_string(lo) + ".." + std::to_string(hi) +
                      ", got " + v->dump());
    return static_cast<int>(*n);
  }

 private:
  std::string_view source_;
  std::string where_;
};

// The `viewing` object of a rating (docs/formats.md "Site export"); plays_started replaces the
// older `plays` count.
void read_viewing(const Json& v, const ExportReader& r, const std::string& at, RatingAnswer& a) {
  if (!v.is_object()) r.fail(at.substr(0, at.size() - 1), "expected an object");
  constexpr int kDayMs = 86400000;
  auto count = [&](const char* key, int hi) -> std::optional<std::int64_t> {
    const auto n = r.integer(v, key, at + key, 0, hi);
    return n ? std::optional<std::int64_t>(*n) : std::nullopt;
  };
  if (auto started = r.integer(v, "plays_started", at + "plays_started", 0, 1000000))
    a.plays = started;
  a.viewing.plays_ended = count("plays_ended", 1000000);
  a.viewing.time_on_screen_ms = count("time_on_screen_ms", kDayMs);
  a.viewing.response_time_ms = count("response_time_ms", kDayMs);
  a.viewing.seeks = count("seeks", 1000000);
  a.viewing.duration_ms = count("duration_ms", kDayMs);
}

SlotResponse read_export(const Json& j, const ExportReader& r) {
  if (!j.is_object()) r.fail("", "expected a JSON object");
  if (r.text(j, "format", "format", true) != "pdmkit-site-export")
    r.fail("format", "expected \"pdmkit-site-export\"");
  if (r.integer(j, "format_version", "format_version", 0, 1000) != 1)
    r.fail("format_version", "expected 1");
  SlotResponse s;
  s.source = r.text(j, "mode", "mode", true);
  if (s.source != "lab" && s.source != "prolific" && s.source != "local" && s.source != "mturk")
    r.fail("mode", "expected lab, prolific, local or mturk, got \"" + s.source + "\"");
  s.participant = r.text(j, "participant", "participant", true);
  if (s.participant.empty()) r.fail("participant", "empty");
  const std::string session = r.text(j, "session_id", "session_id", false);
  s.session_id = session;
  s.study_id = r.text(j, "study_id", "study_id", false);
  s.slot = r.integer(j, "slot", "slot", 1, 100000000).value_or(0);
  if (s.slot == 0) r.fail("slot", "missing");
  s.assignment_id =
      "site:" + (session.empty() ? s.participant + ":" + std::to_string(s.slot) : session);
  s.scenario = r.text(j, "scenario", "scenario", false);
  const Json* ratings = r.find(j, "ratings");
  if (!ratings || !ratings->is_array()) r.fail("ratings", "expected an array");
  for (size_t i = 0; i < ratings->size(); ++i) {
    const Json& e = (*ratings)[i];
    const std::string at = "ratings[" + std::to_string(i) + "].";
    if (!e.is_object()) r.fail(at.substr(0, at.size() - 1), "expected an object");
    RatingAnswer a;
    a.position = r.integer(e, "position", at + "position", 1, 1000).value_or(0);
    if (a.position == 0) r.fail(at + "position", "missing");
    a.video = r.text(e, "video", at + "video", false);
    for (size_t k = 0; k < kRatingItems.size(); ++k) {
      const std::string item(kRatingItems[k]);
      a.values[k] = r.integer(e, item, at + item, 1, 5);
    }
    a.plays = r.integer(e, "plays", at + "plays", 0, 1000000);
    if (const Json* v = r.find(e, "viewing")) read_viewing(*v, r, at + "viewing.", a);
    s.ratings.push_back(std::move(a));
  }
  std::sort(s.ratings.begin(), s.ratings.end(),
            [](const RatingAnswer& a, const RatingAnswer& b) { return a.position < b.position; });
  for (size_t i = 1; i < s.ratings.size(); ++i)
    if (s.ratings[i].position == s.ratings[i - 1].position)
      r.fail("ratings", "position " + std::to_string(s.ratings[i].position) + " appears twice");
  if (const Json* att = r.find(j, "attention"); att && att->is_object()) {
    if (const Json* p = r.find(*att, "passed")) {
      if (p->is_boolean())
        s.attention_passed = p->get<bool>();
      else if (p->is_number_integer() && (*p == 0 || *p == 1))
        s.attention_passed = *p == 1;
      else
        r.fail("attention.passed", "expected true or false, got " + p->dump());
    }
    s.attention_response = r.text(*att, "response", "attention.response", false);
  }
  if (const Json* demo = r.find(j, "demographics"); demo && demo->is_object()) {
    s.age = r.text(*demo, "age", "demographics.age", false);
    s.gender = r.text(*demo, "gender", "demographics.gender", false);
  }
  return s;
}

}  // namespace

std::vector<SlotResponse> parse_site_export(std::string_view bytes, std::string_view source) {
  if (bytes.starts_with("\xEF\xBB\xBF")) bytes.remove_prefix(3);
  const Json j = Json::parse(bytes, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded())
    throw InputError(std::string(source), 0, "", "not valid JSON (expected a site export)");
  std::vector<SlotResponse> out;
  if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i)
      out.push_back(read_export(j[i], ExportReader(source, i, j.size())));
  } else {
    out.push_back(read_export(j, ExportReader(source, 0, 1)));
  }
  return out;
}

}  // namespace pdm::study
