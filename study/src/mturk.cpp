#include "pdm/study/mturk.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/random.h"
#include "pdm/common/text.h"
#include "text_encoding.h"

namespace pdm::study {
namespace {

constexpr std::array<std::string_view, 7> kDays{"Sun", "Mon", "Tue", "Wed", "Thu", "Fri", "Sat"};
constexpr std::array<std::string_view, 12> kMonths{"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                                   "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};

constexpr std::array<std::string_view, 27> kFixedColumns{"HITId",
                                                         "HITTypeId",
                                                         "Title",
                                                         "Description",
                                                         "Keywords",
                                                         "Reward",
                                                         "CreationTime",
                                                         "MaxAssignments",
                                                         "RequesterAnnotation",
                                                         "AssignmentDurationInSeconds",
                                                         "AutoApprovalDelayInSeconds",
                                                         "Expiration",
                                                         "NumberOfSimilarHITs",
                                                         "LifetimeInSeconds",
                                                         "AssignmentId",
                                                         "WorkerId",
                                                         "AssignmentStatus",
                                                         "AcceptTime",
                                                         "SubmitTime",
                                                         "AutoApprovalTime",
                                                         "ApprovalTime",
                                                         "RejectionTime",
                                                         "RequesterFeedback",
                                                         "WorkTimeInSeconds",
                                                         "LifetimeApprovalRate",
                                                         "Last30DaysApprovalRate",
                                                         "Last7DaysApprovalRate"};

std::int64_t days_from_civil(int y, unsigned m, unsigned d) {
  using namespace std::chrono;
  return sys_days{year{y} / month{m} / day{d}}.time_since_epoch().count();
}

// US Pacific daylight time since 2007: from 2:00 PST on the second Sunday of March (10:00 UTC)
// to 2:00 PDT on the first Sunday of November (09:00 UTC).
bool pacific_dst(std::int64_t utc_s) {
  using namespace std::chrono;
  const auto local_days = floor<days>(sys_seconds{seconds{utc_s - std::int64_t{8} * 3600}});
  const int y = static_cast<int>(year_month_day{local_days}.year());
  const std::int64_t start =
      sys_days{year{y} / March / Sunday[2]}.time_since_epoch().count() * 86400 +
      std::int64_t{10} * 3600;
  const std::int64_t end =
      sys_days{year{y} / November / Sunday[1]}.time_since_epoch().count() * 86400 +
      std::int64_t{9} * 3600;
  return utc_s >= start && utc_s < end;
}

std::string two(long v) {
  return (v < 10 ? "0" : "") + std::to_string(v);
}

constexpr std::int64_t kHitLifetimeS = std::int64_t{7} * 86400;
constexpr std::int64_t kAutoApprovalDelayS = std::int64_t{3} * 86400;
/// MTurk's longest assignment duration (one year): the bound on WorkTimeInSeconds.
constexpr std::int64_t kMaxWorkTimeS = std::int64_t{365} * 86400;

/// True for a value the writer stores behind a leading ' so spreadsheets show it as text: a
/// formula-like value (csv_formula_like), or one that is such a value behind one or more '.
/// The reader removes one ' from a cell whose rest is such a value, so values round-trip exactly.
bool spreadsheet_quoted(std::string_view v) {
  while (v.starts_with('\''))
    v.remove_prefix(1);
  return csv_formula_like(v);
}

// Cell access by column name for one row, in "columns" or "taskAnswers JSON" mode.
class RowFields {
 public:
  RowFields(const std::map<std::string, size_t, std::less<>>& columns, const CsvRecord& record,
            std::string_view source, long row)
      : columns_(columns), record_(record), source_(source), row_(row) {}

