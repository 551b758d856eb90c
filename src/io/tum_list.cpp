#include "io/tum_list.h"

#include <fstream>
#include <sstream>

#include "io/atomic_file.h"

namespace vge::io {

std::vector<TimedPath> read_tum_list(const std::filesystem::path& list_file) {
  std::ifstream in(list_file);
  if (!in) throw IoError(list_file.string() + ": cannot open");
  const auto folder = list_file.parent_path();
  std::vector<TimedPath> out;
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    TimedPath tp;
    std::string rel;
    if (!(ss >> tp.timestamp >> rel))
      throw IoError(list_file.string() + ":" + std::to_string(lineno) + ": expected 'timestamp path', got '" + line + "'");
    tp.path = folder / rel;
    out.push_back(std::move(tp));
  }
  return out;
}

}  // namespace vge::io
