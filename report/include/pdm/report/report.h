#pragma once
// A report as a small document model (headings, paragraphs, tables, figures) rendered to
// Markdown and to one self-contained HTML file (figures embedded as base64 PNG). Reports hold
// no wall-clock dates, so the same inputs give the same bytes.
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "pdm/report/plot.h"

namespace pdm::report {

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

/// A video playable in place: HTML <video controls> with a relative `src`; Markdown: a link.
struct Video {
  std::string src;      ///< path relative to the report file, e.g. "../set/videos/PT-01.mp4"
  std::string caption;  ///< what the video shows
};
/// An image file beside the report (e.g. a figure another stage drew), not embedded.
struct Image {
  std::string src;      ///< path relative to the report file, e.g. "figures/trajectories_SG.png"
  std::string caption;  ///< full caption: what is shown, axes, units
};
/// A link to another page of the same report, written without extension: Markdown pages link
/// to <stem>.md, HTML pages to <stem>.html.
struct PageLink {
  std::string stem;  ///< e.g. "scenario_PT"
  std::string text;
  std::string note;     ///< plain text after the link (may be empty)
  std::string md_stem;  ///< the Markdown page's stem when it differs from `stem`
};

using Block = std::variant<Heading, Paragraph, Table, Figure, Video, Image, PageLink>;

struct Document {
  std::string title;
  std::vector<Block> blocks;
  void heading(std::string text, int level = 2) {
    blocks.emplace_back(Heading{level, std::move(text)});
  }
  void paragraph(std::string text) { blocks.emplace_back(Paragraph{std::move(text)}); }
  void table(Table t) { blocks.emplace_back(std::move(t)); }
  void figure(Figure f) { blocks.emplace_back(std::move(f)); }
  void video(Video v) { blocks.emplace_back(std::move(v)); }
  void image(Image i) { blocks.emplace_back(std::move(i)); }
  void link(PageLink l) { blocks.emplace_back(std::move(l)); }
};

/// Writes <dir>/<stem>.md, <dir>/<stem>.html and <dir>/figures/<fig>.png|.svg atomically.
/// Returns the paths written, in a fixed order.
std::vector<std::filesystem::path> write_report(const Document& doc,
                                                const std::filesystem::path& dir,
                                                const std::string& stem = "report");

std::string base64(std::string_view bytes);

}  // namespace pdm::report