  bool has_column(std::string_view name) const { return columns_.count(name) > 0; }
  /// Trimmed cell without the writer's spreadsheet quote (spreadsheet_quoted); "{}" (MTurk's
  /// empty free-text answer) reads as empty.
  std::string cell(std::string_view name) const {
    auto it = columns_.find(name);
    if (it == columns_.end() || it->second >= record_.fields.size()) return "";
    auto v = trim(record_.fields[it->second]);
    if (v.starts_with('\'') && spreadsheet_quoted(v.substr(1))) v.remove_prefix(1);
    return v == "{}" ? std::string() : std::string(v);
  }
  /// Answer field `name` (without "Answer."), from its column or from Answer.taskAnswers.
  std::string answer(const std::string& name) const {
    if (!json_) return cell("Answer." + name);
    auto it = json_->find(name);
    if (it == json_->end() || it->is_null()) return "";
    if (it->is_string()) {
      auto v = trim(it->get_ref<const std::string&>());
      if (v.find('\0') != std::string_view::npos)
        fail(field_name(name), "a NUL character (\\u0000) in the JSON answer");
      return v == "{}" ? std::string() : std::string(v);
    }
    if (it->is_boolean()) return it->get<bool>() ? "1" : "0";
    if (it->is_number()) return it->dump();
    fail(field_name(name), "expected a string or number in the JSON answer");
  }
  std::string field_name(const std::string& name) const {
    return json_ ? "Answer.taskAnswers[" + name + "]" : "Answer." + name;
  }
  void load_task_answers() {
    const std::string text = cell("Answer.taskAnswers");
    auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_array() && j.size() == 1) j = j[0];
    if (j.is_discarded() || !j.is_object())
      fail("Answer.taskAnswers", "expected a JSON object (or an array holding one)");
    json_ = std::move(j);
  }
  /// The taskAnswers keys as r<k>_<field> ("1_video" reads as "r1_video").
  std::vector<std::string> task_answer_keys() const {
    std::vector<std::string> keys;
    for (const auto& [key, value] : json_->items()) {
      std::string_view k(key);
      if (k.starts_with('r')) k.remove_prefix(1);
      keys.push_back(std::string("r").append(k));
    }
    return keys;
  }
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(std::string(source_), record_.line, field,
                     message + " (row " + std::to_string(row_) + ")");
  }

 private:
  const std::map<std::string, size_t, std::less<>>& columns_;
  const CsvRecord& record_;
  std::string_view source_;
  long row_;
  std::optional<nlohmann::json> json_;
};

std::optional<int> parse_rating(const RowFields& f, const std::string& name, int lo, int hi) {
  const std::string v = f.answer(name);
  if (v.empty()) return std::nullopt;
  const auto n = parse_int(v);
  if (!n || *n < lo || *n > hi)
    f.fail(f.field_name(name), "expected an integer " + std::to_string(lo) + ".." +
                                   (hi == 1000000 ? std::string("") : std::to_string(hi)) +
                                   ", got \"" + v + "\"");
  return static_cast<int>(*n);
}

std::optional<std::int64_t> parse_time_cell(const RowFields& f, std::string_view column) {
  const std::string v = f.cell(column);
  if (v.empty()) return std::nullopt;
  auto t = parse_mturk_time(v);
  if (!t || *t < 0)
    f.fail(std::string(column),
           "expected a date from 1970 on like \"Mon Mar 02 22:08:57 PST "
           "2020\", got \"" +
               v + "\"");
  return t;
}

