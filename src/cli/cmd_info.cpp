// `vggt-edge info [--json]`: every Vulkan device and its capabilities, and which one is chosen.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "runtime/context.h"
#include "runtime/device_select.h"
#include "runtime/llvmpipe_width.h"

namespace vge::cli {

namespace {

const char* yes(bool b) { return b ? "yes" : "no"; }

void print_device(size_t i, const DeviceCaps& c, bool chosen) {
  std::printf("device %zu%s: %s (%s, Vulkan %u.%u.%u, driver %s)\n", i, chosen ? " [selected]" : "",
              c.name.c_str(), c.type.c_str(), VK_API_VERSION_MAJOR(c.api_version),
              VK_API_VERSION_MINOR(c.api_version), VK_API_VERSION_PATCH(c.api_version),
              c.driver_info.empty() ? c.driver_name.c_str() : c.driver_info.c_str());
  std::printf("  memory: %s device-local, %s\n", format_bytes(c.device_local_bytes).c_str(),
              c.uma ? "unified (host writes directly)" : "discrete (staging copies)");
  std::printf("  limits: storage binding %s, texel buffer %u elements, allocation %s, push constants %u B, "
              "shared %u B, workgroup %u invocations\n",
              format_bytes(c.max_storage_buffer_range).c_str(), c.max_texel_buffer_elements,
              format_bytes(c.max_memory_allocation_size).c_str(), c.max_push_constants_size,
              c.max_shared_memory, c.max_workgroup_invocations);
  std::printf("  subgroup: %u lanes (%u..%u), arithmetic %s, shuffle %s\n", c.subgroup_size,
              c.min_subgroup_size, c.max_subgroup_size, yes(c.subgroup_arithmetic), yes(c.subgroup_shuffle));
  std::printf("  numerics: 16-bit storage %s, 8-bit storage %s, fp16 math %s, int8 math %s, "
              "int dot product %s%s, cooperative matrix %s\n",
              yes(c.storage_16bit), yes(c.storage_8bit), yes(c.shader_float16), yes(c.shader_int8),
              yes(c.integer_dot_product), c.integer_dot_product_accelerated ? " (accelerated)" : "",
              yes(c.cooperative_matrix));
  if (c.cooperative_matrix) {
    std::string shapes;
    for (const auto& m : c.coopmat_f16_f32)
      shapes += (shapes.empty() ? "" : ", ") + to_string(m);
    std::printf("  cooperative matrix fp16 x fp16 + fp32 (subgroup, MxNxK): %s\n", shapes.empty() ? "none" : shapes.c_str());
  }
  if (c.profile.active()) {
    std::printf("  profile: %s (%s, VGGT_EDGE_LIMITS): %zu change%s\n", c.profile.name.c_str(), c.profile.file.c_str(),
                c.profile.changes.size(), c.profile.changes.size() == 1 ? "" : "s");
    for (const auto& ch : c.profile.changes) std::printf("    %s\n", ch.c_str());
    for (const auto& k : c.profile.kept) std::printf("    not applied: %s\n", k.c_str());
  }
  if (c.vk_type == VK_PHYSICAL_DEVICE_TYPE_CPU)
    std::printf("  vector width: %s\n", choose_llvmpipe_vector_width().why.c_str());
  if (c.timestamps)
    std::printf("  timestamps: %u valid bits, period %.3g ns\n", c.timestamp_valid_bits, c.timestamp_period_ns);
  else
    std::printf("  timestamps: not supported\n");
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "List Vulkan devices and their capabilities");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Machine-readable output");
  cmd->callback([json] {
    Instance instance(InstanceOptions{false});
    auto devices = Context::enumerate(instance);
    std::string spec;
    if (const char* env = std::getenv("VGGT_EDGE_DEVICE")) spec = env;
    const size_t chosen = choose_device(devices, spec);  // throws the "no device" message
    if (*json) {
      nlohmann::json out;
      out["selected"] = chosen;
      const LlvmpipeWidth& width = choose_llvmpipe_vector_width();
      out["llvmpipe_vector_width"] = {{"value", width.value.empty() ? nlohmann::json() : nlohmann::json(width.value)},
                                      {"set_by_vggt_edge", width.set_by_us}, {"why", width.why}};
      out["devices"] = nlohmann::json::array();
      for (auto& d : devices) out["devices"].push_back(to_json(d));
      std::cout << out.dump(2) << "\n";
      return;
    }
    for (size_t i = 0; i < devices.size(); ++i) print_device(i, devices[i], i == chosen);
  });
}

}  // namespace vge::cli
