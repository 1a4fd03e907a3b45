#pragma once
// valvesim::io::UnstructuredGrid — plain data for a VTK unstructured grid (.vtu).
//
// Cells use VTK's flat layout: `connectivity` lists the point indexes of all cells
// one after another; `offsets[c]` is the END of cell c in `connectivity` (so cell c
// uses connectivity[offsets[c-1] .. offsets[c]), with offsets[-1] = 0), exactly as
// in the "offsets" array of a .vtu file. `cell_types` holds VTK cell type ids:
// 1 vertex, 3 line, 5 triangle, 9 quad, 10 tetra, 12 hexahedron (VTK node order).
//
// Data arrays are stored tuple by tuple: values[i * components + k] is component k
// of point (or cell) i. A vector field on points has components = 3.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace valvesim::io {

struct DataArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  ///< size = count * components, tuple-major

  std::size_t tuples() const {
    return components > 0 ? values.size() / static_cast<std::size_t>(components) : 0;
  }
};

namespace vtk_cell {
inline constexpr std::uint8_t kVertex = 1;
inline constexpr std::uint8_t kLine = 3;
inline constexpr std::uint8_t kTriangle = 5;
inline constexpr std::uint8_t kQuad = 9;
inline constexpr std::uint8_t kTetra = 10;
inline constexpr std::uint8_t kHexahedron = 12;
}  // namespace vtk_cell

struct UnstructuredGrid {
  Eigen::Matrix3Xd points;                 ///< one column per point
  std::vector<std::int64_t> connectivity;  ///< point indexes of all cells, concatenated
  std::vector<std::int64_t> offsets;       ///< end offset of each cell in connectivity
  std::vector<std::uint8_t> cell_types;    ///< VTK cell type id per cell
  std::vector<DataArray> point_data;
  std::vector<DataArray> cell_data;
  double time = std::numeric_limits<double>::quiet_NaN();  ///< written as TimeValue if finite

  std::size_t num_points() const { return static_cast<std::size_t>(points.cols()); }
  std::size_t num_cells() const { return cell_types.size(); }

  /// Appends one cell of the given VTK type made of the given point indexes.
  void add_cell(std::uint8_t vtk_type, const std::vector<std::int64_t>& point_ids) {
    connectivity.insert(connectivity.end(), point_ids.begin(), point_ids.end());
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    cell_types.push_back(vtk_type);
  }

  /// Adds a point array; values.size() must be num_points() * components.
  /// @throws std::invalid_argument on a size mismatch, components < 1, an empty or
  ///         duplicate name (programming errors).
  void add_point_data(std::string name, int components, std::vector<double> values) {
    add_array(point_data, num_points(), "point", std::move(name), components, std::move(values));
  }

  /// Adds a cell array; values.size() must be num_cells() * components.
  /// @throws std::invalid_argument as add_point_data.
  void add_cell_data(std::string name, int components, std::vector<double> values) {
    add_array(cell_data, num_cells(), "cell", std::move(name), components, std::move(values));
  }

  /// The point (or cell) array with this name, or nullptr.
  const DataArray* find_point_data(const std::string& name) const { return find(point_data, name); }
  const DataArray* find_cell_data(const std::string& name) const { return find(cell_data, name); }

 private:
  static const DataArray* find(const std::vector<DataArray>& arrays, const std::string& name) {
    for (const DataArray& a : arrays) {
      if (a.name == name) return &a;
    }
    return nullptr;
  }

  static void add_array(std::vector<DataArray>& arrays, std::size_t count, const char* kind,
                        std::string name, int components, std::vector<double> values) {
    if (name.empty()) throw std::invalid_argument(std::string(kind) + " data array needs a name");
    if (components < 1) {
      throw std::invalid_argument(std::string(kind) + " data '" + name +
                                  "': components must be >= 1, got " + std::to_string(components));
    }
    if (find(arrays, name) != nullptr) {
      throw std::invalid_argument(std::string(kind) + " data '" + name + "' already exists");
    }
    const std::size_t expected = count * static_cast<std::size_t>(components);
    if (values.size() != expected) {
      throw std::invalid_argument(
          std::string(kind) + " data '" + name + "' has " + std::to_string(values.size()) +
          " values, expected " + std::to_string(count) + " " + kind + "s x " +
          std::to_string(components) + " components = " + std::to_string(expected));
    }
    arrays.push_back(DataArray{std::move(name), components, std::move(values)});
  }
};

}  // namespace valvesim::io
