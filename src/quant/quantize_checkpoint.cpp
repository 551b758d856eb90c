#include "quant/quantize_checkpoint.h"

#include <chrono>
#include <cstring>

#include "io/safetensors_writer.h"
#include "quant/weight_quant.h"

namespace vge::quant {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string shape_dims(const Shape& s) {
  std::string r;
  for (size_t i = 0; i < s.size(); ++i) r += (i ? "x" : "") + std::to_string(s[i]);
  return r;
}

template <class T>
std::span<const std::byte> bytes_of(const std::vector<T>& v) {
  return std::as_bytes(std::span<const T>(v));
}

}  // namespace

bool quantizes(const std::string& name, const Shape& shape, const QuantizeOptions& o) {
  return ends_with(name, ".weight") && (shape.size() == 2 || shape.size() == 4) && numel(shape) >= o.min_params;
}

QuantizeReport quantize_checkpoint(const std::filesystem::path& in, const std::filesystem::path& out,
                                   const QuantizeOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.scheme == Scheme::Int4 && (o.group <= 0 || o.group % 32 != 0))
    throw Error("quantize: int4 group must be 32, 64 or 128 (a multiple of 32), got " + std::to_string(o.group));
  io::SafetensorsFile src(in);
  if (is_quantized_file(src)) throw Error(in.string() + ": already a quantised file");

  // Declarations first (the writer puts the whole header up front); shapes follow from the source.
  std::vector<io::TensorDecl> decls;
  io::Metadata meta{{kFormatKey, kFormatValue}, {kSchemeKey, scheme_name(o.scheme)}, {kSourceKey, in.filename().string()}};
  if (o.scheme == Scheme::Int4) meta[kGroupKey] = std::to_string(o.group);
  QuantizeReport rep;
  for (const auto& name : src.names()) {
    const auto& info = src.info(name);
    rep.total_params += info.numel();
    rep.source_bytes += info.bytes();
    if (!quantizes(name, info.shape, o)) {
      if (!info.dtype) throw Error(in.string() + ": " + name + ": unsupported dtype " + info.dtype_name);
      decls.push_back({name, *info.dtype, info.shape});
      continue;
    }
    const GemmLayout layout = layout_for(name, info.shape);
    const Shape g = gemm_shape(info.shape, layout);
    meta[layout_key(name)] = std::string(layout_name(layout)) + " " + shape_dims(info.shape);
    if (o.scheme == Scheme::Int8) {
      decls.push_back({q8_name(name), DType::I8, g});
      decls.push_back({scale_name(name), DType::F32, {g[0]}});
      if (o.int8_mean) decls.push_back({mean_name(name), DType::F32, {g[0]}});
    } else {
      decls.push_back({q4_name(name), DType::U8, {g[0], (g[1] + 1) / 2}});
      decls.push_back({q4_groups_name(name), DType::I32, {g[0], (g[1] + o.group - 1) / o.group}});
    }
    rep.quantized_params += info.numel();
    ++rep.quantized_tensors;
  }
  rep.tensors = src.size();

  io::SafetensorsWriter w(out, decls, meta);
  size_t done = 0;
  std::vector<float> values;
  for (const auto& name : src.names()) {
    const auto& info = src.info(name);
    if (!quantizes(name, info.shape, o)) {
      w.write(name, src.data(name));  // as stored, byte for byte
    } else {
      values.resize(size_t(info.numel()));
      src.read_f32(name, values);
      const GemmLayout layout = layout_for(name, info.shape);
      const Shape g = gemm_shape(info.shape, layout);
      std::vector<float> gw = to_gemm_order(std::move(values), info.shape, layout);
      if (o.scheme == Scheme::Int8) {
        Int8Weight q = quantize_int8(gw, g[0], g[1], o.int8_mean);
        w.write(q8_name(name), bytes_of(q.q));
        w.write(scale_name(name), bytes_of(q.scale));
        if (o.int8_mean) {
          if (q.mean.empty()) q.mean.assign(size_t(g[0]), 0.f);  // no row needed one: zeros
          w.write(mean_name(name), bytes_of(q.mean));
        }
      } else {
        const Int4Weight q = quantize_int4(gw, g[0], g[1], o.group, o.int4_offset);
        w.write(q4_name(name), bytes_of(q.packed));
        w.write(q4_groups_name(name), bytes_of(q.params));
      }
      values = std::move(gw);  // keep the allocation for the next tensor
    }
    src.drop_pages(name);  // host RSS stays bounded by the tensor at hand
    if (o.progress) o.progress(++done, src.size(), name);
  }
  w.commit();
  rep.output_bytes = w.file_bytes();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace vge::quant
