#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>

#include "io/atomic_file.h"
#include "io/ply.h"

namespace vge::io {

namespace {

struct Property {
  std::string name;
  char kind = 'f';  // 'i' signed, 'u' unsigned, 'f' floating
  size_t bytes = 4;
  size_t offset = 0;
};

std::optional<Property> scalar_type(const std::string& t) {
  if (t == "char" || t == "int8") return Property{"", 'i', 1};
  if (t == "uchar" || t == "uint8") return Property{"", 'u', 1};
  if (t == "short" || t == "int16") return Property{"", 'i', 2};
  if (t == "ushort" || t == "uint16") return Property{"", 'u', 2};
  if (t == "int" || t == "int32") return Property{"", 'i', 4};
  if (t == "uint" || t == "uint32") return Property{"", 'u', 4};
  if (t == "float" || t == "float32") return Property{"", 'f', 4};
  if (t == "double" || t == "float64") return Property{"", 'f', 8};
  return std::nullopt;
}

double load(const char* p, const Property& prop) {
  switch (prop.kind * 16 + int(prop.bytes)) {  // little-endian host (ply_write.cpp asserts it)
    case 'i' * 16 + 1: { int8_t v; std::memcpy(&v, p, 1); return v; }
    case 'u' * 16 + 1: { uint8_t v; std::memcpy(&v, p, 1); return v; }
    case 'i' * 16 + 2: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case 'u' * 16 + 2: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case 'i' * 16 + 4: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case 'u' * 16 + 4: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case 'f' * 16 + 4: { float v; std::memcpy(&v, p, 4); return v; }
    default: { double v; std::memcpy(&v, p, 8); return v; }
  }
}

// As written in the file: "300", "-0.5", "nan" (not std::to_string's "300.000000").
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

PointCloud read_ply(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file.string() + ": cannot open");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_ply(data, file.string());
}

PointCloud parse_ply(std::string_view data, const std::string& label) {
  const auto fail = [&](const std::string& what) -> void { throw IoError(label + ": " + what); };
  if (data.rfind("ply\n", 0) != 0 && data.rfind("ply\r\n", 0) != 0) fail("not a PLY file (no 'ply' magic)");
  const size_t end = data.find("end_header\n");
  if (end == std::string::npos) fail("PLY header has no end_header");

  std::istringstream header(std::string(data.substr(0, end)));
  std::string line, format;
  size_t vertices = 0, stride = 0;
  int element = 0;  // elements seen; only the first (vertex) is read
  std::vector<Property> props;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      ls >> format;
    } else if (word == "element") {
      std::string name;
      size_t count = 0;
      ls >> name >> count;
      if (++element == 1) {
        if (name != "vertex") fail("first PLY element is '" + name + "', expected 'vertex'");
        vertices = count;
      }
    } else if (word == "property" && element == 1) {
      std::string type, name;
      ls >> type >> name;
      if (type == "list") fail("vertex property lists are not supported ('" + line + "')");
      auto prop = scalar_type(type);
      if (!prop) fail("unknown PLY property type '" + type + "'");
      prop->name = name;
      prop->offset = stride;
      stride += prop->bytes;
      props.push_back(*prop);
    }
  }
  if (format != "binary_little_endian") fail("PLY format '" + format + "' is not supported (binary_little_endian only)");
  const auto find = [&](const char* name) -> const Property* {
    for (const auto& p : props)
      if (p.name == name) return &p;
    return nullptr;
  };
  const Property *x = find("x"), *y = find("y"), *z = find("z");
  if (!x || !y || !z) fail("PLY vertex has no x/y/z properties");
  const Property *r = find("red"), *g = find("green"), *b = find("blue"), *c = find("confidence");
  const size_t body = end + std::strlen("end_header\n");
  // vertices * stride may overflow (the count is the file's word): compare by division.
  if (vertices > (data.size() - body) / stride)
    fail("truncated: header promises " + std::to_string(vertices) + " vertices of " + std::to_string(stride) +
         " bytes, file has " + std::to_string(data.size() - body) + " bytes after the header");

  // A colour property of a wider type (ushort, float) may hold what no uchar can: converting
  // it would wrap (or be undefined for a float), so it is refused with its vertex.
  const auto colour = [&](size_t vertex, const Property& p, double v) -> uint8_t {
    if (!(v >= 0 && v <= 255))
      fail("vertex " + std::to_string(vertex) + ": " + p.name + " " + number(v) + " is outside 0..255");
    return uint8_t(v);
  };
  PointCloud cloud;
  for (size_t i = 0; i < vertices; ++i) {
    const char* rec = data.data() + body + i * stride;
    cloud.xyz.emplace_back(float(load(rec + x->offset, *x)), float(load(rec + y->offset, *y)),
                           float(load(rec + z->offset, *z)));
    if (r && g && b)
      cloud.rgb.push_back({colour(i, *r, load(rec + r->offset, *r)), colour(i, *g, load(rec + g->offset, *g)),
                           colour(i, *b, load(rec + b->offset, *b))});
    if (c) cloud.confidence.push_back(float(load(rec + c->offset, *c)));
  }
  return cloud;
}

}  // namespace vge::io
