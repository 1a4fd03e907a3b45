// The volume-mesh writers: what write_vtu_mesh / write_gmsh_mesh write, read_vtu_mesh /
// read_gmsh read back unchanged (nodes, cells, sets, fibres).
#include "common/mesh/write_mesh.hpp"

#include <gtest/gtest.h>
#include <filesystem>

#include "common/mesh/generators.hpp"
#include "common/mesh/readers.hpp"
#include "tests/common/mesh/mesh_test_util.hpp"

namespace valvesim::mesh {
namespace {

namespace fs = std::filesystem;

VolumeMesh sample_mesh() {
  PlateSpec spec;
  spec.Lx = 3.0;
  spec.Ly = 2.0;
  spec.nx = 3;
  spec.ny = 2;
  VolumeMesh m = make_plate(spec);
  // Two cell sets over contiguous runs, as the leaflet meshes have them.
  m.cell_sets["left"] = {0, 1, 2};
  m.cell_sets["right"] = {3, 4, 5};
  add_fibres_constant(m, Eigen::Vector3d(1.0, 1.0, 0.0));
  return m;
}

TEST(WriteMesh, VtuRoundTrip) {
  const VolumeMesh m = sample_mesh();
  const test::TempDir dir;
  const fs::path path = dir.file("plate.vtu");
  write_vtu_mesh(path.string(), m);
  const VolumeMesh r = read_vtu_mesh(path.string());
  EXPECT_EQ(r.hexes, m.hexes);
  EXPECT_LT((r.points - m.points).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(r.node_sets, m.node_sets);
  EXPECT_EQ(r.cell_sets, m.cell_sets);
  ASSERT_EQ(r.fibres.size(), m.fibres.size());
  for (std::size_t c = 0; c < m.fibres.size(); ++c) {
    EXPECT_LT((r.fibres[c] - m.fibres[c]).norm(), 1e-12);
  }
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

TEST(WriteMesh, GmshRoundTrip) {
  const VolumeMesh m = sample_mesh();
  const test::TempDir dir;
  const fs::path path = dir.file("plate.msh");
  write_gmsh_mesh(path.string(), m);
  const VolumeMesh r = read_gmsh(path.string());
  EXPECT_EQ(r.hexes, m.hexes);
  EXPECT_LT((r.points - m.points).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(r.cell_sets.at("left"), m.cell_sets.at("left"));
  EXPECT_EQ(r.cell_sets.at("right"), m.cell_sets.at("right"));
  EXPECT_EQ(r.cell_sets.at("all"), m.cell_sets.at("all"));
  for (const auto& [name, faces] : m.face_sets) {
    ASSERT_TRUE(r.face_sets.count(name)) << name;
    EXPECT_EQ(r.face_sets.at(name).size(), faces.size()) << name;
  }
  // Every node set comes back; face sets bring their nodes as node sets of the same name.
  for (const auto& [name, nodes] : m.node_sets) {
    ASSERT_TRUE(r.node_sets.count(name)) << name;
    EXPECT_EQ(r.node_sets.at(name), nodes) << name;
  }
  // Nothing but the final file is left in the folder.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(path.parent_path())) {
    if (e.path().string().find("plate.msh") != std::string::npos) ++files;
  }
  EXPECT_EQ(files, 1u);
}

TEST(WriteMesh, UnwritableFolderIsAnError) {
  const VolumeMesh m = sample_mesh();
  const std::string msg =
      test::error_message([&] { write_gmsh_mesh("/proc/valvesim-no/plate.msh", m); });
  EXPECT_NE(msg.find("/proc/valvesim-no/plate.msh"), std::string::npos) << msg;
}

}  // namespace
}  // namespace valvesim::mesh
