#include "model/weights.h"

#include "runtime/vk_check.h"

namespace vge::model {

Weights::Weights(Context& ctx, std::shared_ptr<const io::SafetensorsFile> file) : ctx_(ctx), file_(std::move(file)) {
  uint64_t fp32_bytes = 0;
  for (const auto& name : file_->names()) fp32_bytes += uint64_t(file_->info(name).numel()) * 4;
  streaming_ = fp32_bytes > ctx_.allocator().stats().budget / 2;
}

Shape Weights::shape(const std::string& name) const {
  const auto* info = file_->find(name);
  if (!info) throw Error(file_->path().string() + ": missing tensor " + name);
  return info->shape;
}

const Tensor& Weights::get(const std::string& name, const Shape& expected) {
  if (auto it = cache_.find(name); it != cache_.end()) return it->second;
  const Shape s = shape(name);
  if (!expected.empty() && s != expected)
    throw Error(file_->path().string() + ": " + name + ": got " + shape_string(s) + ", expected " +
                shape_string(expected));
  Tensor t(ctx_, s, DType::F32, name);
  const auto& info = file_->info(name);
  if (info.dtype == DType::F32) {
    auto bytes = file_->data(name);
    t.upload(ctx_, bytes.data(), bytes.size());  // one copy: from the mmap into device memory
  } else {
    auto f = file_->to_f32(name);
    t.upload(ctx_, f.data(), f.size() * 4);
  }
  file_->drop_pages(name);  // the mapping's pages are not needed once uploaded (host RSS)
  return cache_.emplace(name, std::move(t)).first->second;
}

std::vector<float> Weights::host(const std::string& name) const {
  if (!file_->contains(name)) throw Error(file_->path().string() + ": missing tensor " + name);
  return file_->to_f32(name);
}

const Tensor& Weights::derived(const std::string& key, Shape shape, const std::vector<float>& values) {
  if (auto it = cache_.find(key); it != cache_.end()) return it->second;
  if (int64_t(values.size()) != numel(shape)) throw Error("derived tensor " + key + ": size mismatch");
  return cache_.emplace(key, Tensor::from_host(ctx_, std::move(shape), values.data(), key)).first->second;
}

void Weights::release(const std::string& prefix) {
  for (auto it = cache_.begin(); it != cache_.end();)
    it = it->first.rfind(prefix, 0) == 0 ? cache_.erase(it) : std::next(it);
}

size_t Weights::device_bytes() const {
  size_t n = 0;
  for (auto& [name, t] : cache_) n += t.bytes();
  return n;
}

}  // namespace vge::model
