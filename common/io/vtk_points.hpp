#pragma once
// valvesim::io — the points of any VTK dataset file, for point-cloud input: VTK XML
// (.vtp poly data, .vtu unstructured grid, or any other XML dataset with points) and legacy
// .vtk files. Cells are ignored; a point-data array named `label` (one component) comes
// with them, and every named point- and cell-data array (results such as a solid's fields). No VTK
// header here.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace valvesim::io {

struct VtkPointsFile {
  Eigen::Matrix3Xd points;
  std::vector<double> label;  ///< one per point; empty when the file has no `label` array
  /// Every named numeric array of the file: components x tuples (e.g. a solid result's
  /// `displacement` 3 x points, `von_mises` 1 x cells).
  std::map<std::string, Eigen::MatrixXd> point_data, cell_data;
};

/// Reads the points (and `label`) of a .vtp, .vtu, other VTK XML or legacy .vtk file.
/// @throws valvesim::Error naming the file when it is missing, not a VTK dataset with
///         points, damaged (VTK's message is included), or has a `label` array that is not
///         one component per point.
VtkPointsFile read_vtk_points(const std::filesystem::path& path);

}  // namespace valvesim::io
