// Fuzz target: the bytes as a .txt frame list (`select INPUT` / `reconstruct INPUT`: a path
// per line, or a TUM "timestamp path" list, told apart by its first entry) ->
// io::FrameSource::open through a scratch file. Only the list is read: the frames it names
// are not decoded. The natural order of image folders is checked on the listed names too
// (std::sort needs a strict weak order: never a < b and b < a).
#include "fuzz_util.h"
#include "io/frames.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto file = vge::fuzz::scratch_dir() / "frames.txt";
  const std::string_view text = vge::fuzz::as_text(data, size);
  vge::fuzz::write_file(file, text);
  try {
    const auto source = vge::io::FrameSource::open(file, {});
    (void)source->kind();
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  std::vector<std::string> names;
  for (size_t at = 0; at <= text.size();) {
    size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    names.emplace_back(text.substr(at, end - at));
    at = end + 1;
  }
  for (size_t i = 0; i + 1 < names.size(); ++i) {
    const auto& a = names[i];
    const auto& b = names[i + 1];
    if (vge::io::natural_less(a, a) || (vge::io::natural_less(a, b) && vge::io::natural_less(b, a))) __builtin_trap();
  }
  return 0;
}
