#include "pdm/identify/homography.h"

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"

namespace pdm::identify {
namespace {

Eigen::Matrix3d to_matrix(const Homography& homography) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m(r, c) = homography.h[3 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)];
  return m;
}

Homography from_matrix(const Eigen::Matrix3d& m) {
  Homography out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      out.h[3 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)] = m(r, c);
  return out;
}

// Scale-free singularity test: |det H| / ||H||_F^3 is 1/(3 sqrt 3) for a scaled identity and 0
// for a rank-deficient matrix; below 1e-12 the inverse loses all useful digits.
bool is_singular(const Eigen::Matrix3d& m) {
  const double norm = m.norm();
  return !(norm > 0) || !(std::fabs(m.determinant()) / (norm * norm * norm) > 1e-12);
}

std::vector<std::string_view> row_fields(std::string_view line, std::string& buffer) {
  buffer.assign(line);
  for (char& c : buffer)
    if (c == ',' || c == ';') c = ' ';
  return split_whitespace(buffer);
}

}  // namespace

std::optional<std::array<double, 2>> Homography::apply(double a, double b) const {
  const double x = h[0] * a + h[1] * b + h[2];
  const double y = h[3] * a + h[4] * b + h[5];
  const double w = h[6] * a + h[7] * b + h[8];
  // W relative to the size of the terms that make it: zero up to rounding means "at infinity".
  const double scale = std::fabs(h[6] * a) + std::fabs(h[7] * b) + std::fabs(h[8]);
  if (!(std::fabs(w) > 1e-12 * scale)) return std::nullopt;
  const std::array<double, 2> world{x / w, y / w};
  if (!std::isfinite(world[0]) || !std::isfinite(world[1])) return std::nullopt;
  return world;
}

Homography Homography::inverse() const {
  const Eigen::Matrix3d m = to_matrix(*this);
  if (is_singular(m)) throw InputError("homography: the matrix is singular (not invertible)");
  return from_matrix(m.inverse());
}

Homography parse_homography(std::string_view text, std::string_view source) {
  const std::string file(source);
  const std::string expected = "expected a 3x3 homography: 3 lines of 3 numbers (rows of H)";
  Homography out;
  int rows = 0;
  long line = 0;
  long last_line = 0;
  std::string buffer;
  std::size_t pos = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line;
    const std::string_view row = trim(text.substr(pos, end - pos));
    pos = end + 1;
    if (row.empty() || row.front() == '#') continue;
    last_line = line;
    if (rows == 3) throw InputError(file, line, "", expected + ", got a 4th row");
    const auto fields = row_fields(row, buffer);
    if (fields.size() != 3)
      throw InputError(file, line, "row " + std::to_string(rows + 1),
                       expected + ", got " + std::to_string(fields.size()) +
                           (fields.size() == 1 ? " number" : " numbers"));
    for (std::size_t c = 0; c < 3; ++c) {
      const auto value = parse_double(fields[c]);
      if (!value || !std::isfinite(*value))
        throw InputError(file, line, "row " + std::to_string(rows + 1),
                         "expected a finite number, got '" + std::string(fields[c]) + "'");
      out.h[static_cast<std::size_t>(3 * rows) + c] = *value;
    }
    ++rows;
  }
  if (rows < 3)
    throw InputError(file, last_line, "", expected + ", got " + std::to_string(rows) + " rows");
  if (is_singular(to_matrix(out)))
    throw InputError(file, 0, "",
                     "the homography is singular (determinant 0 up to rounding): it cannot map "
                     "pixels to a ground plane");
  return out;
}

Homography read_homography(const std::filesystem::path& path) {
  return parse_homography(read_file(path), path.string());
}

}  // namespace pdm::identify