// Positions k with an Answer.r<k>_video column (or key), ascending.
template <typename Keys>
std::vector<int> rating_positions(const Keys& keys, std::string_view prefix) {
  std::vector<int> out;
  for (const auto& key : keys) {
    std::string_view k(key);
    if (!k.starts_with(prefix) || !k.ends_with("_video")) continue;
    k.remove_prefix(prefix.size());
    k.remove_suffix(6);
    if (auto n = parse_int(k);
        n && *n >= 1 && *n <= 1000 && k.find_first_not_of("0123456789") == k.npos)
      out.push_back(static_cast<int>(*n));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

constexpr std::array<std::string_view, 5> kViewingFields{
    "plays_ended", "time_on_screen_ms", "response_time_ms", "seeks", "duration_ms"};

std::array<const std::optional<std::int64_t>*, 5> viewing_values(const ViewingData& v) {
  return {&v.plays_ended, &v.time_on_screen_ms, &v.response_time_ms, &v.seeks, &v.duration_ms};
}

bool has_viewing(const ViewingData& v) {
  const auto values = viewing_values(v);
  return std::any_of(values.begin(), values.end(), [](const auto* x) { return x->has_value(); });
}

// The page's viewing fields (Answer.r<k>_plays_ended, ..._duration_ms); absent in older batches.
void read_viewing(const RowFields& f, const std::string& p, ViewingData& v) {
  constexpr int kDayMs = 86400000;
  auto field = [&](const char* name, int hi) -> std::optional<std::int64_t> {
    const auto n = parse_rating(f, p + name, 0, hi);
    return n ? std::optional<std::int64_t>(*n) : std::nullopt;
  };
  v.plays_ended = field("plays_ended", 1000000);
  v.time_on_screen_ms = field("time_on_screen_ms", kDayMs);
  v.response_time_ms = field("response_time_ms", kDayMs);
  v.seeks = field("seeks", 1000000);
  v.duration_ms = field("duration_ms", kDayMs);
}

// AssignmentId, WorkerId, HITId, status, feedback and the times.
void read_assignment(const RowFields& f, SlotResponse& r) {
  r.source = "mturk";
  r.assignment_id = f.cell("AssignmentId");
  if (r.assignment_id.empty()) f.fail("AssignmentId", "empty");
  r.participant = f.cell("WorkerId");
  if (r.participant.empty()) f.fail("WorkerId", "empty");
  r.hit_id = f.cell("HITId");
  r.status = f.cell("AssignmentStatus");
  if (r.status != "Submitted" && r.status != "Approved" && r.status != "Rejected")
    f.fail("AssignmentStatus",
           "expected Submitted, Approved or Rejected, got \"" + r.status + "\"");
  r.requester_feedback = f.cell("RequesterFeedback");
  r.accept_time_utc_s = parse_time_cell(f, "AcceptTime");
  r.submit_time_utc_s = parse_time_cell(f, "SubmitTime");
  if (r.accept_time_utc_s && r.submit_time_utc_s) {
    const std::int64_t work = *r.submit_time_utc_s - *r.accept_time_utc_s;
    if (work < 0) f.fail("SubmitTime", "earlier than AcceptTime \"" + f.cell("AcceptTime") + "\"");
    if (work > kMaxWorkTimeS)
      f.fail("SubmitTime", "more than a year (MTurk's longest assignment) after AcceptTime \"" +
                               f.cell("AcceptTime") + "\"");
  }
  if (const std::string w = f.cell("WorkTimeInSeconds"); !w.empty()) {
    const auto n = parse_int(w);
    if (!n || *n < 0 || *n > kMaxWorkTimeS)
      f.fail("WorkTimeInSeconds",
             "expected an integer 0.." + std::to_string(kMaxWorkTimeS) + ", got \"" + w + "\"");
    r.work_time_s = static_cast<long>(*n);
  }
}

// The slot (Answer.slot, else Input.slot), Input.scenario and Input.videos.
void read_inputs(const RowFields& f, SlotResponse& r) {
  std::string slot = f.answer("slot");
  std::string slot_field = f.field_name("slot");
  if (slot.empty()) slot = f.cell("Input.slot"), slot_field = "Input.slot";
  if (!slot.empty()) {
    const auto n = parse_int(slot);
    if (!n || *n < 1 || *n > 100000000)
      f.fail(slot_field, "expected a positive integer, got \"" + slot + "\"");
    r.slot = static_cast<int>(*n);
  }
  r.scenario = f.cell("Input.scenario");
  const std::string videos = f.cell("Input.videos");  // split() views into it
  for (auto v : split(videos, ';'))
    if (!trim(v).empty()) r.input_videos.emplace_back(trim(v));
}

// The answers at position k; nullopt when every one of its fields is empty (a position the row
// does not have, e.g. a shorter slot's row in a batch with longer ones).
std::optional<RatingAnswer> read_position(const RowFields& f, int k) {
  RatingAnswer a;
  a.position = k;
  const std::string p = "r" + std::to_string(k) + "_";
  a.video = f.answer(p + "video");
  for (size_t i = 0; i < kRatingItems.size(); ++i)
    a.values[i] = parse_rating(f, p + std::string(kRatingItems[i]), 1, 5);
  a.plays = parse_rating(f, p + "plays", 0, 1000000);
  read_viewing(f, p, a.viewing);
  const bool any_value =
      std::any_of(a.values.begin(), a.values.end(), [](const auto& v) { return v.has_value(); });
  if (a.video.empty() && !any_value && !a.plays && !has_viewing(a.viewing)) return std::nullopt;
  return a;
}

SlotResponse read_row(const RowFields& f, const std::vector<int>& positions) {
  SlotResponse r;
  read_assignment(f, r);
  read_inputs(f, r);
  for (int k : positions)
    if (auto a = read_position(f, k)) r.ratings.push_back(std::move(*a));
  const std::string att = f.answer("attention_passed");
  if (att == "1" || att == "true" || att == "TRUE" || att == "True")
    r.attention_passed = true;
  else if (att == "0" || att == "false" || att == "FALSE" || att == "False")
    r.attention_passed = false;
  else if (!att.empty())
    f.fail(f.field_name("attention_passed"), "expected 1 or 0, got \"" + att + "\"");
  r.attention_response = f.answer("attention_response");
  r.age = f.answer("age");
  r.gender = f.answer("gender");
  return r;
}

}  // namespace

std::optional<std::int64_t> parse_mturk_time(std::string_view text) {
  const auto t = split_whitespace(text);
  if (t.size() != 6) return std::nullopt;
  if (std::find(kDays.begin(), kDays.end(), t[0]) == kDays.end()) return std::nullopt;
  const auto mon = std::find(kMonths.begin(), kMonths.end(), t[1]);
  if (mon == kMonths.end()) return std::nullopt;
  const auto day = parse_int(t[2]);
  const auto year = parse_int(t[5]);
  const auto hms = split(t[3], ':');
  // 1969: the Unix epoch is Wed Dec 31 16:00:00 PST 1969.
  if (!day || !year || *day < 1 || *day > 31 || *year < 1969 || *year > 9999 || hms.size() != 3)
    return std::nullopt;
  const auto h = parse_int(hms[0]), m = parse_int(hms[1]), s = parse_int(hms[2]);
  if (!h || !m || !s || *h < 0 || *h > 23 || *m < 0 || *m > 59 || *s < 0 || *s > 60)
    return std::nullopt;
  long offset_h;
  if (t[4] == "PST")
    offset_h = -8;
  else if (t[4] == "PDT")
    offset_h = -7;
  else if (t[4] == "UTC" || t[4] == "GMT")
    offset_h = 0;
  else
    return std::nullopt;
  const auto month_index = static_cast<unsigned>(mon - kMonths.begin()) + 1;
  const std::int64_t local =
      days_from_civil(static_cast<int>(*year), month_index, static_cast<unsigned>(*day)) * 86400 +
      *h * 3600 + *m * 60 + *s;
  return local - offset_h * 3600;
}

std::string format_mturk_time(std::int64_t utc_s) {
  using namespace std::chrono;
  const bool dst = pacific_dst(utc_s);
  const std::int64_t local = utc_s + std::int64_t{dst ? -7 : -8} * 3600;
  const auto d = floor<days>(sys_seconds{seconds{local}});
  const year_month_day ymd{d};
  const long sec = static_cast<long>(local - d.time_since_epoch().count() * 86400);
  return std::string(kDays[weekday{d}.c_encoding()]) + " " +
         std::string(kMonths[static_cast<unsigned>(ymd.month()) - 1]) + " " +
         two(static_cast<unsigned>(ymd.day())) + " " + two(sec / 3600) + ":" + two(sec / 60 % 60) +
         ":" + two(sec % 60) + (dst ? " PDT " : " PST ") +
         std::to_string(static_cast<int>(ymd.year()));
}

namespace {

// The text as UTF-8 without a BOM; `encoding` says what it was.
std::string decode_batch_text(std::string_view bytes, std::string_view source,
                              std::string& encoding) {
  if (bytes.find('\0') != std::string_view::npos)
    throw InputError(std::string(source), 0, "",
                     "not a text file (NUL bytes); expected an MTurk batch results CSV");
  encoding = "utf-8";
  if (bytes.starts_with("\xEF\xBB\xBF")) {
    bytes.remove_prefix(3);
    encoding = "utf-8-bom";
  }
  if (detail::is_valid_utf8(bytes)) return std::string(bytes);
  encoding = "windows-1252";
  return detail::windows1252_to_utf8(bytes);
}

// The rating positions every row has (from the Answer.r<k>_video columns), after checking that
// the header holds the columns the reader needs. Empty in taskAnswers mode (positions per row).
std::vector<int> header_positions(const std::map<std::string, size_t, std::less<>>& columns,
                                  bool json_answers, const std::string& src) {
  for (const char* required : {"AssignmentId", "WorkerId", "AssignmentStatus"})
    if (!columns.count(required))
      throw InputError(src, 1, required,
                       "missing column; expected an MTurk batch results CSV header");
  if (json_answers) return {};
  std::vector<std::string> names;
  for (const auto& [name, i] : columns)
    names.push_back(name);
  const std::vector<int> positions = rating_positions(names, "Answer.r");
  if (positions.empty() || positions.front() != 1)
    throw InputError(src, 1, "Answer.r1_video", "missing column (docs/formats.md MTurk answers)");
  for (int k : positions) {
    const std::string p = "Answer.r" + std::to_string(k) + "_";
    for (std::string_view item : {"video", "submissive", "withdrawn", "dominant", "confident"})
      if (!columns.count(p + std::string(item)))
        throw InputError(src, 1, p + std::string(item), "missing column");
  }
  if (!columns.count("Answer.attention_passed"))
    throw InputError(src, 1, "Answer.attention_passed", "missing column");
  return positions;
}

// A row may lack only the trailing Approve/Reject cells; it may not be longer than the header.
void check_row_width(const RowFields& f, const CsvTable& table, const CsvRecord& record) {
  const size_t n = table.header.size(), m = record.fields.size();
  if (m > n)
    f.fail("", "has " + std::to_string(m) + " fields, the header has " + std::to_string(n));
  for (size_t i = m; i < n; ++i) {
    const auto name = trim(table.header[i]);
    if (name != "Approve" && name != "Reject")
      f.fail(std::string(name), "missing: the row has " + std::to_string(m) +
                                    " fields, the header " + std::to_string(n) +
                                    " (truncated file?)");
  }
}

}  // namespace

MturkBatch parse_mturk_batch_results(std::string_view bytes, std::string_view source) {
  const std::string src(source);
  MturkBatch batch;
  const std::string text = decode_batch_text(bytes, source, batch.encoding);
  CsvOptions options;
  options.comment = std::nullopt;
  const CsvTable table = parse_csv_table(text, source, options);
  std::map<std::string, size_t, std::less<>> columns;
  for (size_t i = 0; i < table.header.size(); ++i)
    columns.emplace(std::string(trim(table.header[i])), i);
  const bool json_answers =
      !columns.count("Answer.r1_video") && columns.count("Answer.taskAnswers");
  const std::vector<int> positions = header_positions(columns, json_answers, src);
  long row_number = 0;
  for (const auto& record : table.rows) {
    ++row_number;
    RowFields f(columns, record, source, row_number);
    check_row_width(f, table, record);
    std::vector<int> row_positions = positions;
    if (json_answers) {
      f.load_task_answers();
      row_positions = rating_positions(f.task_answer_keys(), "r");
      if (row_positions.empty()) f.fail("Answer.taskAnswers[r1_video]", "missing");
    }
    batch.rows.push_back({read_row(f, row_positions), record.line, row_number});
  }
  return batch;
}

namespace {

// The Answer.* columns, sorted as MTurk sorts them: positions r1..r<highest position> (r1 even
// in a batch without answers, so the reader finds the columns it requires), the viewing fields
// only when some answer carries them.
std::vector<std::string> answer_columns(std::span<const SlotResponse> responses) {
  int last_position = 1;
  bool viewing = false;
  for (const auto& r : responses)
    for (const auto& a : r.ratings) {
      last_position = std::max(last_position, a.position);
      viewing = viewing || has_viewing(a.viewing);
    }
  std::vector<std::string> fields{"attention_passed", "attention_response", "age", "gender",
                                  "slot"};
  for (int k = 1; k <= last_position; ++k) {
    const std::string p = "r" + std::to_string(k) + "_";
    fields.push_back(p + "video");
    for (auto item : kRatingItems)
      fields.push_back(p + std::string(item));
    fields.push_back(p + "plays");
    if (viewing)
      for (auto name : kViewingFields)
        fields.push_back(p + std::string(name));
  }
  for (auto& a : fields)
    a = "Answer." + a;
  std::sort(fields.begin(), fields.end());
  return fields;
}

std::vector<std::string> batch_header(std::span<const SlotResponse> responses) {
  std::vector<std::string> header(kFixedColumns.begin(), kFixedColumns.end());
  for (const char* c : {"Input.slot", "Input.scenario", "Input.videos"})
    header.emplace_back(c);
  const auto answers = answer_columns(responses);
  header.insert(header.end(), answers.begin(), answers.end());
  header.emplace_back("Approve");
  header.emplace_back("Reject");
  return header;
}

// Every cell quoted, as MTurk writes them, CRLF before every record but the first; a cell a
// spreadsheet would run as a formula gets a leading ' (spreadsheet_quoted, undone by the reader).
void append_record(std::string& out, const std::vector<std::string>& fields) {
  if (!out.empty()) out += "\r\n";
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i) out += ',';
    out += '"';
    if (spreadsheet_quoted(fields[i])) out += '\'';
    for (char c : fields[i]) {
      if (c == '"') out += '"';
      out += c;
    }
    out += '"';
  }
}

