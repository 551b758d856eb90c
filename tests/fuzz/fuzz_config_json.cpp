// Fuzz target: the bytes as a config.json (--config; the golden fixtures' format) ->
// model::parse_config, and for an accepted config the checkpoint it implies
// (model::checkpoint_spec), which every --config run builds next.
#include "fuzz_util.h"
#include "model/checkpoint_spec.h"
#include "model/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto config = vge::model::parse_config(vge::fuzz::as_text(data, size), "fuzz/config.json");
    const auto spec = vge::model::checkpoint_spec(config);
    (void)spec.num_parameters();
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
