#pragma once
// Readers of hexahedral volume meshes. gmsh and VTK headers stay in the .cpp files.
// Every reader validates the result with check_mesh(mesh, path) and throws
// valvesim::Error naming the file, the problem and the fix.
#include <string>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::mesh {

/// Reads a gmsh mesh (.msh, format 2.2 or 4.x) through the gmsh API. Keeps the
/// 8-node hexahedra (gmsh type 5, whose node order equals VTK_HEXAHEDRON); nodes
/// used by hexahedra are renumbered compactly in increasing gmsh tag order, cells
/// follow gmsh's element order. Physical groups become sets named by their
/// physical name ("physical_<tag>" when unnamed; groups sharing a name are joined):
///   dimension 3 -> cell_sets; dimension 2 -> face_sets (each quadrangle matched to
///   the hexahedron face with the same 4 nodes) and node_sets; dimensions 0, 1 -> node_sets.
/// Throws Error for a missing or unreadable file, a file without 8-node hexahedra or
/// with other volume elements, and physical surfaces whose elements are not faces
/// of the hexahedra. Initialises and finalises gmsh itself: do not call it while the
/// caller holds an open gmsh session. Calls are serialised by a mutex.
VolumeMesh read_gmsh(const std::string& path);

/// Reads a VTK XML unstructured grid (.vtu) of VTK_HEXAHEDRON cells (type 12 only).
/// Node sets come from point-data arrays named "set:<name>", cell sets from
/// cell-data arrays "set:<name>" (one component, integer or real, nonzero =
/// member); fibres from the 3-component cell-data array "fibre". Point ids are kept.
VolumeMesh read_vtu_mesh(const std::string& path);

/// Chooses the reader by extension (case-insensitive): .msh -> read_gmsh,
/// .vtu -> read_vtu_mesh; any other extension throws Error listing the supported ones.
VolumeMesh read_mesh(const std::string& path);

}  // namespace valvesim::mesh
