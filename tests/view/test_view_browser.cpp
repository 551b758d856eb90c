// The page in a real browser: Debian's Chromium, headless, WebGL on its software renderer
// (SwiftShader). Each page must load without a console message or an uncaught error, report
// the number of points it draws (= the PLY's) and draw a canvas that is not just background.
// Skipped (GTEST_SKIP, which ctest reports as skipped) only where no chromium is installed;
// tools/dev setup installs it, so CI runs this.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>

#include "cli/reconstruct_test_util.h"
#include "io/ply.h"
#include "view_test_util.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

std::optional<fs::path> find_chromium() {
  if (const char* env = std::getenv("VGGT_EDGE_CHROMIUM"); env && *env) return fs::path(env);
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');)
    for (const char* name : {"chromium", "chromium-browser"})
      if (!d.empty() && access((fs::path(d) / name).c_str(), X_OK) == 0) return fs::path(d) / name;
  return std::nullopt;
}

struct BrowserRun {
  int rc = -1;
  std::string dom, log;
  cv::Mat screenshot;
};

// One headless load: the DOM after the scripts ran (--dump-dom) and a screenshot, in one run.
// --no-sandbox: CI runs as root, where Chromium's sandbox cannot start; the page is our own file.
// The virtual-time budget lets the page's timers and texture decodes finish before the capture.
BrowserRun load_page(const fs::path& chromium, const fs::path& page, const ScratchDir& tmp) {
  const fs::path shot = tmp / "screenshot.png", dom = tmp / "dom.html", log = tmp / "chromium.log";
  const std::string cmd = "timeout 120 '" + chromium.string() + "' --headless --no-sandbox --no-first-run" +
                          " --user-data-dir='" + (tmp / "profile").string() + "'" +
                          " --use-angle=swiftshader --enable-unsafe-swiftshader --enable-logging=stderr --v=0" +
                          " --window-size=1000,700 --virtual-time-budget=5000 --screenshot='" + shot.string() +
                          "' --dump-dom 'file://" + fs::absolute(page).string() + "' > '" + dom.string() + "' 2> '" +
                          log.string() + "'";
  const int status = std::system(cmd.c_str());
  BrowserRun r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.dom = read_text(dom);
  r.log = read_text(log);
  r.screenshot = cv::imread(shot.string(), cv::IMREAD_COLOR);
  return r;
}

// The page's console messages as Chromium logs them ("...:CONSOLE:12] "message", source: ...").
std::vector<std::string> console_lines(const std::string& log) {
  std::vector<std::string> out;
  std::stringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.find(":CONSOLE") != std::string::npos) out.push_back(line);
  return out;
}

// Share of the screenshot's pixels, right of the panel, that differ from the page background.
double drawn_fraction(const cv::Mat& shot) {
  const cv::Vec3b background(0x21, 0x1d, 0x1b);  // #1b1d21 in BGR
  const cv::Mat view = shot(cv::Rect(300, 0, shot.cols - 300, shot.rows));
  size_t differ = 0;
  for (int y = 0; y < view.rows; ++y)
    for (int x = 0; x < view.cols; ++x) {
      const cv::Vec3b p = view.at<cv::Vec3b>(y, x);
      differ += std::abs(p[0] - background[0]) + std::abs(p[1] - background[1]) + std::abs(p[2] - background[2]) > 30;
    }
  return double(differ) / double(view.total());
}

void expect_page_works(const fs::path& dir, const ScratchDir& tmp, double min_drawn_fraction) {
  const auto chromium = find_chromium();
  if (!chromium) GTEST_SKIP() << "no chromium on PATH (tools/dev setup installs Debian's)";
  const auto r = load_page(*chromium, dir / "view.html", tmp);
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_EQ(attribute_of(r.dom, "id=\"point-count\"", "data-state"), "ready") << r.log;
  EXPECT_EQ(attribute_of(r.dom, "<html", "data-errors"), "") << "errors recorded by the page";
  for (const auto& line : console_lines(r.log)) ADD_FAILURE() << "console message: " << line;
  const std::string drawn = attribute_of(r.dom, "id=\"point-count\"", "data-drawn");
  EXPECT_EQ(drawn, std::to_string(io::read_ply(dir / "points.ply").size())) << "points drawn vs points.ply";
  ASSERT_FALSE(r.screenshot.empty()) << "no screenshot\n" << r.log;
  const double f = drawn_fraction(r.screenshot);
  std::printf("[ view     ] %s: %s points drawn, %.1f %% of the view not background\n", dir.filename().c_str(),
              drawn.c_str(), 100 * f);
  EXPECT_GE(f, min_drawn_fraction) << "the canvas is (nearly) empty";
}

TEST(ViewBrowser, SyntheticSceneDrawsCloudCamerasAndGroundTruth) {
  ScratchDir tmp;
  write_synthetic_reconstruction(tmp / "recon");
  ASSERT_EQ(run_cli(tmp, "view '" + (tmp / "recon").string() + "' -q").rc, 0);
  expect_page_works(tmp / "recon", tmp, 0.05);
  if (const char* keep = std::getenv("VGGT_EDGE_VIEW_SCREENSHOT"); keep && *keep)  // for a look by eye
    fs::copy_file(tmp / "screenshot.png", keep, fs::copy_options::overwrite_existing);
}

// The real thing: `reconstruct --view` on the shipped TUM sample with the tiny fixture model.
TEST(ViewBrowser, ReconstructViewPageLoads) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "reconstruct '" + kDemoData.string() + "' " + tiny_args() +
                                  " --frames 4 --select uniform --view -q --out '" + (tmp / "out").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  expect_page_works(tmp / "out", tmp, 0.002);
}

}  // namespace
}  // namespace vge::test
