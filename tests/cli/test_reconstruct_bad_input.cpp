// Bad input end to end: every case is one clear error naming the file and the problem
// (or, where the input is usable, a warning and a result), and no failed run leaves
// an output folder behind that looks complete.
#include <zlib.h>

#include <nlohmann/json.hpp>

#include "cli/reconstruct_test_util.h"
#include "model/checkpoint_validate.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

// Nothing but `keep` in the scratch folder: no DIR, no DIR.partial-*, no DIR.old-*.
void expect_no_output(const ScratchDir& tmp, std::initializer_list<std::string> keep = {"in"}) {
  for (const auto& e : fs::directory_iterator(tmp / "")) {
    const std::string name = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) != keep.end() || name == "stdout.txt" || name == "stderr.txt") continue;
    ADD_FAILURE() << "left behind: " << e.path();
  }
}

void reconstruct_expecting(const pipeline::ReconstructOptions& o, std::initializer_list<std::string_view> parts) {
  expect_error<Error>([&] { pipeline::reconstruct(o, {}, &context()); }, parts);
}

void folder_of_frames(const fs::path& dir, int n) {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i) write_image(dir / ("f" + std::to_string(i) + ".png"), test_image(160, 120, CV_8UC3, uint32_t(i)));
}

// A valid small PNG whose header then claims width x height (the IHDR CRC fixed up), so
// the decoder refuses it from the header alone, as it would a real gigapixel image.
std::string png_claiming(uint32_t width, uint32_t height) {
  std::vector<uint8_t> buf;
  cv::imencode(".png", test_image(16, 16, CV_8UC3, 9), buf);
  std::string png(buf.begin(), buf.end());
  auto put32 = [&](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) png[at + size_t(i)] = char((v >> (24 - 8 * i)) & 0xff);
  };
  put32(16, width);  // signature (8) + length (4) + "IHDR" (4)
  put32(20, height);
  put32(29, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(png.data() + 12), 17)));
  return png;
}

TEST(ReconstructBadInput, MissingInput) {
  ScratchDir tmp;
  reconstruct_expecting(tiny_options(tmp / "no-such-folder", tmp / "out"), {"no-such-folder", "no such file or folder"});
  expect_no_output(tmp, {});
}

TEST(ReconstructBadInput, EmptyFolder) {
  ScratchDir tmp;
  fs::create_directories(tmp / "in");
  reconstruct_expecting(tiny_options(tmp / "in", tmp / "out"), {"in", "no image files"});
  expect_no_output(tmp);
}

TEST(ReconstructBadInput, NonImageFiles) {
  ScratchDir tmp;
  fs::create_directories(tmp / "in");
  write_bytes(tmp / "in" / "notes.md", "# not a frame");
  write_bytes(tmp / "in" / "data.bin", std::string(64, '\1'));
  reconstruct_expecting(tiny_options(tmp / "in", tmp / "out"), {"no image files"});
  reconstruct_expecting(tiny_options(tmp / "in" / "data.bin", tmp / "out"), {"data.bin", "not an image folder"});
  expect_no_output(tmp);
}

TEST(ReconstructBadInput, CorruptImagesAreSkippedWithAWarningNamingThem) {
  ScratchDir tmp;
  folder_of_frames(tmp / "in", 3);
  write_bytes(tmp / "in" / "broken.jpg", "\xff\xd8\xff\xe0 this is not really a jpeg");
  std::vector<std::string> warnings;
  pipeline::ReconstructCallbacks cb;
  cb.warn = [&](const std::string& w) { warnings.push_back(w); };
  const auto r = pipeline::reconstruct(tiny_options(tmp / "in", tmp / "out", 3), cb, &context());
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("broken.jpg"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("skipped"), std::string::npos) << warnings[0];
  EXPECT_EQ(r.report["selection"]["skipped_frames"], 1);
  EXPECT_EQ(r.report["warnings"][0], warnings[0]);
}

TEST(ReconstructBadInput, OnlyCorruptImagesIsAnError) {
  ScratchDir tmp;
  fs::create_directories(tmp / "in");
  write_bytes(tmp / "in" / "a.png", "\x89PNG\r\n\x1a\n truncated");
  write_bytes(tmp / "in" / "b.jpg", "");
  reconstruct_expecting(tiny_options(tmp / "in", tmp / "out"), {"none of the 2 frames could be read"});
  expect_no_output(tmp);
}

