#pragma once
// Base64 (RFC 4648, with padding): how the page carries binary arrays and JPEGs as text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace vge::view {

std::string base64(const void* data, size_t bytes);
inline std::string base64(std::string_view s) { return base64(s.data(), s.size()); }

}  // namespace vge::view