using Cells = std::map<std::string, std::string, std::less<>>;

// The HIT's cells, the same on every row.
void add_hit_cells(const MturkBatchOptions& o, Cells& cell) {
  cell["HITTypeId"] =
      o.hit_type_id.empty() ? "3PDMTYPE" + std::to_string(o.batch_id) : o.hit_type_id;
  cell["Title"] = o.title;
  cell["Keywords"] = o.keywords;
  cell["Reward"] = o.reward;
  cell["CreationTime"] = format_mturk_time(o.creation_time_utc_s);
  cell["MaxAssignments"] = "1";
  std::string annotation = "BatchId:" + std::to_string(o.batch_id) + ";";
  if (o.original_hit_template_id > 0)
    annotation += "OriginalHitTemplateId:" + std::to_string(o.original_hit_template_id) + ";";
  cell["RequesterAnnotation"] = annotation;
  cell["AssignmentDurationInSeconds"] = "3600";
  cell["AutoApprovalDelayInSeconds"] = std::to_string(kAutoApprovalDelayS);
  cell["Expiration"] = format_mturk_time(o.creation_time_utc_s + kHitLifetimeS);
  for (const char* rate :
       {"LifetimeApprovalRate", "Last30DaysApprovalRate", "Last7DaysApprovalRate"})
    cell[rate] = o.approval_rate;
}

