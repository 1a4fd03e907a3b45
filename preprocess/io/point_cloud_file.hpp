#pragma once
// valvesim::preprocess — labelled point-cloud files.
//
// A labelled cloud is points (one column each, in the patient's unit) with an integer
// structure label per point. Formats, chosen by extension:
//  - .ply: PLY (ascii or binary little endian) with vertex properties x, y, z and an
//    integer property `label` (char, uchar, short, ushort, int or uint); written as ascii
//    with 10 significant digits. Read and written through CGAL's Point_set_3 PLY I/O.
//  - .csv: an optional header naming the columns (x, y, z, label; any order, other columns
//    ignored), then one point per line, values separated by commas or spaces; without a
//    header the columns are x, y, z and optionally the label. Blank lines and lines
//    starting with # are skipped. valvesim writes `x,y,z,label`.
//  - .xyz, .txt: read as .csv (whitespace-separated x y z [label], or with a header).
//  - .vtp, .vtu (any VTK XML dataset) and legacy .vtk: the dataset's points (cells are
//    ignored) and an integer-valued point array `label` if there is one (read only).
//  - .stl (ascii or binary): the surface's vertices, duplicates merged, no labels (read
//    only; one structure per file).
// Files are written atomically (a temporary name, then rename). No CGAL header here.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace valvesim::preprocess {

struct LabelledPointCloud {
  Eigen::Matrix3Xd points;
  std::vector<int> labels;  ///< empty when the file has no label column/property

  std::size_t size() const { return static_cast<std::size_t>(points.cols()); }
};

/// Writes `cloud` (labels required) to `path` by its extension (.ply or .csv); `comment`
/// lines go into the PLY header (ignored for CSV). Throws Error naming the file when the
/// extension is unknown, the labels do not match the points or the file cannot be written.
void write_point_cloud(const std::filesystem::path& path, const LabelledPointCloud& cloud,
                       const std::string& comment = {});

/// Reads a cloud in any of the formats above. Throws Error naming the file (and for CSV the
/// line) when it is missing, empty, truncated, holds non-finite coordinates, non-integer
/// labels or a malformed line, or has an unknown extension.
LabelledPointCloud read_point_cloud(const std::filesystem::path& path);

}  // namespace valvesim::preprocess
