# Writes OUTPUT, a C++ source defining `std::string_view NAMESPACE::SYMBOL()` as the text of
# INPUT (one raw string literal). Run by vge_embed_text_files (EmbedTextFiles.cmake).
file(READ "${INPUT}" text)
set(delimiter "vge_embed")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains )${delimiter}\" and cannot be embedded as a raw string literal")
endif()
file(WRITE "${OUTPUT}.tmp"
     "// Generated from ${INPUT} by cmake/EmbedTextFile.cmake.\n#include <string_view>\n\n"
     "namespace ${NAMESPACE} {\n\n// A char array, not a constexpr string_view: its length is known without a constexpr strlen\n"
     "// (which stops at 262144 steps).\nstatic constexpr char text[] = R\"${delimiter}(")
file(APPEND "${OUTPUT}.tmp" "${text}")
file(APPEND "${OUTPUT}.tmp" ")${delimiter}\";\n\nstd::string_view ${SYMBOL}() { return {text, sizeof text - 1}; }\n\n}  // namespace ${NAMESPACE}\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
