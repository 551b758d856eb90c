#include "view/view_page.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/output_rule.h"
#include "view/base64.h"
#include "view/page_points.h"
#include "view/thumbnails.h"
#include "view/view_assets.h"  // generated: the embedded template, viewer and three.js
#include "vggt_edge/version.h"

namespace vge::view {

namespace fs = std::filesystem;

namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// JSON inside <script>: a "<" (only ever inside a string) written as \u003c cannot end the element.
std::string script_safe_json(const nlohmann::json& j) {
  const std::string text = j.dump();
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json camera_json(const ViewCamera& c, const std::optional<std::string>& thumbnail) {
  const Eigen::Matrix3d R = c.pose.rotation();
  nlohmann::json rotation = nlohmann::json::array();  // camera-to-world, row-major
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) rotation.push_back(R(r, k));
  return {{"name", c.name}, {"width", c.width}, {"height", c.height},
          {"fx", c.intrinsics.fx}, {"fy", c.intrinsics.fy}, {"cx", c.intrinsics.cx}, {"cy", c.intrinsics.cy},
          {"rotation", rotation}, {"centre", vec(c.pose.centre())},
          {"stamp", c.stamp ? nlohmann::json(*c.stamp) : nlohmann::json()},
          {"thumbnail", thumbnail ? nlohmann::json(*thumbnail) : nlohmann::json()}};
}

// Where the page looks and how big a frustum is: from the middle 96 % of the points on each
// axis, so that a few far outliers (VGGT has some) neither move the view nor shrink the scene.
nlohmann::json view_json(const PagePoints& p, const ViewScene& scene) {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero(), mid = Eigen::Vector3d::Zero();
  const size_t n = p.size();
  if (n > 0) {
    std::vector<double> axis(n);
    for (int a = 0; a < 3; ++a) {
      for (size_t i = 0; i < n; ++i) axis[i] = p.centre[a] + p.xyz[3 * i + a] / 32767.0 * p.half_extent[a];
      auto at = [&](double q) {
        auto it = axis.begin() + ptrdiff_t(q * double(n - 1));
        std::nth_element(axis.begin(), it, axis.end());
        return *it;
      };
      lo[a] = at(0.02);
      hi[a] = at(0.98);
      mid[a] = at(0.5);
    }
  } else if (!scene.cameras.empty()) {
    lo = hi = mid = scene.cameras.front().pose.centre();
    for (const auto& c : scene.cameras) {
      lo = lo.cwiseMin(c.pose.centre());
      hi = hi.cwiseMax(c.pose.centre());
    }
    mid = (lo + hi) / 2;
  }
  double diagonal = (hi - lo).norm();
  if (!(diagonal > 0)) diagonal = 1;
  return {{"target", vec(mid)}, {"diagonal", diagonal}};
}

// The three.js build imports its core as "./three.core.min.js"; inside a data: URL that relative
// name cannot be resolved, so it is renamed to a bare name that the import map resolves.
std::string three_module_for_import_map() {
  std::string text(assets::three_module());
  const std::string relative = "\"./three.core.min.js\"", bare = "\"three/core\"";
  size_t n = 0;
  for (size_t at = text.find(relative); at != std::string::npos; at = text.find(relative, at + bare.size()), ++n)
    text.replace(at, relative.size(), bare);
  if (n == 0) throw Error("internal error: the embedded three.module.min.js no longer imports ./three.core.min.js");
  return text;
}

std::string import_map() {
  auto data_url = [](std::string_view js) { return "data:text/javascript;base64," + base64(js); };
  const nlohmann::json map{{"imports",
                            {{"three/core", data_url(assets::three_core())},
                             {"three", data_url(three_module_for_import_map())},
                             {"three/addons/controls/OrbitControls.js", data_url(assets::orbit_controls())}}}};
  return script_safe_json(map);
}

// Fills each {{NAME}} of the template in one pass (inserted text is not scanned again).
// A name without a value, or a value the template does not use, is an internal error.
std::string fill_template(std::string_view tpl, const std::map<std::string, std::string>& values) {
  std::string out;
  std::map<std::string, int> used;
  size_t pos = 0;
  for (size_t open; (open = tpl.find("{{", pos)) != std::string_view::npos;) {
    const size_t close = tpl.find("}}", open);
    if (close == std::string_view::npos) throw Error("internal error: view.html: unclosed {{");
    const std::string name(tpl.substr(open + 2, close - open - 2));
    const auto it = values.find(name);
    if (it == values.end()) throw Error("internal error: view.html: no value for {{" + name + "}}");
    out.append(tpl.substr(pos, open - pos));
    out += it->second;
    ++used[name];
    pos = close + 2;
  }
  out.append(tpl.substr(pos));
  for (const auto& [name, value] : values)
    if (!used.count(name)) throw Error("internal error: view.html has no {{" + name + "}}");
  return out;
}

bool contains_script_end(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return lower.find("</script") != std::string::npos;
}

}  // namespace