TEST(ReconstructBadInput, StrictMakesACorruptImageAnError) {
  ScratchDir tmp;
  folder_of_frames(tmp / "in", 2);
  write_bytes(tmp / "in" / "broken.png", "not a png");
  auto o = tiny_options(tmp / "in", tmp / "out", 2);
  o.frames.strict = true;
  reconstruct_expecting(o, {"broken.png", "cannot be read or decoded", "--strict"});
  expect_no_output(tmp);
}

TEST(ReconstructBadInput, ImageBeyondTheDecoderPixelLimitIsNamed) {
  ScratchDir tmp;
  fs::create_directories(tmp / "in");
  write_bytes(tmp / "in" / "gigapixel.png", png_claiming(70000, 70000));  // 4.9 Gpx > OpenCV's 2^30 limit
  reconstruct_expecting(tiny_options(tmp / "in", tmp / "out"), {"none of the 1 frames could be read"});
  // Next to readable frames it is skipped, by name.
  folder_of_frames(tmp / "in", 2);
  std::vector<std::string> warnings;
  pipeline::ReconstructCallbacks cb;
  cb.warn = [&](const std::string& w) { warnings.push_back(w); };
  pipeline::reconstruct(tiny_options(tmp / "in", tmp / "out", 2), cb, &context());
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("gigapixel.png"), std::string::npos) << warnings[0];
}

TEST(ReconstructBadInput, ExistingOutputIsRefusedUnlessOverwrite) {
  ScratchDir tmp;
  auto o = tiny_options(kFrames, tmp / "out", 2);
  pipeline::reconstruct(o, {}, &context());
  const auto before = fs::last_write_time(tmp / "out" / "report.json");
  reconstruct_expecting(o, {"out", "already exists", "--overwrite"});
  EXPECT_EQ(fs::last_write_time(tmp / "out" / "report.json"), before);
  o.overwrite = true;
  o.frames.frames = 3;
  const auto r = pipeline::reconstruct(o, {}, &context());
  EXPECT_EQ(r.report["selection"]["k"], 3);
  expect_no_output(tmp, {"out"});
}

TEST(ReconstructBadInput, OverwriteRefusesAFolderThatIsNotAnOutput) {
  ScratchDir tmp;
  fs::create_directories(tmp / "docs");
  write_bytes(tmp / "docs" / "keep.txt", "mine");
  auto o = tiny_options(kFrames, tmp / "docs", 2);
  o.overwrite = true;
  reconstruct_expecting(o, {"refusing to replace", "docs"});
  EXPECT_TRUE(fs::exists(tmp / "docs" / "keep.txt"));
}

TEST(ReconstructBadInput, UnwritableOutputFailsBeforeReadingFrames) {
  ScratchDir tmp;
  write_bytes(tmp / "a-file", "x");
  reconstruct_expecting(tiny_options(kFrames, tmp / "a-file" / "out"), {"a-file/out", "cannot create"});
  expect_no_output(tmp, {"a-file"});
}

TEST(ReconstructBadInput, CheckpointThatDoesNotFitTheConfigListsTheTensors) {
  ScratchDir tmp;
  auto o = tiny_options(kFrames, tmp / "out");
  o.config.clear();  // VGGT-1B shapes for the tiny checkpoint
  expect_error<model::CheckpointError>([&] { pipeline::reconstruct(o, {}, &context()); },
                                       {"weights.safetensors", "mis-shaped", "expected ["});
  expect_no_output(tmp, {});
}

TEST(ReconstructBadInput, OptionsThatCannotWork) {
  ScratchDir tmp;
  auto o = tiny_options(kFrames, tmp / "out");
  o.target_size = 50;
  reconstruct_expecting(o, {"--target-size 50", "multiple of 14"});
  o = tiny_options(kFrames, tmp / "out");
  o.heads = model::parse_heads("camera,depth,point,track");
  o.track_points = 0;
  reconstruct_expecting(o, {"--track-points 0", "at least 1"});
  o = tiny_options(kFrames, tmp / "out");
  o.heads = model::parse_heads("depth,point");
  reconstruct_expecting(o, {"camera head"});
  o = tiny_options(kFrames, tmp / "out");
  o.frames.strategy = "best";
  reconstruct_expecting(o, {"--select best", "kcenter"});
  expect_no_output(tmp, {});
}

}  // namespace
}  // namespace vge::test
