#pragma once
// A report as a small document model (headings, paragraphs, tables, figures) rendered to
// Markdown and to one self-contained HTML file (figures embedded as base64 PNG). Reports hold
// no wall-clock dates, so the same inputs give the same bytes.
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "pdm/results/plot.h"

namespace pdm::results {

struct Heading {
  int level = 2;  ///< 1..4
  std::string text;
};
struct Paragraph {
  std::string text;  ///< plain text; `code` spans in backquotes are kept
};
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> right_align;  ///< per column (numbers); empty = all left
};
struct Figure {
  std::string stem;     ///< file stem under figures/, e.g. "dominance_values"
  std::string caption;  ///< full caption: what is shown, axes, units
  Chart chart;
};

using Block = std::variant<Heading, Paragraph, Table, Figure>;

struct Document {
  std::string title;
  std::vector<Block> blocks;
  void heading(std::string text, int level = 2) {
    blocks.emplace_back(Heading{level, std::move(text)});
  }
  void paragraph(std::string text) { blocks.emplace_back(Paragraph{std::move(text)}); }
  void table(Table t) { blocks.emplace_back(std::move(t)); }
  void figure(Figure f) { blocks.emplace_back(std::move(f)); }
};

/// Writes <dir>/<stem>.md, <dir>/<stem>.html and <dir>/figures/<fig>.png|.svg atomically.
/// Returns the paths written, in a fixed order.
std::vector<std::filesystem::path> write_report(const Document& doc,
                                                const std::filesystem::path& dir,
                                                const std::string& stem = "report");

std::string base64(std::string_view bytes);

}  // namespace pdm::results
