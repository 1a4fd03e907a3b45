#pragma once
// Writers of hexahedral volume meshes, the counterparts of readers.hpp: what these write,
// read_vtu_mesh and read_gmsh read back (same nodes, cells, sets). gmsh and VTK stay in
// the .cpp file. Both write atomically (a temporary name in the target folder, then a
// rename) and throw valvesim::Error naming the file when it cannot be written.
#include <string>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::mesh {

/// VTK XML unstructured grid (.vtu) of VTK_HEXAHEDRON cells, coordinates as stored. Node
/// sets become point arrays "set:<name>", cell sets cell arrays "set:<name>" (1 = member,
/// 0 = not), fibres the 3-component cell array "fibre". Face sets are not written (a .vtu
/// has no faces; the .msh keeps them).
void write_vtu_mesh(const std::string& path, const VolumeMesh& mesh);

/// gmsh mesh file (format 4.1; ".msh"). Cells go into one discrete volume per combination
/// of cell sets (so cells keep their order when the sets are contiguous runs), each cell
/// set is a physical volume of that name; each face set a discrete surface of
/// 4-node quadrangles (the faces' outward node cycles) in a physical surface; each node
/// set a discrete point entity of 1-node point elements in a physical point group. Fibres are not
/// written (gmsh elements carry no vectors; the .vtu keeps them). Initialises and
/// finalises gmsh itself; serialised with the readers' lock.
void write_gmsh_mesh(const std::string& path, const VolumeMesh& mesh);

}  // namespace valvesim::mesh