// The assignment's cells: ids, status and times. Without both times the assignment is placed
// `n` minutes after the HIT's creation and submitted the work time (600 s when unset) later;
// with one of them, the other stays empty.
void add_assignment_cells(const SlotResponse& r, size_t n, const MturkBatchOptions& o,
                          Cells& cell) {
  auto accept = r.accept_time_utc_s, submit = r.submit_time_utc_s;
  if (!accept && !submit) {
    accept = o.creation_time_utc_s + 60 * static_cast<std::int64_t>(n);
    submit = *accept + r.work_time_s.value_or(600);
  }
  cell["HITId"] = r.hit_id.empty() ? "3PDMHIT" + std::to_string(r.slot) : r.hit_id;
  cell["Description"] =
      !o.description.empty()
          ? o.description
          : "Watch " +
                std::to_string(r.input_videos.empty() ? r.ratings.size() : r.input_videos.size()) +
                " short crowd videos and rate the highlighted pedestrian.";
  cell["AssignmentId"] = r.assignment_id;
  cell["WorkerId"] = r.participant;
  cell["AssignmentStatus"] = r.status;
  if (accept) cell["AcceptTime"] = format_mturk_time(*accept);
  if (submit) {
    cell["SubmitTime"] = format_mturk_time(*submit);
    cell["AutoApprovalTime"] = format_mturk_time(*submit + kAutoApprovalDelayS);
    if (r.status == "Approved") cell["ApprovalTime"] = format_mturk_time(*submit + 3600);
    if (r.status == "Rejected") cell["RejectionTime"] = format_mturk_time(*submit + 3600);
  }
  cell["RequesterFeedback"] = r.requester_feedback;
  if (accept && submit)
    cell["WorkTimeInSeconds"] = std::to_string(*submit - *accept);
  else if (r.work_time_s)
    cell["WorkTimeInSeconds"] = std::to_string(*r.work_time_s);
}

