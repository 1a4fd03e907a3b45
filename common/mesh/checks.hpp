#pragma once
// Validation of a VolumeMesh before it reaches the solver. Readers call
// check_mesh themselves; generators produce valid meshes by construction.
#include <string>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::mesh {

/// Throws valvesim::Error (file = `source`) on the first problem found:
/// no cells, non-finite coordinates, node ids out of range, nodes used by no cell,
/// a node repeated within a cell,
/// a non-positive Jacobian determinant at any of the 8 corners (the message names
/// the cell and suggests checking the node ordering / reversing the element), set
/// entries out of range or (node/cell sets) not sorted and unique, and fibres whose
/// count is neither 0 nor num_cells or that are not unit vectors (tolerance 1e-5).
/// `source` is the file the mesh came from, or a description such as "make_plate".
void check_mesh(const VolumeMesh& mesh, const std::string& source);

/// Minimum over all cells and corners of det(J) / (|J_1| |J_2| |J_3|), J_i the
/// Jacobian columns: 1 for a rectangular box, <= 0 for an inverted corner. Returns
/// NaN for a mesh without cells. Assumes valid node ids.
double min_scaled_jacobian(const VolumeMesh& mesh);

/// The same measure for one cell (the minimum over its 8 corners). Assumes a valid id.
double cell_scaled_jacobian(const VolumeMesh& mesh, std::size_t cell);

}  // namespace valvesim::mesh
