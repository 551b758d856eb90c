#pragma once
// Frame sources for selection (and later for reconstruction): what the user points
// `vggt-edge select INPUT` at.
//   - an image folder: every image file in it (not recursive), natural sort
//     ("frame2.png" before "frame10.png"); a folder without images but with an
//     images/ subfolder (the VGGT examples' layout) uses that;
//   - an ETH3D-SLAM / TUM RGB-D folder: one holding rgb.txt (read_tum_list), or the
//     rgb.txt file itself (any .txt whose first entry is "timestamp path");
//   - a video file (OpenCV VideoCapture);
//   - a text list of image paths, one per line ('#' comments; relative to the list).
// `stride` keeps every stride-th frame of any source; for videos `fps` instead keeps at most
// fps frames per second of video time, and every video frame carries its time in seconds. Frames that cannot be read or
// decoded are skipped with a warning naming them, or are an error with `strict`.
// Frames come out as 8-bit 3-channel BGR of their own size (mixed sizes allowed).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "vggt_edge/error.h"

namespace vge::io {

using WarningSink = std::function<void(const std::string&)>;

struct FrameSourceOptions {
  int64_t stride = 1;
  bool strict = false;
  WarningSink warn;  // null: warnings are dropped
  double fps = 0;    // videos: > 0 keeps at most fps frames per second of video time (not with stride)
};

struct Frame {
  int64_t index = 0;  // position among the frames delivered: 0..N-1
  std::string name;   // the image path, or "<video>#<frame number>"
  cv::Mat image;      // CV_8UC3, BGR
  std::optional<double> seconds;  // videos: the frame's time in the container, seconds
};

class FrameSource {
 public:
  // Throws vge::Error naming the path when it does not exist, is empty (no frames to
  // list) or is of no known kind.
  static std::unique_ptr<FrameSource> open(const std::filesystem::path& input, FrameSourceOptions options);
  virtual ~FrameSource() = default;

  virtual const char* kind() const = 0;  // "image folder", "TUM/ETH3D list", "video", "path list"
  const std::filesystem::path& input() const { return input_; }

  // Decodes the frames in order and hands each to `visit`. Returns N (the frames
  // delivered); throws when none could be read.
  int64_t read_all(const std::function<void(Frame&)>& visit);
  // After read_all: decodes again only the frames with these indices (contact sheet).
  void read_selected(std::span<const int64_t> indices, const std::function<void(Frame&)>& visit);

  // After read_all: names of the delivered frames, and how many had each size (w, h).
  const std::vector<std::string>& names() const { return names_; }
  const std::map<std::pair<int, int>, int64_t>& resolutions() const { return resolutions_; }
  int64_t skipped() const { return skipped_; }

 protected:
  FrameSource(std::filesystem::path input, FrameSourceOptions options)
      : input_(std::move(input)), options_(std::move(options)) {}
  // Reports an unreadable frame: a warning, or an Error with strict.
  void unreadable(const std::string& name, const std::string& why);
  // Visits the frames kept by the stride in order, position = 0, 1, ... among them, up to
  // and including last_position (-1: all). For each position with wanted(position) it
  // decodes and calls emit(position, name, image); an empty image means unreadable.
  using Emit = std::function<void(int64_t position, const std::string& name, cv::Mat& image,
                                  std::optional<double> seconds)>;
  virtual void decode(const std::function<bool(int64_t position)>& wanted, int64_t last_position,
                      const Emit& emit) = 0;

  std::filesystem::path input_;
  FrameSourceOptions options_;

 private:
  std::vector<std::string> names_;
  std::vector<int64_t> positions_;  // position in the (strided) source of each delivered frame
  std::map<std::pair<int, int>, int64_t> resolutions_;
  int64_t skipped_ = 0;
};

// "a2" < "a10", case-insensitive on letters, ties broken by the plain string order.
bool natural_less(const std::string& a, const std::string& b);

// Image file extensions an image folder lists (lower case, with the dot).
bool is_image_extension(const std::filesystem::path& p);

}  // namespace vge::io