std::string optional_text(const std::optional<std::int64_t>& v) {
  return v ? std::to_string(*v) : "";
}

// The Input.* and Answer.* cells; missing values stay empty.
void add_answer_cells(const SlotResponse& r, Cells& cell) {
  cell["Input.slot"] = r.slot > 0 ? std::to_string(r.slot) : "";
  cell["Input.scenario"] = r.scenario;
  std::string videos;
  for (const auto& v : r.input_videos)
    videos += (videos.empty() ? "" : ";") + v;
  cell["Input.videos"] = videos;
  cell["Answer.slot"] = cell["Input.slot"];
  cell["Answer.attention_passed"] = r.attention_passed ? (*r.attention_passed ? "1" : "0") : "";
  cell["Answer.attention_response"] = r.attention_response;
  cell["Answer.age"] = r.age;
  cell["Answer.gender"] = r.gender;
  for (const auto& a : r.ratings) {
    const std::string p = "Answer.r" + std::to_string(a.position) + "_";
    cell[p + "video"] = a.video;
    for (size_t i = 0; i < kRatingItems.size(); ++i)
      cell[p + std::string(kRatingItems[i])] = a.values[i] ? std::to_string(*a.values[i]) : "";
    cell[p + "plays"] = a.plays ? std::to_string(*a.plays) : "";
    const auto viewing = viewing_values(a.viewing);
    for (size_t i = 0; i < kViewingFields.size(); ++i)
      cell[p + std::string(kViewingFields[i])] = optional_text(*viewing[i]);
  }
}

}  // namespace

