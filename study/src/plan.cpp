#include "pdm/study/plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/random.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"

namespace pdm::study {
namespace {

using Block = std::vector<int>;  // indices into a scenario's question list

// Pair co-occurrence counts of V videos, with the sum of squares kept up to date.
class PairCounts {
 public:
  explicit PairCounts(int v) : v_(v), c_(static_cast<size_t>(v) * static_cast<size_t>(v), 0) {}
  int get(int a, int b) const { return c_[index(a, b)]; }
  /// Adds d to pair (a, b); returns the change of the sum of squares.
  long add(int a, int b, int d) {
    int& x = c_[index(a, b)];
    const long before = static_cast<long>(x) * x;
    x += d;
    c_[index(b, a)] = x;
    return static_cast<long>(x) * x - before;
  }

 private:
  size_t index(int a, int b) const {
    return static_cast<size_t>(a) * static_cast<size_t>(v_) + static_cast<size_t>(b);
  }
  int v_;
  std::vector<int> c_;
};

// Least-rated-first greedy: each pick takes the video with the fewest ratings so far, then the
// fewest co-occurrences with the block's members; ties go to a random order drawn per block.
std::vector<Block> greedy_blocks(int videos, int slots, int k, Rng& rng, PairCounts& pairs) {
  std::vector<int> counts(static_cast<size_t>(videos), 0);
  std::vector<Block> blocks;
  for (int s = 0; s < slots; ++s) {
    std::vector<int> order(static_cast<size_t>(videos));
    for (int i = 0; i < videos; ++i)
      order[static_cast<size_t>(i)] = i;
    rng.shuffle(order);
    Block block;
    for (int pick = 0; pick < k; ++pick) {
      int best = -1;
      long best_count = 0, best_pairs = 0;
      for (int v : order) {
        if (std::find(block.begin(), block.end(), v) != block.end()) continue;
        long p = 0;
        for (int m : block)
          p += pairs.get(v, m);
        const long c = counts[static_cast<size_t>(v)];
        if (best < 0 || c < best_count || (c == best_count && p < best_pairs)) {
          best = v;
          best_count = c;
          best_pairs = p;
        }
      }
      for (int m : block)
        pairs.add(best, m, +1);
      block.push_back(best);
      ++counts[static_cast<size_t>(best)];
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

// Count-preserving polish: swap u in A for v in B (u not in B, v not in A) when that does not
// raise the sum of squared pair counts (equal moves allowed, to walk plateaus).
void improve_blocks(std::vector<Block>& blocks, PairCounts& pairs, long iterations, Rng& rng) {
  if (blocks.size() < 2) return;
  auto contains = [](const Block& b, int v) { return std::find(b.begin(), b.end(), v) != b.end(); };
  for (long it = 0; it < iterations; ++it) {
    const size_t a = rng.below(blocks.size());
    const size_t b = rng.below(blocks.size());
    if (a == b) continue;
    Block& A = blocks[a];
    Block& B = blocks[b];
    const size_t iu = rng.below(A.size());
    const size_t iv = rng.below(B.size());
    const int u = A[iu], v = B[iv];
    if (contains(B, u) || contains(A, v)) continue;
    long delta = 0;
    for (int m : A)
      if (m != u) delta += pairs.add(u, m, -1) + pairs.add(v, m, +1);
    for (int m : B)
      if (m != v) delta += pairs.add(v, m, -1) + pairs.add(u, m, +1);
    if (delta <= 0) {
      A[iu] = v;
      B[iv] = u;
      continue;
    }
    for (int m : A)
      if (m != u) pairs.add(u, m, +1), pairs.add(v, m, -1);
    for (int m : B)
      if (m != v) pairs.add(v, m, +1), pairs.add(u, m, -1);
  }
}

std::string join(const std::vector<std::string>& v, char sep) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) out.push_back(sep);
    out += v[i];
  }
  return out;
}

}  // namespace

const PlanSlot* Plan::find(int slot) const {
  if (slot >= 1 && static_cast<size_t>(slot) <= slots.size() && slots[slot - 1].slot == slot)
    return &slots[static_cast<size_t>(slot - 1)];
  for (const auto& s : slots)
    if (s.slot == slot) return &s;
  return nullptr;
}

Plan make_plan(const Manifest& manifest, const PlanOptions& options) {
  if (options.participants < 1) throw InputError("", 0, "--participants", "expected at least 1");
  const auto scenarios = manifest.scenarios();
  if (scenarios.empty()) throw InputError("", 0, "manifest", "has no scenarios");
  // Slots go round-robin over scenarios so that any prefix of slots is spread evenly.
  std::vector<int> slots_per(scenarios.size(), 0);
  for (int s = 0; s < options.participants; ++s)
    ++slots_per[static_cast<size_t>(s) % scenarios.size()];

  std::vector<std::vector<Block>> blocks(scenarios.size());
  std::vector<std::vector<const ManifestEntry*>> questions(scenarios.size());
  for (size_t si = 0; si < scenarios.size(); ++si) {
    questions[si] = manifest.questions(scenarios[si]);
    const int v = static_cast<int>(questions[si].size());
    if (options.per_participant < 1 || options.per_participant > v)
      throw InputError(
          "", 0, "--per-participant",
          "expected 1.." + std::to_string(v) + " (question videos of " + scenarios[si] + ")");
    Rng rng(stream_seed(options.seed, "plan:" + scenarios[si]));
    PairCounts pairs(v);
    blocks[si] = greedy_blocks(v, slots_per[si], options.per_participant, rng, pairs);
    improve_blocks(blocks[si], pairs, options.improve_iterations, rng);
    for (auto& b : blocks[si])
      rng.shuffle(b);  // presentation order
  }

  Plan plan;
  plan.seed = options.seed;
  std::vector<size_t> next(scenarios.size(), 0);
  for (int s = 0; s < options.participants; ++s) {
    const size_t si = static_cast<size_t>(s) % scenarios.size();
    PlanSlot slot;
    slot.slot = s + 1;
    slot.scenario = scenarios[si];
    for (int i : blocks[si][next[si]++])
      slot.videos.push_back(questions[si][static_cast<size_t>(i)]->id);
    plan.slots.push_back(std::move(slot));
  }
  return plan;
}

PlanBalance plan_balance(const Plan& plan, const Manifest& manifest) {
  std::map<std::string, int> counts;
  std::map<std::pair<std::string, std::string>, int> pairs;
  for (const auto& scenario : manifest.scenarios()) {
    const auto q = manifest.questions(scenario);
    for (size_t i = 0; i < q.size(); ++i) {
      counts[q[i]->id] = 0;
      for (size_t j = i + 1; j < q.size(); ++j)
        pairs[{q[i]->id, q[j]->id}] = 0;
    }
  }
  for (const auto& slot : plan.slots) {
    for (size_t i = 0; i < slot.videos.size(); ++i) {
      ++counts[slot.videos[i]];
      for (size_t j = 0; j < slot.videos.size(); ++j) {
        if (i == j) continue;
        auto key = std::make_pair(slot.videos[i], slot.videos[j]);
        if (auto it = pairs.find(key); it != pairs.end()) ++it->second;
      }
    }
  }
  PlanBalance b;
  b.videos = static_cast<int>(counts.size());
  b.pairs = static_cast<int>(pairs.size());
  if (!counts.empty()) {
    auto [lo, hi] = std::minmax_element(counts.begin(), counts.end(),
                                        [](auto& x, auto& y) { return x.second < y.second; });
    b.min_ratings = lo->second;
    b.max_ratings = hi->second;
  }
  if (!pairs.empty()) {
    double sum = 0, sq = 0;
    b.min_pair = pairs.begin()->second;
    b.max_pair = pairs.begin()->second;
    for (const auto& [key, c] : pairs) {
      b.min_pair = std::min(b.min_pair, c);
      b.max_pair = std::max(b.max_pair, c);
      sum += c;
      sq += static_cast<double>(c) * c;
    }
    const double n = static_cast<double>(pairs.size());
    b.pair_sd = std::sqrt(std::max(0.0, sq / n - (sum / n) * (sum / n)));
  }
  return b;
}

std::string plan_csv_text(const Plan& plan) {
  std::ostringstream out;
  out << "# pdmkit study-plan format_version=" << kFormatVersion << " tool=pdm " << version()
      << " seed=" << plan.seed << "\n";
  out << "slot,scenario,videos\n";
  for (const auto& s : plan.slots)
    out << s.slot << ',' << csv_escape(s.scenario) << ',' << csv_escape(join(s.videos, ';'))
        << '\n';
  return out.str();
}

void write_plan(const std::filesystem::path& path, const Plan& plan) {
  write_file_atomic(path, plan_csv_text(plan));
}

Plan read_plan(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string text = read_file(path);
  const CsvTable table = parse_csv_table(text, file);
  const char* required[] = {"slot", "scenario", "videos"};
  std::size_t col[3];
  for (int i = 0; i < 3; ++i) {
    auto c = table.column(required[i]);
    if (!c)
      throw InputError(file, 1, required[i], "missing column (expected slot,scenario,videos)");
    col[i] = *c;
  }
  Plan plan;
  if (auto pos = text.find(" seed="); text.starts_with("#") && pos < text.find('\n'))
    if (auto s = parse_int(std::string_view(text).substr(pos + 6, text.find('\n') - pos - 6)))
      plan.seed = static_cast<std::uint64_t>(*s);
  std::set<int> seen;
  for (const auto& row : table.rows) {
    if (row.fields.size() != table.header.size())
      throw InputError(file, row.line, "",
                       "expected " + std::to_string(table.header.size()) + " fields, got " +
                           std::to_string(row.fields.size()));
    PlanSlot slot;
    const auto n = parse_int(row.fields[col[0]]);
    if (!n || *n < 1) throw InputError(file, row.line, "slot", "expected a positive integer");
    slot.slot = static_cast<int>(*n);
    if (!seen.insert(slot.slot).second)
      throw InputError(file, row.line, "slot", "duplicate slot " + std::to_string(slot.slot));
    slot.scenario = std::string(trim(row.fields[col[1]]));
    if (slot.scenario.empty()) throw InputError(file, row.line, "scenario", "empty");
    for (auto v : split(row.fields[col[2]], ';')) {
      std::string id(trim(v));
      if (id.empty()) throw InputError(file, row.line, "videos", "empty video id");
      if (std::find(slot.videos.begin(), slot.videos.end(), id) != slot.videos.end())
        throw InputError(file, row.line, "videos", "video " + id + " listed twice");
      slot.videos.push_back(std::move(id));
    }
    plan.slots.push_back(std::move(slot));
  }
  std::sort(plan.slots.begin(), plan.slots.end(),
            [](const PlanSlot& a, const PlanSlot& b) { return a.slot < b.slot; });
  return plan;
}

Plan read_plan(const std::filesystem::path& path, const Manifest& manifest) {
  Plan plan = read_plan(path);
  const std::string file = path.string();
  for (const auto& slot : plan.slots) {
    for (const auto& id : slot.videos) {
      const ManifestEntry* e = manifest.find(id);
      if (!e || e->role != VideoRole::question)
        throw InputError(file, 0, "slot " + std::to_string(slot.slot) + " videos",
                         "video " + id + " is not a question video of the manifest");
      if (e->scenario != slot.scenario)
        throw InputError(file, 0, "slot " + std::to_string(slot.slot) + " videos",
                         "video " + id + " belongs to " + e->scenario + ", not " + slot.scenario);
    }
  }
  return plan;
}

}  // namespace pdm::study
