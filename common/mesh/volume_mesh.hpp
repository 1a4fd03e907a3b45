#pragma once
// VolumeMesh — the hexahedral mesh exchanged between mesh generators/readers and
// the solid solver. Pure data, no I/O.
//
// Node ordering of a hexahedron follows VTK_HEXAHEDRON: nodes 0-3 are the bottom
// face (natural coordinate zeta = -1) counter-clockwise seen from the top, nodes
// 4-7 the top face (zeta = +1) above 0-3. For solid-shell elements zeta is the
// thickness direction: generators put the shell mid-surface at zeta = 0.
//   node  xi  eta zeta
//   0     -1  -1  -1
//   1     +1  -1  -1
//   2     +1  +1  -1
//   3     -1  +1  -1
//   4..7  as 0..3 with zeta = +1
// Local faces (outward normal for a positive-volume hex):
//   0: zeta=-1 {0,3,2,1}  1: zeta=+1 {4,5,6,7}  2: eta=-1 {0,1,5,4}
//   3: xi=+1  {1,2,6,5}   4: eta=+1 {2,3,7,6}   5: xi=-1  {3,0,4,7}
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace valvesim::mesh {

inline constexpr std::array<std::array<int, 4>, 6> kHexFaceNodes = {
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

/// One face of one hexahedron.
struct FaceRef {
  std::int32_t cell = 0;
  std::int8_t face = 0;  ///< 0..5, see kHexFaceNodes
  friend bool operator==(const FaceRef&, const FaceRef&) = default;
};

struct VolumeMesh {
  Eigen::Matrix3Xd points;  ///< reference coordinates, one column per node [m]
  std::vector<std::array<std::int32_t, 8>> hexes;  ///< cell connectivity (0-based node ids)
  std::map<std::string, std::vector<std::int32_t>> node_sets;  ///< sorted, unique node ids
  std::map<std::string, std::vector<FaceRef>> face_sets;
  std::map<std::string, std::vector<std::int32_t>> cell_sets;  ///< sorted, unique cell ids
  /// Optional per-cell fibre direction (unit vector, reference configuration);
  /// empty when the mesh carries none.
  std::vector<Eigen::Vector3d> fibres;

  std::size_t num_nodes() const { return static_cast<std::size_t>(points.cols()); }
  std::size_t num_cells() const { return hexes.size(); }
};

}  // namespace valvesim::mesh
