#pragma once
// Line reader shared by the text formats of the evaluation readers (TUM
// trajectories, calibration.txt, COLMAP models): skips blank and '#' lines and
// turns every problem into an IoError that names "file:line".
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace vge::io {

class TextLines {
 public:
  explicit TextLines(std::filesystem::path file);  // IoError "<file>: cannot open"

  // Advances to the next line that is neither blank nor a '#' comment.
  bool next();
  // Advances to the very next line, whatever it holds (COLMAP's POINTS2D line may be empty).
  bool next_raw();

  const std::string& line() const { return line_; }
  int number() const { return lineno_; }
  const std::filesystem::path& file() const { return file_; }

  // Throws IoError "<file>:<line>: <what>".
  [[noreturn]] void fail(const std::string& what) const;
  // The current line split on whitespace.
  std::vector<std::string> fields() const;
  // Parses `field` as a finite double / an integer, or fails naming `what`.
  double to_double(const std::string& field, std::string_view what) const;
  long long to_int(const std::string& field, std::string_view what) const;

 private:
  std::filesystem::path file_;
  std::ifstream in_;
  std::string line_;
  int lineno_ = 0;
};

}  // namespace vge::io