std::string format_mturk_batch_results(std::span<const SlotResponse> responses,
                                       const MturkBatchOptions& o) {
  const std::vector<std::string> header = batch_header(responses);
  std::string out;
  append_record(out, header);
  Cells hit;
  add_hit_cells(o, hit);
  for (size_t n = 0; n < responses.size(); ++n) {
    Cells cell = hit;
    add_assignment_cells(responses[n], n, o, cell);
    add_answer_cells(responses[n], cell);
    std::vector<std::string> fields;
    for (size_t i = 0; i + 2 < header.size(); ++i) {  // no Approve/Reject cells
      const auto it = cell.find(header[i]);
      fields.push_back(it == cell.end() ? std::string() : it->second);
    }
    append_record(out, fields);
  }
  return out;
}

namespace {

constexpr std::uint64_t kSyntheticStream = 0x55;

std::string random_token(Rng& rng, size_t length) {
  static constexpr std::string_view kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::string s;
  while (s.size() < length)
    s += kAlphabet[rng.below(kAlphabet.size())];
  return s;
}

}  // namespace

void make_synthetic_batch(std::span<SlotResponse> responses, MturkBatchOptions& o,
                          std::uint64_t seed) {
  Rng batch(stream_seed(seed, kSyntheticStream, ~0ULL));
  o.hit_type_id = random_token(batch, 30);
  o.batch_id = 4000000 + static_cast<long>(batch.below(999999));
  o.original_hit_template_id = 900000000 + static_cast<long>(batch.below(99999999));
  o.approval_rate = "0% (0/0)";
  for (size_t n = 0; n < responses.size(); ++n) {
    SlotResponse& r = responses[n];
    Rng rng(stream_seed(seed, kSyntheticStream, n));
    const std::int64_t accept = o.creation_time_utc_s + 300 +
                                static_cast<std::int64_t>(rng.below(std::uint64_t{5} * 86400));
    r.hit_id = random_token(rng, 30);
    std::string assignment = random_token(rng, 30);
    if (r.assignment_id.empty()) r.assignment_id = std::move(assignment);
    r.accept_time_utc_s = accept;
    r.submit_time_utc_s = accept + r.work_time_s.value_or(600);
  }
}

void write_mturk_batch_results(const std::filesystem::path& path,
                               std::span<const SlotResponse> responses,
                               const MturkBatchOptions& options) {
  write_file_atomic(path, format_mturk_batch_results(responses, options));
}

}  // namespace pdm::study
