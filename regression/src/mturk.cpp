// The synthetic panel written as an MTurk batch results CSV (docs/formats.md "MTurk answers";
// ../shared/notes/study-formats.md §2 for the fixed columns and cell formats).
#include <algorithm>
#include <cstdio>
#include <map>

#include "pdm/common/random.h"
#include "pdm/regression/panel.h"

namespace pdm::regression {
namespace {

constexpr std::uint64_t kStreamHit = 0x55;
// The batch is published Mon Mar 02 2020 22:00:00 PST (06:00 UTC Mar 03); workers accept over
// the following days, so some rows fall after the switch to PDT on Mar 08, as real batches do.
constexpr long long kCreationUtc = 1583215200;
constexpr long long kAutoApprovalDelayS = 259200;
constexpr long long kExpirationS = 7 * 86400;

long long days_from_civil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

void civil_from_days(long long z, long long& y, unsigned& m, unsigned& d) {
  z += 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  y = static_cast<long long>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y += m <= 2;
}

int weekday(long long days) {
  return static_cast<int>(((days % 7) + 11) % 7);
}  // 0 = Sunday

/// Day of month of the n-th Sunday of (y, m).
unsigned nth_sunday(long long y, unsigned m, int n) {
  const int first = weekday(days_from_civil(y, m, 1));
  return static_cast<unsigned>(1 + (7 - first) % 7 + 7 * (n - 1));
}

/// "Mon Mar 02 22:08:57 PST 2020": US Pacific time, DST from the second Sunday of March 02:00
/// PST to the first Sunday of November 02:00 PDT (the rule since 2007).
std::string pacific_time(long long utc) {
  long long y;
  unsigned m, d;
  civil_from_days(utc / 86400, y, m, d);
  const long long dst_start = days_from_civil(y, 3, nth_sunday(y, 3, 2)) * 86400 + 10 * 3600;
  const long long dst_end = days_from_civil(y, 11, nth_sunday(y, 11, 1)) * 86400 + 9 * 3600;
  const bool dst = utc >= dst_start && utc < dst_end;
  const long long local = utc + (dst ? -7 : -8) * 3600;
  const long long days = local / 86400, secs = local % 86400;
  civil_from_days(days, y, m, d);
  static constexpr const char* kDays[] = {"Sun", "Mon", "Tue", "Wed", "Thu", "Fri", "Sat"};
  static constexpr const char* kMonths[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                            "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s %s %02u %02lld:%02lld:%02lld %s %lld", kDays[weekday(days)],
                kMonths[m - 1], d, secs / 3600, secs % 3600 / 60, secs % 60, dst ? "PDT" : "PST",
                y);
  return buf;
}

std::string random_token(Rng& rng, int length) {
  static constexpr std::string_view kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::string s;
  while (static_cast<int>(s.size()) < length)
    s += kAlphabet[rng.below(kAlphabet.size())];
  return s;
}

std::string quoted(std::string_view field) {
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string mturk_batch_results(const Panel& panel, std::span<const PlanSlot> plan) {
  const std::vector<std::string> fixed = {"HITId",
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
  size_t positions = 0;
  for (const auto& slot : plan)
    positions = std::max(positions, slot.videos.size());
  std::vector<std::string> answers = {"age", "attention_passed", "attention_response", "gender",
                                      "slot"};
  for (size_t k = 1; k <= positions; ++k)
    for (const char* f : {"video", "submissive", "withdrawn", "dominant", "confident", "plays"})
      answers.push_back("r" + std::to_string(k) + "_" + f);
  for (auto& a : answers)
    a = "Answer." + a;
  std::sort(answers.begin(), answers.end());  // byte order, as MTurk writes them

  std::vector<std::string> header = fixed;
  for (const char* in : {"Input.slot", "Input.scenario", "Input.videos"})
    header.emplace_back(in);
  header.insert(header.end(), answers.begin(), answers.end());
  header.emplace_back("Approve");
  header.emplace_back("Reject");

  Rng batch(stream_seed(panel.seed, kStreamHit, ~0ULL));
  const std::string hit_type = random_token(batch, 30);
  const std::string annotation =
      "BatchId:" + std::to_string(4000000 + batch.below(999999)) +
      ";OriginalHitTemplateId:" + std::to_string(900000000 + batch.below(99999999)) + ";";
  std::string out;
  auto write_row = [&out](const std::vector<std::string>& row) {
    if (!out.empty()) out += "\r\n";
    for (size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';  // not (i ? "," : "") + ...: gcc 12 -Wrestrict false positive (bug 105651)
      out += quoted(row[i]);
    }
  };
  write_row(header);
  for (size_t s = 0; s < plan.size() && s < panel.participants.size(); ++s) {
    const auto& slot = plan[s];
    const auto& p = panel.participants[s];
    Rng rng(stream_seed(panel.seed, kStreamHit, s));
    std::map<std::string, std::string> cell;
    const long long accept = kCreationUtc + 300 + static_cast<long long>(rng.below(5 * 86400));
    const long long submit = accept + p.work_time_s;
    std::string videos;
    for (const auto& v : slot.videos)
      videos += (videos.empty() ? "" : ";") + v;
    cell["HITId"] = random_token(rng, 30);
    cell["HITTypeId"] = hit_type;
    cell["Title"] = "Watch short crowd videos and rate one pedestrian";
    cell["Description"] = "Watch " + std::to_string(slot.videos.size()) +
                          " short videos of a simulated crowd and say how the highlighted "
                          "pedestrian comes across (about 10 minutes).";
    cell["Keywords"] = "video, rating, survey, crowd, pedestrian";
    cell["Reward"] = "$1.50";
    cell["CreationTime"] = pacific_time(kCreationUtc);
    cell["MaxAssignments"] = "1";
    cell["RequesterAnnotation"] = annotation;
    cell["AssignmentDurationInSeconds"] = "3600";
    cell["AutoApprovalDelayInSeconds"] = std::to_string(kAutoApprovalDelayS);
    cell["Expiration"] = pacific_time(kCreationUtc + kExpirationS);
    cell["AssignmentId"] = random_token(rng, 30);
    cell["WorkerId"] = p.worker_id;
    cell["AssignmentStatus"] = "Submitted";
    cell["AcceptTime"] = pacific_time(accept);
    cell["SubmitTime"] = pacific_time(submit);
    cell["AutoApprovalTime"] = pacific_time(submit + kAutoApprovalDelayS);
    cell["WorkTimeInSeconds"] = std::to_string(p.work_time_s);
    for (const char* rate :
         {"LifetimeApprovalRate", "Last30DaysApprovalRate", "Last7DaysApprovalRate"})
      cell[rate] = "0% (0/0)";
    cell["Input.slot"] = std::to_string(slot.slot);
    cell["Input.scenario"] = slot.scenario;
    cell["Input.videos"] = videos;
    cell["Answer.age"] = std::to_string(p.age);
    cell["Answer.gender"] = p.gender;
    cell["Answer.attention_passed"] = p.attention_passed ? "1" : "0";
    cell["Answer.attention_response"] = std::to_string(p.attention_response);
    cell["Answer.slot"] = std::to_string(slot.slot);
    for (size_t k = 0; k < p.answers.size(); ++k) {
      const auto& a = p.answers[k];
      const std::string prefix = "Answer.r" + std::to_string(k + 1) + "_";
      cell[prefix + "video"] = a.video;
      for (size_t j = 0; j < 4; ++j)
        cell[prefix + std::string(kItemKeys[j])] = std::to_string(a.items[j]);
      cell[prefix + "plays"] = std::to_string(a.plays);
    }
    std::vector<std::string> row;
    for (const auto& h : header)
      row.push_back(cell.count(h) ? cell[h] : std::string());
    write_row(row);
  }
  return out;
}

}  // namespace pdm::regression

namespace pdm::regression {

std::string simulate_batch_results(std::span<const PanelVideo> videos,
                                   std::span<const PlanSlot> plan, const Model& truth,
                                   const RaterModel& raters, std::uint64_t seed, Panel* panel_out) {
  Panel panel = simulate_panel(videos, plan, truth, raters, seed);
  std::string csv = mturk_batch_results(panel, plan);
  if (panel_out) *panel_out = std::move(panel);
  return csv;
}

}  // namespace pdm::regression
