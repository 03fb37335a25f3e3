// The merge step of `pdm cluster slurm identify`: every input has its outputs, made from it.
#include <sstream>

#include "pdm/cluster/slurm.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"

namespace pdm::cluster {
namespace fs = std::filesystem;
namespace {

struct Input {
  std::string name;
  fs::path file;
};

std::vector<Input> read_inputs(const fs::path& list) {
  const std::string text = read_file(list);
  std::vector<Input> inputs;
  long line_no = 0;
  for (auto line : split(text, '\n')) {
    ++line_no;
    if (trim(line).empty() || line.front() == '#') continue;
    const auto tab = line.find('\t');
    if (tab == std::string_view::npos || tab == 0 || tab + 1 == line.size())
      throw InputError(list.string(), line_no, "", "expected name<TAB>input");
    inputs.push_back(
        {std::string(line.substr(0, tab)), fs::path(std::string(line.substr(tab + 1)))});
  }
  if (inputs.empty()) throw InputError(list.string(), 0, "", "no inputs listed");
  return inputs;
}

// Data rows of a CSV whose provenance lines start with '#' and that has one header line.
std::size_t data_rows(const std::string& csv) {
  std::size_t rows = 0;
  for (auto line : split(csv, '\n'))
    if (!trim(line).empty() && line.front() != '#') ++rows;
  return rows == 0 ? 0 : rows - 1;
}

}  // namespace

IdentifyIndexSummary merge_identify(const fs::path& out_dir) {
  const auto inputs = read_inputs(out_dir / "slurm" / "identify-inputs.tsv");
  std::vector<std::string> problems;
  std::ostringstream index;
  index << "name,input,input_sha256,pedestrians,pedestrians_csv_sha256,frames_csv_sha256\n";
  IdentifyIndexSummary summary;
  for (const auto& in : inputs) {
    const fs::path dir = out_dir / in.name;
    std::string missing;
    for (const char* f : {"pedestrians.csv", "frames.csv", "tracks.png"})
      if (!fs::is_regular_file(dir / f)) {
        if (!missing.empty()) missing += ", ";
        missing += f;
      }
    if (!missing.empty()) {
      problems.push_back(in.name + "/ lacks " + missing);
      continue;
    }
    if (!fs::is_regular_file(in.file)) {
      problems.push_back(in.name + ": input " + in.file.string() + " is gone");
      continue;
    }
    const std::string input_sha = sha256_file(in.file);
    const std::string pedestrians = read_file(dir / "pedestrians.csv");
    if (pedestrians.find("sha256=" + input_sha) == std::string::npos) {
      problems.push_back(in.name + "/pedestrians.csv was not made from " + in.file.string() +
                         " (its sha256 differs: stale output?)");
      continue;
    }
    const std::size_t rows = data_rows(pedestrians);
    summary.pedestrians += rows;
    ++summary.outputs;
    index << in.name << ',' << in.file.string() << ',' << input_sha << ',' << rows << ','
          << sha256_hex(pedestrians) << ',' << sha256_file(dir / "frames.csv") << '\n';
  }
  if (!problems.empty()) {
    std::string msg = out_dir.string() + ": " + std::to_string(problems.size()) + " of " +
                      std::to_string(inputs.size()) + " outputs missing or stale: ";
    for (std::size_t i = 0; i < problems.size() && i < 5; ++i) {
      if (i > 0) msg += "; ";
      msg += problems[i];
    }
    if (problems.size() > 5) msg += "; ...";
    throw InputError(msg);
  }
  summary.index = out_dir / "index.csv";
  write_file_atomic(summary.index, index.str());
  return summary;
}

}  // namespace pdm::cluster