std::string build_view_page(const ViewScene& scene, const ViewOptions& options, ViewSummary* summary) {
  const PagePoints p = pack_points(scene.cloud, options.max_points);
  nlohmann::json points{{"count", p.size()},
                        {"in_file", p.in_file},
                        {"non_finite", p.non_finite},
                        {"max_points", options.max_points},
                        {"centre", vec(p.centre)},
                        {"half_extent", vec(p.half_extent)},
                        {"xyz_int16", base64(p.xyz.data(), p.xyz.size() * sizeof(int16_t))},
                        {"rgb_uint8", p.rgb.empty() ? nlohmann::json() : nlohmann::json(base64(p.rgb.data(), p.rgb.size()))},
                        {"confidence_at_permille",
                         p.confidence_at_permille.empty() ? nlohmann::json() : nlohmann::json(p.confidence_at_permille)}};
  nlohmann::json cameras = nlohmann::json::array(), ground_truth = nlohmann::json::array(), trajectory = nlohmann::json::array();
  for (const auto& c : scene.cameras)
    cameras.push_back(camera_json(c, c.image.empty() ? std::nullopt : jpeg_thumbnail_data_uri(c.image, options.thumbnail_width)));
  for (const auto& c : scene.ground_truth) ground_truth.push_back(camera_json(c, std::nullopt));
  for (const auto& x : scene.trajectory) trajectory.push_back(vec(x));
  const nlohmann::json view = view_json(p, scene);
  const nlohmann::json data{{"points", points},
                            {"cameras", cameras},
                            {"ground_truth", ground_truth},
                            {"ate_rmse", scene.ate_rmse ? nlohmann::json(*scene.ate_rmse) : nlohmann::json()},
                            {"trajectory", trajectory},
                            {"view", view},
                            // A frustum 6 % of the scene deep: visible, not in the way.
                            {"frustum_depth", 0.06 * view["diagonal"].get<double>()},
                            {"files", scene.files}};
  if (contains_script_end(assets::viewer_js())) throw Error("internal error: viewer.js contains </script");
  // The folder's own name, also for "out/" or "." (whose filename() is empty or ".").
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(fs::absolute(scene.dir), ec);
  const std::string title =
      "vggt-edge view: " + (options.title.empty() ? (ec ? scene.dir : resolved).filename().string() : options.title);
  const std::string page = fill_template(assets::page_template(),
                                         {{"GENERATOR", "vggt-edge " VGGT_EDGE_VERSION_STRING},
                                          {"TITLE", html_escape(title)},
                                          {"IMPORTMAP", import_map()},
                                          {"SCENE_JSON", script_safe_json(data)},
                                          {"POINTS_IN_FILE", std::to_string(p.in_file)},
                                          {"POINTS_IN_PAGE", std::to_string(p.size())},
                                          {"VIEWER_JS", std::string(assets::viewer_js())}});
  if (summary) {
    summary->points_in_file = p.in_file;
    summary->points_in_page = p.size();
    summary->cameras = scene.cameras.size();
    summary->ground_truth_cameras = scene.ground_truth.size();
    summary->bytes = page.size();
  }
  return page;
}

ViewSummary write_view_page(const fs::path& dir, const ViewOptions& options, const io::WarningSink& warn) {
  const fs::path page = dir / "view.html";
  io::check_output(page, options.overwrite);  // a refused page fails before the work
  const ViewScene scene = load_view_scene(dir, warn);
  ViewSummary summary;
  const std::string html = build_view_page(scene, options, &summary);
  io::write_file_atomic(page, html, options.overwrite);
  summary.page = page;
  return summary;
}

}  // namespace vge::view
