#pragma once
// Errors that reach the user name where the problem is and what was expected, in one line.
#include <functional>
#include <stdexcept>
#include <string>

namespace pdm {

/// Bad input: a file, row/line or field that does not hold what was expected.
/// what() is the whole one-line message, e.g.
///   "scenarios/pt.toml:12: agents[3].radius_m: expected a number in [0.05, 10], got -1".
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  /// Builds "<file>:<line>: <field>: <message>", leaving out the parts that are empty/zero.
  InputError(const std::string& file, long line, const std::string& field,
             const std::string& message);
};

/// A failure while doing the work (I/O, external library), not the user's input.
class RuntimeError : public std::runtime_error {
 public:
  explicit RuntimeError(const std::string& message) : std::runtime_error(message) {}
};

/// A program's main body: returns what `body` returns, or, when `body` throws, prints the error
/// as the one line "<program>: error: <message>" on stderr and returns 1.
int report_errors(const char* program, const std::function<int()>& body);

}  // namespace pdm
