#pragma once
// Internal to valvesim_mesh (includes VTK headers; never include from a public header).
#include <vtkCellTypes.h>

#include <string>

namespace valvesim::mesh::detail {

/// "vtkTetra (VTK type 10)" for messages about unsupported cells.
inline std::string vtk_cell_type_name(int type) {
  const char* name = vtkCellTypes::GetClassNameFromTypeId(type);
  return std::string(name != nullptr ? name : "unknown") + " (VTK type " + std::to_string(type) +
         ")";
}

}  // namespace valvesim::mesh::detail
