#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/common/text.h"
#include "verbs.h"

namespace pdm::cli {
namespace detail {
extern const std::string_view kCommandReference;
}  // namespace detail

namespace {

constexpr std::string_view kHeading = "## pdm ";

std::string without_blank_edges(const std::vector<std::string>& lines) {
  std::size_t first = 0;
  std::size_t last = lines.size();
  while (first < last && lines[first].empty())
    ++first;
  while (last > first && lines[last - 1].empty())
    --last;
  std::string text;
  for (std::size_t i = first; i < last; ++i)
    text += lines[i] + (i + 1 < last ? "\n" : "");
  return text;
}

/// One section's lines after its heading: the first non-blank line is the summary, the rest
/// (blank lines at either end dropped) the details.
CommandHelp section_help(const std::vector<std::string>& lines) {
  std::size_t at = 0;
  while (at < lines.size() && lines[at].empty())
    ++at;
  if (at == lines.size()) return {};
  return {lines[at], without_blank_edges({lines.begin() + static_cast<long>(at) + 1, lines.end()})};
}

/// The sections of docs/cli.md by command path ("study site"); a section ends at the next heading.
std::map<std::string, CommandHelp> parse_reference(std::string_view text) {
  std::map<std::string, CommandHelp> sections;
  std::string path;
  std::vector<std::string> lines;
  const auto close_section = [&] {
    if (!path.empty()) sections[path] = section_help(lines);
    lines.clear();
  };
  for (const std::string_view line : split(text, '\n')) {
    if (line.starts_with("#")) {
      close_section();
      path = line.starts_with(kHeading) ? std::string(line.substr(kHeading.size())) : "";
    } else {
      lines.emplace_back(line);
    }
  }
  close_section();
  return sections;
}

}  // namespace

CommandHelp command_help(const std::string& path) {
  static const auto sections = parse_reference(detail::kCommandReference);
  const auto found = sections.find(path);
  if (found == sections.end() || found->second.summary.empty())
    throw std::logic_error("docs/cli.md has no section '## pdm " + path + "' with a summary line");
  return found->second;
}

CLI::App* add_command(CLI::App& parent, const std::string& name) {
  std::string path = name;
  for (const CLI::App* up = &parent; up->get_parent() != nullptr; up = up->get_parent())
    path = up->get_name() + " " + path;
  const CommandHelp help = command_help(path);
  CLI::App* cmd = parent.add_subcommand(name, help.summary);
  if (!help.details.empty()) cmd->footer(help.details);
  return cmd;
}

CLI::App& noun(CLI::App& app, const std::string& name) {
  CLI::App* sub = add_command(app, name);
  sub->require_subcommand(1);
  return *sub;
}

}  // namespace pdm::cli
