#include "io/dataset_text_lines.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "io/atomic_file.h"

namespace vge::io {

TextLines::TextLines(std::filesystem::path file) : file_(std::move(file)), in_(file_) {
  if (!in_) throw IoError(file_.string() + ": cannot open");
}

bool TextLines::next_raw() {
  if (!std::getline(in_, line_)) return false;
  ++lineno_;
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();  // files written on Windows
  return true;
}

bool TextLines::next() {
  while (next_raw()) {
    const auto first = line_.find_first_not_of(" \t");
    if (first != std::string::npos && line_[first] != '#') return true;
  }
  return false;
}

void TextLines::fail(const std::string& what) const {
  throw IoError(file_.string() + ":" + std::to_string(lineno_) + ": " + what);
}

std::vector<std::string> TextLines::fields() const {
  std::istringstream ss(line_);
  std::vector<std::string> out;
  for (std::string f; ss >> f;) out.push_back(std::move(f));
  return out;
}

double TextLines::to_double(const std::string& field, std::string_view what) const {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(field.c_str(), &end);
  if (end == field.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    fail("bad " + std::string(what) + " '" + field + "' in '" + line_ + "'");
  return v;
}

long long TextLines::to_int(const std::string& field, std::string_view what) const {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(field.c_str(), &end, 10);
  if (end == field.c_str() || *end != '\0' || errno == ERANGE)
    fail("bad " + std::string(what) + " '" + field + "' in '" + line_ + "'");
  return v;
}

}  // namespace vge::io
