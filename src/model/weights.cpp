#include "model/weights.h"

#include <algorithm>
#include <cstring>

#include "quant/weight_quant.h"
#include "runtime/dtype.h"
#include "runtime/vk_check.h"

namespace vge::model {

Weights::Weights(Context& ctx, std::shared_ptr<const io::SafetensorsFile> file) : ctx_(ctx), file_(std::move(file)) {
  uint64_t fp32_bytes = 0;
  for (const auto& name : file_->names()) {  // device bytes: quantised (1-byte) tensors stay as stored
    const auto& info = file_->info(name);
    fp32_bytes += uint64_t(info.numel()) * (info.element_size == 1 ? 1 : 4);
  }
  streaming_ = fp32_bytes > ctx_.allocator().stats().budget / 2;
  placeholders_ = !file_->has_data();  // shapes only: allocate, never read
}

Shape Weights::shape(const std::string& name) const {
  const auto* info = file_->find(name);
  if (info) return info->shape;
  if (auto q = quant::find_quantized(*file_, name)) return q->original;
  throw Error(file_->path().string() + ": missing tensor " + name);
}

namespace {
bool resident(const ops::GemmWeightTensors& t) { return t.weight.data.buffer != VK_NULL_HANDLE; }

// An fp32 weight [N, K] (GEMM order) quantised on the host as quantize_checkpoint stores it.
ops::GemmWeightTensors upload_simulated(Context& ctx, quant::Scheme p, const std::vector<float>& w, int64_t N, int64_t K,
                                        const quant::QuantizeOptions& o, const std::string& name) {
  switch (p) {
    case quant::Scheme::Int8: {
      const auto q = quant::quantize_int8(w, N, K, o.int8_mean);
      return ops::upload_weight_i8(ctx, q.q.data(), q.scale.data(), q.mean.empty() ? nullptr : q.mean.data(), N, K, name);
    }
    case quant::Scheme::Int8Group: {
      const auto q = quant::quantize_int8_group(w, N, K, o.group8);
      return ops::upload_weight_i8g(ctx, q.q.data(), q.scales.data(), N, K, o.group8, name);
    }
    case quant::Scheme::Int4: {
      const auto q = quant::quantize_int4(w, N, K, o.group, o.int4_offset);
      return ops::upload_weight_i4(ctx, q.packed.data(), q.params.data(), N, K, o.group, name);
    }
    case quant::Scheme::F16: {
      std::vector<uint16_t> h(w.size());
      for (size_t i = 0; i < w.size(); ++i) h[i] = f32_to_f16(w[i]);
      return ops::upload_weight_f16(ctx, h.data(), N, K, name);
    }
  }
  throw Error("upload_simulated: unknown precision");
}

// Into the entry a released name kept (release() says why), else a new one.
template <class Map, class Value>
Value& keep_in_cache(Map& cache, const std::string& name, Value&& v) {
  auto it = cache.find(name);
  if (it == cache.end()) return cache.emplace(name, std::move(v)).first->second;
  it->second = std::move(v);
  return it->second;
}
}  // namespace

bool Weights::has_cached(const std::string& key) const {
  auto it = cache_.find(key);
  return it != cache_.end() && it->second.allocated();
}

const ops::GemmWeight& Weights::gemm(const std::string& name, quant::GemmLayout layout) {
  if (auto it = gemm_cache_.find(name); it != gemm_cache_.end() && resident(it->second)) return it->second.weight;
  const std::string& path = file_->path().string();
  ops::GemmWeightTensors t;
  if (auto q = quant::find_quantized(*file_, name)) {
    if (q->layout != layout)
      throw Error(path + ": " + name + ": quantised in the " + quant::layout_name(q->layout) + " order, but the model "
                  "multiplies it in the " + quant::layout_name(layout) + " order");
    if (placeholders_) {
      t = placeholder_gemm(name, layout);
    } else if (q->scheme == quant::Scheme::Int8) {
      const auto qb = file_->data(quant::q8_name(name));
      const auto scale = file_->to_f32(quant::scale_name(name));
      const auto mean = q->has_mean ? file_->to_f32(quant::mean_name(name)) : std::vector<float>{};
      t = ops::upload_weight_i8(ctx_, reinterpret_cast<const int8_t*>(qb.data()), scale.data(),
                                mean.empty() ? nullptr : mean.data(), q->N, q->K, name);
      file_->drop_pages(quant::q8_name(name));
    } else if (q->scheme == quant::Scheme::Int8Group) {
      const auto qb = file_->data(quant::q8g_name(name));
      const auto scales = file_->to_f32(quant::q8g_scales_name(name));
      t = ops::upload_weight_i8g(ctx_, reinterpret_cast<const int8_t*>(qb.data()), scales.data(), q->N, q->K, q->group,
                                 name);
      file_->drop_pages(quant::q8g_name(name));
    } else if (q->scheme == quant::Scheme::F16) {
      const auto hb = file_->data(quant::f16_name(name));
      std::vector<uint16_t> h(hb.size() / 2);  // the mapping need not be 2-aligned
      std::memcpy(h.data(), hb.data(), hb.size());
      t = ops::upload_weight_f16(ctx_, h.data(), q->N, q->K, name);
      file_->drop_pages(quant::f16_name(name));
    } else {
      const auto qb = file_->data(quant::q4_name(name));
      const auto gb = file_->data(quant::q4_groups_name(name));
      std::vector<uint32_t> groups(gb.size() / 4);  // the mapping need not be 4-aligned
      std::memcpy(groups.data(), gb.data(), gb.size());
      t = ops::upload_weight_i4(ctx_, reinterpret_cast<const uint8_t*>(qb.data()), groups.data(), q->N, q->K, q->group,
                                name);
      file_->drop_pages(quant::q4_name(name));
    }
  } else {
    const Shape s = shape(name);
    if (s.size() != 2 && s.size() != 4)
      throw Error(path + ": " + name + ": got " + shape_string(s) + ", expected a 2-D or 4-D weight");
    const Shape g = quant::gemm_shape(s, layout);
    if (placeholders_) {
      t = placeholder_gemm(name, layout);
    } else {
      const std::optional<quant::Scheme> p = override_ ? override_(name) : std::nullopt;
      const io::TensorInfo& info = file_->info(name);
      if (!p && layout == quant::GemmLayout::Linear && info.dtype == DType::F32) {
        // Straight from the file's mapping into the device's order (ops::upload_weight_f32 reads
        // it with memcpy only, so the mapping's alignment does not matter).
        t = ops::upload_weight_f32(ctx_, reinterpret_cast<const float*>(file_->data(name).data()), g[0], g[1], name);
      } else {
        const auto w = quant::to_gemm_order(file_->to_f32(name), s, layout);
        t = p ? upload_simulated(ctx_, *p, w, g[0], g[1], override_options_, name)
              : ops::upload_weight_f32(ctx_, w.data(), g[0], g[1], name);
      }
      file_->drop_pages(name);
    }
  }
  note_upload(name, t.weight.device_bytes());
  return keep_in_cache(gemm_cache_, name, std::move(t)).weight;
}

// The device tensors of a GEMM weight, allocated but not read from the file: the first weight of
// each kind is uploaded from zeros by ops (the device's order, padding and packing), the others
// allocate tensors of that one's shapes.
ops::GemmWeightTensors Weights::placeholder_gemm(const std::string& name, quant::GemmLayout layout) {
  const auto q = quant::find_quantized(*file_, name);
  const Shape g = q ? Shape{q->N, q->K} : quant::gemm_shape(shape(name), layout);
  const std::string key = std::string(q ? quant::scheme_name(q->scheme) : "f32") + " " + shape_string(g) + " g" +
                          std::to_string(q ? q->group : 0) + (q && q->has_mean ? " mean" : "");
  const int64_t N = g[0], K = g[1];
  ops::GemmWeightTensors t;
  if (auto it = placeholder_templates_.find(key); it != placeholder_templates_.end()) {
    const PlaceholderTemplate& p = it->second;
    t.weight = p.weight;
    const auto alloc = [&](const TensorLayout& l, bool present, Tensor& dst, BufferSpan& span, const std::string& n) {
      if (!present) return;
      dst = Tensor(ctx_, l.shape, l.dtype, n);
      span = dst.view().span;
    };
    alloc(p.data, true, t.data, t.weight.data, name);
    alloc(p.channel, p.weight.channel.size != 0, t.channel, t.weight.channel, name + ".scale");
    alloc(p.groups, p.weight.groups.size != 0, t.groups, t.weight.groups, name + ".groups");
    return t;
  }
  if (q && q->scheme == quant::Scheme::Int8) {
    const std::vector<int8_t> qb(size_t(N * K), 0);
    const std::vector<float> scale(size_t(N), 0.f), mean(q->has_mean ? size_t(N) : 0, 0.f);
    t = ops::upload_weight_i8(ctx_, qb.data(), scale.data(), q->has_mean ? mean.data() : nullptr, N, K, name);
  } else if (q && q->scheme == quant::Scheme::Int8Group) {
    const std::vector<int8_t> qb(size_t(N * K), 0);
    const std::vector<float> scales(size_t(N * ((K + q->group - 1) / q->group)), 0.f);
    t = ops::upload_weight_i8g(ctx_, qb.data(), scales.data(), N, K, q->group, name);
  } else if (q && q->scheme == quant::Scheme::F16) {
    const std::vector<uint16_t> h(size_t(N * K), 0);
    t = ops::upload_weight_f16(ctx_, h.data(), N, K, name);
  } else if (q) {
    const int64_t n_groups = (K + q->group - 1) / q->group;
    const std::vector<uint8_t> qb(size_t(N * ((K + 1) / 2)), 0);
    const std::vector<uint32_t> groups(size_t(N * n_groups), 0u);
    t = ops::upload_weight_i4(ctx_, qb.data(), groups.data(), N, K, q->group, name);
  } else {
    const std::vector<float> w(size_t(N * K), 0.f);
    t = ops::upload_weight_f32(ctx_, w.data(), N, K, name);
  }
  placeholder_templates_[key] = {t.weight, {t.data.shape(), t.data.dtype()}, {t.channel.shape(), t.channel.dtype()},
                                 {t.groups.shape(), t.groups.dtype()}};
  return t;
}

const Tensor& Weights::get(const std::string& name, const Shape& expected) {
  if (auto it = cache_.find(name); it != cache_.end() && it->second.allocated()) return it->second;
  const Shape s = shape(name);
  if (!expected.empty() && s != expected)
    throw Error(file_->path().string() + ": " + name + ": got " + shape_string(s) + ", expected " +
                shape_string(expected));
  Tensor t(ctx_, s, DType::F32, name);
  note_upload(name, t.bytes());
  const auto& info = file_->info(name);
  if (placeholders_) {
    // allocated, left as it is
  } else if (info.dtype == DType::F32) {
    auto bytes = file_->data(name);
    t.upload(ctx_, bytes.data(), bytes.size());  // one copy: from the mmap into device memory
  } else {
    auto f = file_->to_f32(name);
    t.upload(ctx_, f.data(), f.size() * 4);
  }
  if (!placeholders_) file_->drop_pages(name);  // the mapping's pages are not needed once uploaded (host RSS)
  return keep_in_cache(cache_, name, std::move(t));
}

std::vector<float> Weights::host(const std::string& name) const {
  if (!file_->contains(name)) throw Error(file_->path().string() + ": missing tensor " + name);
  return file_->to_f32(name);
}

const Tensor& Weights::derived(const std::string& key, Shape shape, const std::vector<float>& values) {
  if (auto it = cache_.find(key); it != cache_.end() && it->second.allocated()) return it->second;
  if (int64_t(values.size()) != numel(shape)) throw Error("derived tensor " + key + ": size mismatch");
  Tensor t = Tensor::from_host(ctx_, std::move(shape), values.data(), key);
  note_upload(key, t.bytes());
  return keep_in_cache(cache_, key, std::move(t));
}

void Weights::note_upload(const std::string& name, uint64_t bytes) {
  if (loaded_.emplace(name, bytes).second) loaded_bytes_ += bytes;
  held_bytes_ += bytes;
  max_held_bytes_ = std::max(max_held_bytes_, held_bytes_);
}

void Weights::release(const std::string& prefix) {
  // Entries are emptied, never erased: modules hold pointers to them (see weights.h).
  for (auto it = cache_.lower_bound(prefix); it != cache_.end() && it->first.rfind(prefix, 0) == 0; ++it) {
    if (!it->second.allocated()) continue;
    held_bytes_ -= it->second.bytes();
    it->second = Tensor{};
  }
  for (auto it = gemm_cache_.lower_bound(prefix); it != gemm_cache_.end() && it->first.rfind(prefix, 0) == 0; ++it) {
    if (!resident(it->second)) continue;
    held_bytes_ -= it->second.weight.device_bytes();
    it->second = ops::GemmWeightTensors{};
  }
}

size_t Weights::device_bytes() const {
  size_t n = 0;
  for (auto& [name, t] : cache_)
    if (t.allocated()) n += t.bytes();
  for (auto& [name, t] : gemm_cache_)
    if (resident(t)) n += t.weight.device_bytes();
  return n;
}

}  // namespace vge::model
