#pragma once
// `vggt-edge view DIR`: DIR/view.html, one self-contained page (three.js and the viewer
// inlined, the points and thumbnails as base64) that shows a reconstruction folder
// (view_scene.h) in any browser, with no network and no file beside it.
//
// Size: 12 bytes of page per point (int16 positions and 8-bit colours, base64), ~1.1 MB for
// three.js and the viewer, ~8 KB per frame thumbnail; the default --max-points keeps a page
// of millions of points under 30 MB.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "io/frames.h"
#include "view/view_scene.h"

namespace vge::view {

constexpr size_t kDefaultMaxPoints = 2'000'000;

struct ViewOptions {
  size_t max_points = kDefaultMaxPoints;  // more in points.ply: a deterministic random subset
  int thumbnail_width = 160;              // pixels
  bool overwrite = false;                 // replace an existing DIR/view.html
  std::string title;                      // the page's name; empty: DIR's own name
};

struct ViewSummary {
  std::filesystem::path page;
  size_t points_in_file = 0, points_in_page = 0, cameras = 0, ground_truth_cameras = 0;
  uint64_t bytes = 0;
};

// The page's HTML. `summary` (optional) receives its figures (page is left empty).
std::string build_view_page(const ViewScene& scene, const ViewOptions& options, ViewSummary* summary = nullptr);

// Reads DIR (view_scene.h), writes DIR/view.html atomically under the output rule
// (io/output_rule.h: an existing page only with overwrite, an input never). Throws vge::Error.
ViewSummary write_view_page(const std::filesystem::path& dir, const ViewOptions& options, const io::WarningSink& warn);

}  // namespace vge::view
