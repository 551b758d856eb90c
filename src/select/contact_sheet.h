#pragma once
// The paper's Fig. 4: the chosen frames side by side, each labelled by its index,
// so a person can see at a glance what a strategy picked.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vge::select {

struct SheetTile {
  cv::Mat image;      // BGR, any size (letterboxed into the cell)
  std::string label;  // e.g. "#12"
};

// Cells of cell_width x (3/4 cell_width), `columns` per row (0: about square overall).
cv::Mat make_contact_sheet(const std::vector<SheetTile>& tiles, int cell_width = 240, int columns = 0);

// Encodes by the extension (.png, .jpg, ...) and writes atomically; throws vge::Error.
void write_contact_sheet(const std::filesystem::path& path, const cv::Mat& sheet, bool overwrite = false);

}  // namespace vge::select
