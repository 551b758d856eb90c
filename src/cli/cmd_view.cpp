// `vggt-edge view DIR [--max-points N] [--thumbnail-width W] [--overwrite] [--json] [-q]`:
// DIR/view.html, a self-contained page showing a reconstruction folder (view/view_page.h does
// the work; this file is the command line and the one-line summary).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "view/view_page.h"

namespace vge::cli {

namespace {

struct ViewArgs {
  std::string dir;
  int64_t max_points = int64_t(view::kDefaultMaxPoints);
  int thumbnail_width = 160;
  bool overwrite = false, json = false, quiet = false;
};

constexpr const char* kFooter = R"(
DIR: a `vggt-edge reconstruct` output folder. points.ply is required; colmap/ (cameras),
trajectory.tum, selection.json (frame images for the thumbnails; a video's frames are in
DIR/images/) and eval.json + groundtruth.tum (ground-truth cameras, Sim(3)-aligned) are drawn
when present.

The page needs no network and no file beside it (three.js is inlined): open it in any browser.
It costs 12 bytes per point (int16 positions, 8-bit colours, base64) plus ~1.1 MB for the viewer
and ~8 KB per frame thumbnail: the default --max-points keeps it under 30 MB. A cloud with more
points is downsampled to a random subset, the same on every run. The confidence slider hides the
least confident points of the page.)";

void run(const ViewArgs& a) {
  if (a.max_points < 1) throw UsageError("--max-points " + std::to_string(a.max_points) + ": must be at least 1");
  if (a.thumbnail_width < 16 || a.thumbnail_width > 1024)
    throw UsageError("--thumbnail-width " + std::to_string(a.thumbnail_width) + ": must be in [16, 1024] pixels");
  view::ViewOptions o;
  o.max_points = size_t(a.max_points);
  o.thumbnail_width = a.thumbnail_width;
  o.overwrite = a.overwrite;
  const auto warn = [](const std::string& m) { std::fprintf(stderr, "vggt-edge: warning: %s\n", m.c_str()); };
  const view::ViewSummary s = view::write_view_page(a.dir, o, warn);
  if (a.json) {
    std::cout << nlohmann::json{{"page", s.page.string()},
                                {"bytes", s.bytes},
                                {"points_in_file", s.points_in_file},
                                {"points_in_page", s.points_in_page},
                                {"cameras", s.cameras},
                                {"ground_truth_cameras", s.ground_truth_cameras}}
                     .dump(2)
              << "\n";
    return;
  }
  if (a.quiet) return;
  std::printf("wrote %s: %zu of %zu points, %zu cameras%s, %.1f MB\n", s.page.c_str(), s.points_in_page,
              s.points_in_file, s.cameras,
              s.ground_truth_cameras ? (" + " + std::to_string(s.ground_truth_cameras) + " ground truth").c_str() : "",
              double(s.bytes) / 1e6);
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  auto* cmd = app.add_subcommand("view", "A reconstruction folder as one self-contained 3D page: DIR/view.html");
  cmd->footer(kFooter);
  cmd->add_option("dir", a->dir, "reconstruct output folder DIR")->required();
  cmd->add_option("--max-points", a->max_points, "points in the page at most (a random subset beyond)")
      ->capture_default_str();
  cmd->add_option("--thumbnail-width", a->thumbnail_width, "frame thumbnails' width in pixels")->capture_default_str();
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing DIR/view.html");
  cmd->add_flag("--json", a->json, "print a machine-readable summary on stdout");
  cmd->add_flag("-q,--quiet", a->quiet, "no summary");
  cmd->callback([a] { run(*a); });
}

}  // namespace vge::cli
