#pragma once
// Shared by the reconstruct tests: the tiny fixture model (random weights, runs on
// small inputs in well under a second), images made on the spot, and the built
// program for the end-to-end runs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/test_safetensors_util.h"
#include "pipeline/reconstruct.h"
#include "support/gpu_fixture.h"
#include "support/test_data.h"

namespace vge::test {

inline const std::filesystem::path kTinyDir = vge::test::data_dir() / "golden" / "tiny-a";
inline const std::filesystem::path kFrames = vge::test::data_dir() / "frames" / "tum_fr3_office_160";
inline const std::filesystem::path kDemoData = VGE_DEMO_DATA;

// reconstruct options for the tiny model on small inputs (56 px wide: 4 x 3 patches).
inline pipeline::ReconstructOptions tiny_options(const std::filesystem::path& input, const std::filesystem::path& out,
                                                 int64_t frames = 3) {
  pipeline::ReconstructOptions o;
  o.input = input;
  o.out = out;
  o.weights = kTinyDir / "weights.safetensors";
  o.weights_source = "--weights";
  o.config = kTinyDir / "config.json";
  o.frames.frames = frames;
  o.target_size = 56;
  return o;
}

// A smooth test image (gradients and a square) of any size, type and channel count.
inline cv::Mat test_image(int w, int h, int type, uint32_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t((x * 255) / w), uint8_t((y * 255) / h), uint8_t((seed * 53 + x + y) % 256));
  m(cv::Rect(w / 4 + int(seed % 7), h / 4, w / 3, h / 3)).setTo(cv::Scalar(20, 200, 240));
  cv::Mat out;
  const int depth = CV_MAT_DEPTH(type), cn = CV_MAT_CN(type);
  if (cn == 1) cv::extractChannel(m, out, 1);
  else if (cn == 4) {
    std::vector<cv::Mat> ch;
    cv::split(m, ch);
    ch.push_back(cv::Mat(h, w, CV_8UC1, cv::Scalar(180)));
    cv::merge(ch, out);
  } else out = m;
  if (depth == CV_16U) out.convertTo(out, CV_16U, 257.0);
  return out;
}

inline void write_image(const std::filesystem::path& p, const cv::Mat& m) {
  ASSERT_TRUE(cv::imwrite(p.string(), m)) << p;
}

struct CliRun {
  int rc = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs `<prefix> vggt-edge <args>` through bash (prefix: environment or ulimit), the
// test's environment (VGGT_EDGE_VALIDATE included) inherited.
inline CliRun run_cli(const ScratchDir& dir, const std::string& args, const std::string& prefix = "") {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = prefix + " '" + VGE_CLI + "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const std::string bash = "bash -c \"" + cmd + "\"";
  const int rc = std::system(bash.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err)};
}

// A run_cli prefix giving the program its own cache folder under `dir` (the compiled-kernels
// log, the weights locator's cache): a first run on this "machine".
inline std::string own_cache_env(const ScratchDir& dir) { return "XDG_CACHE_HOME='" + (dir / "cache").string() + "'"; }

// The tiny-a model (weights and config) for a command's options.
inline std::string tiny_model_args() {
  return "--weights '" + (kTinyDir / "weights.safetensors").string() + "' --config '" + (kTinyDir / "config.json").string() +
         "'";
}

inline std::string tiny_args() { return tiny_model_args() + " --target-size 56"; }

}  // namespace vge::test
