// read_vtu_mesh: hexahedral volume meshes from VTK XML unstructured grids.
#include <vtkCallbackCommand.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <limits>
#include <map>
#include <string>

#include "common/core/error.hpp"
#include "common/mesh/checks.hpp"
#include "common/mesh/error_context.hpp"
#include "common/mesh/readers.hpp"
#include "common/mesh/vtk_cell_name.hpp"

namespace valvesim::mesh {
namespace {

constexpr const char* kSetPrefix = "set:";

/// Keeps the first VTK error/warning text of a read (the root cause; later ones
/// are consequences) instead of printing it, without VTK's source-file header and
/// object address: "Error parsing XML in stream at line 2, ...: unclosed token".
void collect_message(vtkObject*, unsigned long, void* client_data, void* call_data) {
  auto* out = static_cast<std::string*>(client_data);
  if (call_data == nullptr || !out->empty()) return;
  std::string text = static_cast<const char*>(call_data);
  if (text.rfind("ERROR: In ", 0) == 0 || text.rfind("Warning: In ", 0) == 0) {
    const auto eol = text.find('\n');
    text = eol == std::string::npos ? std::string() : text.substr(eol + 1);
  }
  if (const auto obj = text.find("): "); obj != std::string::npos && obj < 80) {
    text = text.substr(obj + 3);
  }
  if (const auto eol = text.find('\n'); eol != std::string::npos) text.resize(eol);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\r')) text.pop_back();
  *out = text.empty() ? std::string("unknown VTK error") : text;
}

/// One-component array `array` as membership flags -> sorted ids with nonzero value.
std::vector<std::int32_t> members(vtkDataArray* array, const std::string& what,
                                  const ErrorContext& where) {
  if (array->GetNumberOfComponents() != 1) {
    throw Error(
        what + " has " + std::to_string(array->GetNumberOfComponents()) + " components, not 1",
        where, "store a set as a one-component integer array, nonzero = member");
  }
  std::vector<std::int32_t> ids;
  for (vtkIdType i = 0; i < array->GetNumberOfTuples(); ++i) {
    if (array->GetComponent(i, 0) != 0.0) ids.push_back(static_cast<std::int32_t>(i));
  }
  return ids;
}

/// Reads every "set:<name>" array of `data` into `sets`.
void read_sets(vtkFieldData* data, const std::string& kind, const ErrorContext& where,
               std::map<std::string, std::vector<std::int32_t>>& sets) {
  for (int a = 0; a < data->GetNumberOfArrays(); ++a) {
    const vtkAbstractArray* abstract = data->GetAbstractArray(a);
    const char* raw = abstract != nullptr ? data->GetAbstractArray(a)->GetName() : nullptr;
    if (raw == nullptr) continue;
    const std::string name = raw;
    if (name.rfind(kSetPrefix, 0) != 0) continue;
    const std::string set = name.substr(std::string(kSetPrefix).size());
    const std::string what = kind + " array '" + name + "'";
    if (set.empty()) {
      throw Error(what + " has an empty set name", where, "name the array 'set:<name>'");
    }
    vtkDataArray* array = data->GetArray(a);
    if (array == nullptr) {
      throw Error(what + " is not a numeric array", where,
                  "store a set as a one-component integer array, nonzero = member");
    }
    sets[set] = members(array, what, where);
  }
}

}  // namespace

VolumeMesh read_vtu_mesh(const std::string& path) {
  const ErrorContext where = in_file(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("mesh file not found", where, "check the path and the file name");
  }
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  std::string vtk_errors;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetCallback(collect_message);
  on_error->SetClientData(&vtk_errors);
  reader->AddObserver(vtkCommand::ErrorEvent, on_error);
  reader->AddObserver(vtkCommand::WarningEvent, on_error);
  reader->SetParserErrorObserver(on_error);  // XML syntax errors come from the parser
  reader->SetReaderErrorObserver(on_error);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, on_error);
  if (reader->CanReadFile(path.c_str()) == 0) {
    throw Error("the file is not a VTK XML unstructured grid", where,
                "give a .vtu file (VTK XML 'UnstructuredGrid'), e.g. saved by ParaView or "
                "vtkXMLUnstructuredGridWriter");
  }
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (!vtk_errors.empty() || grid == nullptr) {
    throw Error("VTK cannot read the file: " + (vtk_errors.empty() ? "no output" : vtk_errors),
                where, "check that the file is complete and was written by VTK or ParaView");
  }

  const vtkIdType npts = grid->GetNumberOfPoints();
  const vtkIdType ncells = grid->GetNumberOfCells();
  if (npts > std::numeric_limits<std::int32_t>::max() ||
      ncells > std::numeric_limits<std::int32_t>::max()) {
    throw Error("too many points or cells for 32-bit ids", where, "split the mesh");
  }
  std::map<int, vtkIdType> type_count;
  for (vtkIdType c = 0; c < ncells; ++c) ++type_count[grid->GetCellType(c)];
  if (ncells == 0 || type_count.size() != 1 || type_count.begin()->first != VTK_HEXAHEDRON) {
    std::string found;
    for (const auto& [type, count] : type_count) {
      if (type == VTK_HEXAHEDRON) continue;
      if (!found.empty()) found += ", ";
      found += std::to_string(count) + " " + detail::vtk_cell_type_name(type);
    }
    throw Error(ncells == 0 ? std::string("the file has no cells")
                            : "the file has cells other than hexahedra: " + found,
                where,
                "the solid solver needs 8-node hexahedra (VTK_HEXAHEDRON, type 12) only; "
                "remesh the volume with linear hexahedra, one element through the thickness");
  }

  VolumeMesh mesh;
  mesh.points.resize(3, npts);
  for (vtkIdType p = 0; p < npts; ++p) {
    double x[3];
    grid->GetPoint(p, x);
    mesh.points.col(p) = Eigen::Vector3d(x[0], x[1], x[2]);
  }
  mesh.hexes.resize(static_cast<std::size_t>(ncells));
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < ncells; ++c) {
    grid->GetCellPoints(c, ids);
    for (int a = 0; a < 8; ++a) {
      mesh.hexes[static_cast<std::size_t>(c)][a] = static_cast<std::int32_t>(ids->GetId(a));
    }
  }

  read_sets(grid->GetPointData(), "point-data", where, mesh.node_sets);
  read_sets(grid->GetCellData(), "cell-data", where, mesh.cell_sets);
  if (vtkDataArray* fibre = grid->GetCellData()->GetArray("fibre"); fibre != nullptr) {
    if (fibre->GetNumberOfComponents() != 3) {
      throw Error("cell-data array 'fibre' has " + std::to_string(fibre->GetNumberOfComponents()) +
                      " components, not 3",
                  where, "store one 3-component unit vector per cell");
    }
    mesh.fibres.resize(static_cast<std::size_t>(ncells));
    for (vtkIdType c = 0; c < ncells; ++c) {
      double f[3];
      fibre->GetTuple(c, f);
      mesh.fibres[static_cast<std::size_t>(c)] = Eigen::Vector3d(f[0], f[1], f[2]);
    }
  }
  check_mesh(mesh, path);
  return mesh;
}

}  // namespace valvesim::mesh
