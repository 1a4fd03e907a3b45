#include "common/io/vtu_writer.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/vtk_error_capture.hpp"

namespace valvesim::io {
namespace {

const char* const kTimeArray = "TimeValue";
const char* const kGridFix =
    "fix the code or mesh that built the grid: point indexes are 0-based and below the number "
    "of points, offsets are cell END offsets in connectivity, and every array has one tuple "
    "per point (or cell)";

// Number of points of fixed-size VTK cell types; -1 for variable-size types
// (poly-vertex, poly-line, triangle strip, polygon, ...); 0 for unsupported ids.
int expected_cell_size(int type) {
  switch (type) {
    case VTK_VERTEX:
      return 1;
    case VTK_LINE:
      return 2;
    case VTK_TRIANGLE:
      return 3;
    case VTK_PIXEL:
    case VTK_QUAD:
    case VTK_TETRA:
      return 4;
    case VTK_VOXEL:
    case VTK_HEXAHEDRON:
      return 8;
    case VTK_WEDGE:
      return 6;
    case VTK_PYRAMID:
      return 5;
    case VTK_QUADRATIC_EDGE:
      return 3;
    case VTK_QUADRATIC_TRIANGLE:
      return 6;
    case VTK_QUADRATIC_QUAD:
      return 8;
    case VTK_QUADRATIC_TETRA:
      return 10;
    case VTK_QUADRATIC_HEXAHEDRON:
      return 20;
    case VTK_EMPTY_CELL:
    case VTK_POLYHEDRON:
      return 0;  // polyhedra need a face stream we do not write
    default:
      return (type > 0 && type < VTK_NUMBER_OF_CELL_TYPES) ? -1 : 0;
  }
}

[[noreturn]] void grid_error(const std::filesystem::path& path, const std::string& field,
                             const std::string& problem) {
  throw Error(problem, file_context(path, field), kGridFix);
}

void validate_arrays(const std::vector<DataArray>& arrays, std::size_t count, const char* kind,
                     const std::filesystem::path& path) {
  std::set<std::string> names;
  for (const DataArray& a : arrays) {
    const std::string field = std::string(kind) + "_data." + a.name;
    if (a.name.empty()) grid_error(path, field, std::string(kind) + " data array has no name");
    if (!names.insert(a.name).second) {
      grid_error(path, field, "two " + std::string(kind) + " data arrays have the same name");
    }
    if (a.components < 1) {
      grid_error(path, field, "array has " + std::to_string(a.components) + " components");
    }
    const std::size_t expected = count * static_cast<std::size_t>(a.components);
    if (a.values.size() != expected) {
      grid_error(path, field,
                 "array has " + std::to_string(a.values.size()) + " values, but " +
                     std::to_string(count) + " " + kind + "s x " + std::to_string(a.components) +
                     " components need " + std::to_string(expected));
    }
  }
}

vtkNew<vtkDoubleArray> to_vtk(const DataArray& a) {
  vtkNew<vtkDoubleArray> out;
  out->SetName(a.name.c_str());
  out->SetNumberOfComponents(a.components);
  out->SetNumberOfTuples(static_cast<vtkIdType>(a.tuples()));
  if (!a.values.empty()) {
    std::memcpy(out->GetPointer(0), a.values.data(), a.values.size() * sizeof(double));
  }
  return out;
}

std::vector<DataArray> from_vtk(vtkFieldData* data) {
  std::vector<DataArray> out;
  if (data == nullptr) return out;
  for (int i = 0; i < data->GetNumberOfArrays(); ++i) {
    vtkDataArray* a = data->GetArray(i);  // nullptr for non-numeric arrays
    if (a == nullptr) continue;
    DataArray d;
    d.name = a->GetName() != nullptr ? a->GetName() : "array" + std::to_string(i);
    d.components = a->GetNumberOfComponents();
    const vtkIdType n = a->GetNumberOfTuples();
    d.values.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(d.components));
    for (vtkIdType t = 0; t < n; ++t) {
      a->GetTuple(t, d.values.data() + static_cast<std::size_t>(t) * d.components);
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace

void validate_grid(const UnstructuredGrid& grid, const std::filesystem::path& path) {
  const std::size_t n_points = grid.num_points();
  const std::size_t n_cells = grid.num_cells();
  if (!grid.points.allFinite()) {
    for (Eigen::Index i = 0; i < grid.points.cols(); ++i) {
      if (!grid.points.col(i).allFinite()) {
        grid_error(path, "points", "point " + std::to_string(i) + " has a non-finite coordinate");
      }
    }
  }
  if (grid.offsets.size() != n_cells) {
    grid_error(path, "offsets",
               "grid has " + std::to_string(n_cells) + " cell types but " +
                   std::to_string(grid.offsets.size()) + " offsets (one end offset per cell)");
  }
  std::int64_t begin = 0;
  for (std::size_t c = 0; c < n_cells; ++c) {
    const std::int64_t end = grid.offsets[c];
    const std::string cell = "cell " + std::to_string(c);
    if (end < begin || end > static_cast<std::int64_t>(grid.connectivity.size())) {
      grid_error(path, "offsets",
                 cell + " has end offset " + std::to_string(end) + ", outside [" +
                     std::to_string(begin) + ", " + std::to_string(grid.connectivity.size()) +
                     "] (offsets must not decrease and not pass the connectivity size)");
    }
    const int type = grid.cell_types[c];
    const int expected = expected_cell_size(type);
    if (expected == 0) {
      grid_error(path, "cell_types",
                 cell + " has VTK cell type " + std::to_string(type) +
                     ", which is not a supported cell type");
    }
    if (expected > 0 && end - begin != expected) {
      grid_error(path, "cell_types",
                 cell + " has VTK type " + std::to_string(type) + ", which needs " +
                     std::to_string(expected) + " points, but lists " +
                     std::to_string(end - begin));
    }
    for (std::int64_t k = begin; k < end; ++k) {
      const std::int64_t p = grid.connectivity[static_cast<std::size_t>(k)];
      if (p < 0 || p >= static_cast<std::int64_t>(n_points)) {
        grid_error(path, "connectivity",
                   cell + " refers to point " + std::to_string(p) + ", but the grid has " +
                       std::to_string(n_points) + " points");
      }
    }
    begin = end;
  }
  if (begin != static_cast<std::int64_t>(grid.connectivity.size())) {
    grid_error(path, "connectivity",
               "connectivity has " + std::to_string(grid.connectivity.size()) +
                   " entries but the cells use only " + std::to_string(begin));
  }
  validate_arrays(grid.point_data, n_points, "point", path);
  validate_arrays(grid.cell_data, n_cells, "cell", path);
}

void write_vtu(const std::filesystem::path& path, const UnstructuredGrid& grid) {
  validate_grid(grid, path);

  vtkNew<vtkUnstructuredGrid> ug;
  vtkNew<vtkDoubleArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(static_cast<vtkIdType>(grid.num_points()));
  if (grid.num_points() > 0) {
    // Matrix3Xd is column-major: x0 y0 z0 x1 y1 z1 ..., VTK's tuple order.
    std::memcpy(coords->GetPointer(0), grid.points.data(), grid.points.size() * sizeof(double));
  }
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  ug->SetPoints(points);

  const std::size_t n_cells = grid.num_cells();
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(n_cells + 1));
  offsets->SetValue(0, 0);
  for (std::size_t c = 0; c < n_cells; ++c) {
    offsets->SetValue(static_cast<vtkIdType>(c + 1), static_cast<vtkIdType>(grid.offsets[c]));
  }
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(grid.connectivity.size()));
  for (std::size_t k = 0; k < grid.connectivity.size(); ++k) {
    connectivity->SetValue(static_cast<vtkIdType>(k), static_cast<vtkIdType>(grid.connectivity[k]));
  }
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, connectivity);
  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfValues(static_cast<vtkIdType>(n_cells));
  for (std::size_t c = 0; c < n_cells; ++c) {
    types->SetValue(static_cast<vtkIdType>(c), grid.cell_types[c]);
  }
  ug->SetCells(types, cells);

