#include "pdm/report/report.h"

#include "pdm/common/files.h"
#include "pdm/common/text.h"

namespace pdm::report {

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int s : {18, 12, 6, 0})
      out += kAlphabet[(v >> s) & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

std::string html_escape(std::string_view s) {
  // Inline markdown: text between backticks becomes <code>; everything else is escaped text.
  std::string out;
  bool code = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && s[i] != '`') continue;
    out += escape_html_text(s.substr(start, i - start));
    if (i < s.size()) {
      out += code ? "</code>" : "<code>";
      code = !code;
    }
    start = i + 1;
  }
  if (code) out += "</code>";
  return out;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s)
    out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

struct Renderer {
  std::string md, html;
  std::vector<std::filesystem::path> written;
  std::filesystem::path dir;

  void operator()(const Heading& h) {
    md += std::string(static_cast<size_t>(h.level), '#') + " " + h.text + "\n\n";
    std::string tag = "h";  // appends, not "h" + ...: gcc 12 -Wrestrict (GCC bug 105651)
    tag += std::to_string(h.level);
    html += "<" + tag + ">" + html_escape(h.text) + "</" + tag + ">\n";
  }
  void operator()(const Paragraph& p) {
    md += p.text + "\n\n";
    html += "<p>" + html_escape(p.text) + "</p>\n";
  }
  void operator()(const Table& t) {
    auto align = [&](size_t j) { return j < t.right_align.size() && t.right_align[j]; };
    md += "|";
    for (const auto& h : t.header) {
      md += " ";
      md += md_cell(h);
      md += " |";
    }
    md += "\n|";
    for (size_t j = 0; j < t.header.size(); ++j)
      md += align(j) ? " ---: |" : " --- |";
    md += "\n";
    for (const auto& row : t.rows) {
      md += "|";
      for (const auto& c : row) {
        md += " ";
        md += md_cell(c);
        md += " |";
      }
      md += "\n";
    }
    md += "\n";
    html += "<table>\n<tr>";
    for (const auto& h : t.header)
      html += "<th>" + html_escape(h) + "</th>";
    html += "</tr>\n";
    for (const auto& row : t.rows) {
      html += "<tr>";
      for (size_t j = 0; j < row.size(); ++j)
        html +=
            std::string(align(j) ? "<td class=\"num\">" : "<td>") + html_escape(row[j]) + "</td>";
      html += "</tr>\n";
    }
    html += "</table>\n";
  }
  void operator()(const Figure& f) {
    const std::string png = render_png(f.chart);
    const auto png_path = dir / "figures" / (f.stem + ".png");
    const auto svg_path = dir / "figures" / (f.stem + ".svg");
    write_file_atomic(png_path, png);
    write_file_atomic(svg_path, render_svg(f.chart));
    written.push_back(png_path);
    written.push_back(svg_path);
    md += "![" + f.stem + "](figures/" + f.stem + ".png)\n\n*" + f.caption + "* (SVG: `figures/" +
          f.stem + ".svg`)\n\n";
    html += "<figure><img alt=\"" + html_escape(f.stem) + "\" src=\"data:image/png;base64," +
            base64(png) + "\"><figcaption>" + html_escape(f.caption) + "</figcaption></figure>\n";
  }
  void operator()(const Video& v) {
    md += "[" + v.caption + "](" + v.src + ")\n\n";
    html += "<figure><video controls preload=\"metadata\" src=\"" + html_escape(v.src) +
            "\"></video><figcaption>" + html_escape(v.caption) + "</figcaption></figure>\n";
  }
  void operator()(const Image& i) {
    md += "![" + std::filesystem::path(i.src).stem().string() + "](" + i.src + ")\n\n*" +
          i.caption + "*\n\n";
    html += "<figure><img alt=\"" + html_escape(i.src) + "\" src=\"" + html_escape(i.src) +
            "\"><figcaption>" + html_escape(i.caption) + "</figcaption></figure>\n";
  }
  void operator()(const PageLink& l) {
    md += "[" + l.text + "](" + (l.md_stem.empty() ? l.stem : l.md_stem) + ".md)" +
          (l.note.empty() ? "" : " " + l.note) + "\n\n";
    std::string note;  // appended, not " " + ...: gcc 12 -Wrestrict (GCC bug 105651)
    if (!l.note.empty()) {
      note = " ";
      note += html_escape(l.note);
    }
    html += "<p><a href=\"" + html_escape(l.stem) + ".html\">" + html_escape(l.text) + "</a>" +
            note + "</p>\n";
  }
};

}  // namespace

std::vector<std::filesystem::path> write_report(const Document& doc,
                                                const std::filesystem::path& dir,
                                                const std::string& stem) {
  Renderer r;
  r.dir = dir;
  r.md = "# " + doc.title + "\n\n";
  r.html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
      html_escape(doc.title) +
      "</title>\n<style>\nbody{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:"
      "980px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\ntable{border-collapse:"
      "collapse;margin:1em 0;font-size:0.92em}\nth,td{border:1px solid #ccc;padding:3px 8px}\n"
      "th{background:#f3f3f3}\ntd.num{text-align:right;font-variant-numeric:tabular-nums}\n"
      "figure{margin:1.5em 0}\nfigure img{max-width:100%;border:1px solid "
      "#ddd}\nvideo{max-width:100%}\nfigcaption{"
      "font-size:0.9em;color:#444;margin-top:0.4em}\ncode{background:#f5f5f5;padding:0 3px}\n"
      "</style>\n</head>\n<body>\n<h1>" +
      html_escape(doc.title) + "</h1>\n";
  for (const auto& b : doc.blocks)
    std::visit(r, b);
  r.html += "</body>\n</html>\n";
  const auto md_path = dir / (stem + ".md"), html_path = dir / (stem + ".html");
  write_file_atomic(md_path, r.md);
  write_file_atomic(html_path, r.html);
  std::vector<std::filesystem::path> out{md_path, html_path};
  out.insert(out.end(), r.written.begin(), r.written.end());
  return out;
}

}  // namespace pdm::report
