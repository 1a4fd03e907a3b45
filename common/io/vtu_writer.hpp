#pragma once
// valvesim::io — VTK XML unstructured grid files (.vtu) for ParaView.
//
// write_vtu writes binary, appended, zlib-compressed data with 64-bit headers
// through VTK's vtkXMLUnstructuredGridWriter, under a temporary name that is renamed
// onto the target when complete (see AtomicFile). A finite grid.time is stored as
// the field-data array "TimeValue", which ParaView shows as the dataset's time.
// No VTK header is included here.
#include <filesystem>

#include "common/io/unstructured_grid.hpp"

namespace valvesim::io {

/// Checks `grid` and writes it to `path` (parent folders are created).
/// @throws valvesim::Error if the grid is inconsistent (offsets, cell types, point
///         indexes out of range, array sizes, non-finite points) or the file cannot
///         be written; the message names the file and what was wrong.
void write_vtu(const std::filesystem::path& path, const UnstructuredGrid& grid);

/// Reads a .vtu file (any VTK XML unstructured grid: ascii, binary or appended).
/// Numeric point and cell arrays are converted to double; field data "TimeValue"
/// becomes grid.time (NaN if absent). Non-numeric arrays are skipped.
/// @throws valvesim::Error naming the file if it is missing, not a .vtu file, or corrupt.
UnstructuredGrid read_vtu(const std::filesystem::path& path);

/// The checks write_vtu makes, for callers that want to fail before doing work.
/// `path` only names the file in the error message.
/// @throws valvesim::Error describing the first problem found.
void validate_grid(const UnstructuredGrid& grid, const std::filesystem::path& path);

}  // namespace valvesim::io