  for (const DataArray& a : grid.point_data) ug->GetPointData()->AddArray(to_vtk(a));
  for (const DataArray& a : grid.cell_data) ug->GetCellData()->AddArray(to_vtk(a));
  if (std::isfinite(grid.time)) {
    vtkNew<vtkDoubleArray> time;
    time->SetName(kTimeArray);
    time->SetNumberOfTuples(1);
    time->SetValue(0, grid.time);
    ug->GetFieldData()->AddArray(time);
  }

  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  detail::write_vtk_xml(writer, ug, path);
}

UnstructuredGrid read_vtu(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error("file not found", file_context(path),
                "check the path, or run the stage that writes this file first");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("not a regular file", file_context(path), "give the path of a .vtu file");
  }
  detail::VtkErrorCapture capture;
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  capture.watch_xml_reader(reader);
  if (reader->CanReadFile(path.c_str()) == 0) {
    throw Error("not a VTK XML unstructured grid (.vtu) file", file_context(path),
                "give a .vtu file written by valvesim or ParaView; the file may be truncated or "
                "of another VTK type");
  }
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* ug = reader->GetOutput();
  if (capture.has_errors() || reader->GetErrorCode() != 0 || ug == nullptr) {
    throw Error("cannot read the .vtu file (" + capture.text() + ")", file_context(path),
                "the file is corrupt or truncated; write it again");
  }

  UnstructuredGrid grid;
  const vtkIdType n_points = ug->GetNumberOfPoints();
  grid.points.resize(3, n_points);
  for (vtkIdType i = 0; i < n_points; ++i) ug->GetPoint(i, grid.points.col(i).data());

  const vtkIdType n_cells = ug->GetNumberOfCells();
  grid.offsets.reserve(static_cast<std::size_t>(n_cells));
  grid.cell_types.reserve(static_cast<std::size_t>(n_cells));
  for (vtkIdType c = 0; c < n_cells; ++c) {
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    ug->GetCellPoints(c, npts, pts);
    grid.connectivity.insert(grid.connectivity.end(), pts, pts + npts);
    grid.offsets.push_back(static_cast<std::int64_t>(grid.connectivity.size()));
    grid.cell_types.push_back(static_cast<std::uint8_t>(ug->GetCellType(c)));
  }
  grid.point_data = from_vtk(ug->GetPointData());
  grid.cell_data = from_vtk(ug->GetCellData());
  if (vtkDataArray* t = ug->GetFieldData()->GetArray(kTimeArray);
      t != nullptr && t->GetNumberOfTuples() > 0) {
    grid.time = t->GetComponent(0, 0);
  }
  return grid;
}

}  // namespace valvesim::io
