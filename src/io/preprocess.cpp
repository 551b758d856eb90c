#include "io/preprocess.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/atomic_file.h"
#include "io/pil_resize.h"

namespace vge::io {

PreprocessMode parse_preprocess_mode(const std::string& s) {
  if (s == "crop") return PreprocessMode::Crop;
  if (s == "pad") return PreprocessMode::Pad;
  throw UsageError("unknown preprocessing mode '" + s + "' (crop or pad)");
}

std::vector<uint8_t> decode_rgb8(const std::filesystem::path& path, int& width, int& height) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path.string() + ": no such image file");
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw IoError(path.string() + ": cannot decode the image (corrupt or not an image)");
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  else if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
  cv::Mat rgb;
  switch (m.channels()) {
    case 1: cv::cvtColor(m, rgb, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB); break;
    case 4: {
      // Image.alpha_composite(white, img): out = a*c + (1-a)*255, rounded as PIL does.
      rgb.create(m.rows, m.cols, CV_8UC3);
      for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x) {
          const cv::Vec4b p = m.at<cv::Vec4b>(y, x);  // B, G, R, A
          const int a = p[3];
          for (int c = 0; c < 3; ++c) {
            const int v = p[2 - c];
            rgb.at<cv::Vec3b>(y, x)[c] = uint8_t((v * a + 255 * (255 - a) + 127) / 255);
          }
        }
      break;
    }
    default: throw IoError(path.string() + ": unsupported channel count " + std::to_string(m.channels()));
  }
  width = rgb.cols;
  height = rgb.rows;
  if (!rgb.isContinuous()) rgb = rgb.clone();
  return std::vector<uint8_t>(rgb.data, rgb.data + size_t(width) * height * 3);
}

namespace {
// Python's round(): ties to even (std::nearbyint in the default rounding mode).
int py_round(double v) { return int(std::nearbyint(v)); }
}  // namespace

ImageBatch load_and_preprocess_images(const std::vector<std::filesystem::path>& paths, PreprocessMode mode,
                                      int target) {
  if (paths.empty()) throw Error("no images to preprocess");
  struct One {
    std::vector<float> chw;
    int h, w;
    ImageTransform t;
  };
  std::vector<One> all;
  for (const auto& p : paths) {
    int w = 0, h = 0;
    auto rgb = decode_rgb8(p, w, h);
    int nw, nh;
    if (mode == PreprocessMode::Pad) {
      if (w >= h) {
        nw = target;
        nh = py_round(h * (double(nw) / w) / 14) * 14;
      } else {
        nh = target;
        nw = py_round(w * (double(nh) / h) / 14) * 14;
      }
    } else {
      nw = target;
      nh = py_round(h * (double(nw) / w) / 14) * 14;
    }
    if (nw < 14 || nh < 14) throw IoError(p.string() + ": image of " + std::to_string(w) + "x" + std::to_string(h) + " is too thin to preprocess");
    auto resized = pil_resize_bicubic(rgb, w, h, nw, nh);
    One o;
    o.t = {w, h, nw, nh, double(nw) / w, double(nh) / h, 0, 0};
    int y0 = 0, oh = nh, ow = nw, pad_top = 0, pad_left = 0;
    if (mode == PreprocessMode::Crop && nh > target) {
      y0 = (nh - target) / 2;
      oh = target;
      o.t.offset_y = -y0;
    }
    if (mode == PreprocessMode::Pad) {
      pad_top = (target - nh) / 2;
      pad_left = (target - nw) / 2;
      oh = ow = target;
      o.t.offset_x = pad_left;
      o.t.offset_y = pad_top;
    }
    o.h = oh;
    o.w = ow;
    o.chw.assign(size_t(3) * oh * ow, 1.0f);  // padding value 1.0 (white)
    for (int y = 0; y < std::min(nh - y0, oh); ++y)
      for (int x = 0; x < nw; ++x)
        for (int c = 0; c < 3; ++c)
          o.chw[(size_t(c) * oh + y + pad_top) * ow + x + pad_left] = resized[(size_t(y + y0) * nw + x) * 3 + c] / 255.0f;
    all.push_back(std::move(o));
  }
  ImageBatch b;
  b.S = int(all.size());
  for (auto& o : all) {
    b.H = std::max(b.H, o.h);
    b.W = std::max(b.W, o.w);
  }
  b.images.assign(size_t(b.S) * 3 * b.H * b.W, 1.0f);
  for (int s = 0; s < b.S; ++s) {
    // Mixed sizes: pad to the largest (top/left get the floor half), white.
    const One& o = all[s];
    const int pt = (b.H - o.h) / 2, pl = (b.W - o.w) / 2;
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < o.h; ++y)
        std::copy_n(&o.chw[(size_t(c) * o.h + y) * o.w], o.w, &b.images[((size_t(s) * 3 + c) * b.H + y + pt) * b.W + pl]);
    ImageTransform t = o.t;
    t.offset_x += pl;
    t.offset_y += pt;
    b.transforms.push_back(t);
  }
  return b;
}

}  // namespace vge::io
