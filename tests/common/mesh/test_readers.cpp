// Readers: gmsh (.msh v2.2 and v4.1 written through the gmsh API, and a
// hand-written file with non-contiguous tags), VTK .vtu with set arrays, the
// dispatcher, and the error cases.
#include <gmsh.h>
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <filesystem>
#include <fstream>

#include "common/mesh/checks.hpp"
#include "common/mesh/generators.hpp"
#include "common/mesh/hex_geometry.hpp"
#include "common/mesh/readers.hpp"
#include "common/mesh/selection.hpp"
#include "mesh_test_util.hpp"

namespace valvesim::mesh {
namespace {

using test::as_set;
using test::error_message;
using test::TempDir;

void expect_contains(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
}

// ---------------------------------------------------------------- gmsh

enum class BoxKind { kHexes, kTets, kHexesWithStraySurface };

constexpr double kLx = 1.0, kLy = 0.5, kLz = 0.1;
constexpr int kNx = 4, kNy = 2, kNz = 1;

/// A box meshed by gmsh: transfinite + recombined bottom extruded with layers
/// (hexahedra) or plain Delaunay tetrahedra; physical groups for the volume
/// ("solid"), the top ("top"), the bottom (unnamed, tag 12), an edge and a corner.
void write_gmsh_box(const std::string& file, double version, BoxKind kind) {
  namespace geo = gmsh::model::geo;
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::model::add("box");
  const int p1 = geo::addPoint(0, 0, 0), p2 = geo::addPoint(kLx, 0, 0);
  const int p3 = geo::addPoint(kLx, kLy, 0), p4 = geo::addPoint(0, kLy, 0);
  const int l1 = geo::addLine(p1, p2), l2 = geo::addLine(p2, p3);
  const int l3 = geo::addLine(p3, p4), l4 = geo::addLine(p4, p1);
  const int bottom = geo::addPlaneSurface({geo::addCurveLoop({l1, l2, l3, l4})});
  gmsh::vectorpair out;
  if (kind == BoxKind::kTets) {
    geo::extrude({{2, bottom}}, 0, 0, kLz, out);
  } else {
    geo::mesh::setTransfiniteCurve(l1, kNx + 1);
    geo::mesh::setTransfiniteCurve(l3, kNx + 1);
    geo::mesh::setTransfiniteCurve(l2, kNy + 1);
    geo::mesh::setTransfiniteCurve(l4, kNy + 1);
    geo::mesh::setTransfiniteSurface(bottom);
    geo::mesh::setRecombine(2, bottom);
    geo::extrude({{2, bottom}}, 0, 0, kLz, out, {kNz}, {}, true);
  }
  int stray = -1;
  if (kind == BoxKind::kHexesWithStraySurface) {
    const int q1 = geo::addPoint(0, 0, 5), q2 = geo::addPoint(1, 0, 5);
    const int q3 = geo::addPoint(1, 1, 5), q4 = geo::addPoint(0, 1, 5);
    const int m1 = geo::addLine(q1, q2), m2 = geo::addLine(q2, q3);
    const int m3 = geo::addLine(q3, q4), m4 = geo::addLine(q4, q1);
    stray = geo::addPlaneSurface({geo::addCurveLoop({m1, m2, m3, m4})});
    for (int m : {m1, m2, m3, m4}) geo::mesh::setTransfiniteCurve(m, 3);
    geo::mesh::setTransfiniteSurface(stray);
    geo::mesh::setRecombine(2, stray);
  }
  geo::synchronize();
  ASSERT_GE(out.size(), 2u);
  const int top = out[0].second;
  const int volume = out[1].second;
  gmsh::model::addPhysicalGroup(3, {volume}, 7);
  gmsh::model::setPhysicalName(3, 7, "solid");
  gmsh::model::addPhysicalGroup(2, {top}, 11);
  gmsh::model::setPhysicalName(2, 11, "top");
  gmsh::model::addPhysicalGroup(2, {bottom}, 12);
  gmsh::model::addPhysicalGroup(1, {l1}, 21);
  gmsh::model::setPhysicalName(1, 21, "edge_y0");
  gmsh::model::addPhysicalGroup(0, {p1}, 31);
  gmsh::model::setPhysicalName(0, 31, "corner");
  if (stray > 0) {
    gmsh::model::addPhysicalGroup(2, {stray}, 13);
    gmsh::model::setPhysicalName(2, 13, "stray");
  }
  gmsh::model::mesh::generate(3);
  gmsh::option::setNumber("Mesh.MshFileVersion", version);
  gmsh::write(file);
  gmsh::finalize();
}

TEST(ReadGmsh, HexNodeOrderingMatchesVtk) {
  gmsh::initialize(0, nullptr, false);
  std::string name;
  int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
  std::vector<double> local;
  gmsh::model::mesh::getElementProperties(5, name, dim, order, num_nodes, local, num_primary);
  gmsh::finalize();
  ASSERT_EQ(num_nodes, 8);
  ASSERT_EQ(local.size(), 24u);
  for (int a = 0; a < 8; ++a) {
    for (int d = 0; d < 3; ++d) EXPECT_EQ(local[3 * a + d], kHexCorners[a][d]) << a << " " << d;
  }
}

class ReadGmshVersions : public ::testing::TestWithParam<double> {};

TEST_P(ReadGmshVersions, BoxCountsSetsAndVolume) {
  TempDir dir;
  const std::string file = dir.file("box.msh");
  write_gmsh_box(file, GetParam(), BoxKind::kHexes);
  const VolumeMesh mesh = read_gmsh(file);
  EXPECT_EQ(mesh.num_cells(), static_cast<std::size_t>(kNx * kNy * kNz));
  EXPECT_EQ(mesh.num_nodes(), static_cast<std::size_t>((kNx + 1) * (kNy + 1) * (kNz + 1)));
  EXPECT_NEAR(mesh_volume(mesh), kLx * kLy * kLz, 1e-12);
  EXPECT_NEAR(min_scaled_jacobian(mesh), 1.0, 1e-9);

  EXPECT_EQ(mesh.cell_sets.at("solid").size(), mesh.num_cells());
  ASSERT_TRUE(mesh.face_sets.count("top"));
  ASSERT_TRUE(mesh.face_sets.count("physical_12"));  // the unnamed bottom
  EXPECT_EQ(mesh.face_sets.at("top").size(), static_cast<std::size_t>(kNx * kNy));
  EXPECT_EQ(mesh.node_sets.at("top").size(), static_cast<std::size_t>((kNx + 1) * (kNy + 1)));
  EXPECT_EQ(mesh.node_sets.at("top"), nodes_of_faces(mesh, mesh.face_sets.at("top")));
  for (const FaceRef& f : mesh.face_sets.at("top")) {
    EXPECT_GT(face_area_vector(mesh, f).normalized().z(), 0.999);
  }
  for (const FaceRef& f : mesh.face_sets.at("physical_12")) {
    EXPECT_LT(face_area_vector(mesh, f).normalized().z(), -0.999);
  }
  for (auto n : mesh.node_sets.at("top")) EXPECT_NEAR(mesh.points(2, n), kLz, 1e-12);
  // The physical surfaces are boundary faces of the read hexahedra.
  const auto boundary = as_set(boundary_faces(mesh));
  for (const auto& face : as_set(mesh.face_sets.at("top"))) EXPECT_TRUE(boundary.count(face));
  // Curves and points become node sets.
  EXPECT_EQ(mesh.node_sets.at("edge_y0").size(), static_cast<std::size_t>(kNx + 1));
  for (auto n : mesh.node_sets.at("edge_y0")) {
    EXPECT_NEAR(mesh.points(1, n), 0.0, 1e-12);
    EXPECT_NEAR(mesh.points(2, n), 0.0, 1e-12);
  }
  ASSERT_EQ(mesh.node_sets.at("corner").size(), 1u);
  EXPECT_NEAR(mesh.points.col(mesh.node_sets.at("corner")[0]).norm(), 0.0, 1e-12);
  // read_mesh dispatches on the extension.
  EXPECT_EQ(read_mesh(file).num_cells(), mesh.num_cells());
}

INSTANTIATE_TEST_SUITE_P(MshFormats, ReadGmshVersions, ::testing::Values(2.2, 4.1));

TEST(ReadGmsh, HandWrittenV2WithSparseTags) {
  TempDir dir;
  const std::string file = dir.file("sparse.msh");
  std::ofstream(file) << R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
2
2 5 "load"
3 9 "body"
$EndPhysicalNames
$Nodes
9
10 0 0 0
20 2 0 0
30 2 1 0
40 0 1 0
999 7 7 7
50 0 0 0.5
60 2 0 0.5
70 2 1 0.5
80 0 1 0.5
$EndNodes
$Elements
2
4 5 2 9 1 10 20 30 40 50 60 70 80
17 3 2 5 2 50 60 70 80
$EndElements
)";
  const VolumeMesh mesh = read_gmsh(file);
  ASSERT_EQ(mesh.num_nodes(), 8u);  // node 999 is used by no hexahedron
  ASSERT_EQ(mesh.num_cells(), 1u);
  EXPECT_EQ(mesh.hexes[0], (std::array<std::int32_t, 8>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_TRUE(mesh.points.col(1).isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_TRUE(mesh.points.col(6).isApprox(Eigen::Vector3d(2, 1, 0.5)));
  EXPECT_NEAR(mesh_volume(mesh), 1.0, 1e-14);
  EXPECT_EQ(mesh.cell_sets.at("body"), (std::vector<std::int32_t>{0}));
  ASSERT_EQ(mesh.face_sets.at("load").size(), 1u);
  EXPECT_EQ(mesh.face_sets.at("load")[0], (FaceRef{0, 1}));
  EXPECT_EQ(mesh.node_sets.at("load"), (std::vector<std::int32_t>{4, 5, 6, 7}));
}

TEST(ReadGmsh, InterfaceQuadPicksTheFaceWithItsOrientation) {
  // Two stacked unit hexahedra; a physical surface on their shared face, once with
  // its normal up (the lower cell's top face) and once down (the upper cell's bottom).
  TempDir dir;
  const std::string file = dir.file("stack.msh");
  std::ofstream(file) << R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 "up"
2 2 "down"
$EndPhysicalNames
$Nodes
12
1 0 0 0
2 1 0 0
3 1 1 0
4 0 1 0
5 0 0 1
6 1 0 1
7 1 1 1
8 0 1 1
9 0 0 2
10 1 0 2
11 1 1 2
12 0 1 2
$EndNodes
$Elements
4
1 5 2 0 1 1 2 3 4 5 6 7 8
2 5 2 0 1 5 6 7 8 9 10 11 12
3 3 2 1 2 5 6 7 8
4 3 2 2 3 5 8 7 6
$EndElements
)";
  const VolumeMesh mesh = read_gmsh(file);
  ASSERT_EQ(mesh.num_cells(), 2u);
  EXPECT_EQ(mesh.face_sets.at("up"), (std::vector<FaceRef>{{0, 1}}));
  EXPECT_EQ(mesh.face_sets.at("down"), (std::vector<FaceRef>{{1, 0}}));
  EXPECT_TRUE(boundary_faces_on_plane(mesh, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ())
                  .empty());  // an interior face is no boundary face
}

TEST(ReadGmsh, TetrahedraOnlyIsAnErrorNamingTheTypes) {
  TempDir dir;
  const std::string file = dir.file("tets.msh");
  write_gmsh_box(file, 4.1, BoxKind::kTets);
  const std::string msg = error_message([&] { read_gmsh(file); });
  expect_contains(msg, file);
  expect_contains(msg, "no 8-node hexahedra");
  expect_contains(msg, "Tetrahedron");
  expect_contains(msg, "Recombine");
}

TEST(ReadGmsh, PhysicalSurfaceNotOnTheHexahedraIsAnError) {
  TempDir dir;
  const std::string file = dir.file("stray.msh");
  write_gmsh_box(file, 4.1, BoxKind::kHexesWithStraySurface);
  const std::string msg = error_message([&] { read_gmsh(file); });
  expect_contains(msg, file);
  expect_contains(msg, "'stray'");
  expect_contains(msg, "not a face of any hexahedron");
}

TEST(ReadGmsh, MissingAndUnparsableFiles) {
  TempDir dir;
  const std::string missing = dir.file("nothere.msh");
  std::string msg = error_message([&] { read_gmsh(missing); });
  expect_contains(msg, missing);
  expect_contains(msg, "not found");

  const std::string bad = dir.file("bad.msh");
  std::ofstream(bad) << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\nthis is not a node block\n";
  msg = error_message([&] { read_gmsh(bad); });
  expect_contains(msg, bad);
  expect_contains(msg, "gmsh cannot read the file");
}

// ---------------------------------------------------------------- vtu

/// Writes `mesh` as .vtu: node sets as int point data, cell sets as double cell
/// data, fibres as float cell data; optionally one extra tetrahedron.
void write_vtu(const VolumeMesh& mesh, const std::string& file, bool add_tet = false) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (Eigen::Index n = 0; n < mesh.points.cols(); ++n) {
    points->InsertNextPoint(mesh.points(0, n), mesh.points(1, n), mesh.points(2, n));
  }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  for (const auto& hex : mesh.hexes) {
    vtkIdType ids[8];
    for (int a = 0; a < 8; ++a) ids[a] = hex[a];
    grid->InsertNextCell(VTK_HEXAHEDRON, 8, ids);
  }
  if (add_tet) {
    vtkIdType ids[4] = {0, 1, 2, 3};
    grid->InsertNextCell(VTK_TETRA, 4, ids);
  }
  for (const auto& [name, ids] : mesh.node_sets) {
    vtkNew<vtkIntArray> flags;
    flags->SetName(("set:" + name).c_str());
    flags->SetNumberOfComponents(1);
    flags->SetNumberOfTuples(grid->GetNumberOfPoints());
    flags->Fill(0);
    for (auto n : ids) flags->SetValue(n, 1);
    grid->GetPointData()->AddArray(flags);
  }
  for (const auto& [name, ids] : mesh.cell_sets) {
    vtkNew<vtkDoubleArray> flags;
    flags->SetName(("set:" + name).c_str());
    flags->SetNumberOfTuples(grid->GetNumberOfCells());
    flags->Fill(0.0);
    for (auto c : ids) flags->SetValue(c, 2.5);  // any nonzero value means member
    grid->GetCellData()->AddArray(flags);
  }
  if (!mesh.fibres.empty()) {
    vtkNew<vtkFloatArray> fibre;
    fibre->SetName("fibre");
    fibre->SetNumberOfComponents(3);
    fibre->SetNumberOfTuples(grid->GetNumberOfCells());
    for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
      const Eigen::Vector3d f = mesh.fibres[static_cast<std::size_t>(c) % mesh.fibres.size()];
      fibre->SetTuple3(c, f.x(), f.y(), f.z());
    }
    grid->GetCellData()->AddArray(fibre);
  }
  vtkNew<vtkDoubleArray> other;  // arrays without the set: prefix are ignored
  other->SetName("temperature");
  other->SetNumberOfTuples(grid->GetNumberOfPoints());
  other->Fill(1.0);
  grid->GetPointData()->AddArray(other);
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(grid);
  ASSERT_EQ(writer->Write(), 1);
}

TEST(ReadVtu, RoundTripOfAGeneratedMesh) {
  TempDir dir;
  VolumeMesh mesh = make_cylinder_segment({.radius = 0.012,
                                           .length = 0.01,
                                           .theta0 = 0.0,
                                           .theta1 = 2.0,
                                           .thickness = 0.0005,
                                           .ncirc = 6,
                                           .naxial = 3});
  add_fibres_circumferential(mesh, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  mesh.cell_sets["belly"] = {2, 3, 7};
  const std::string file = dir.file("leaflet.vtu");
  write_vtu(mesh, file);

  const VolumeMesh back = read_vtu_mesh(file);
  EXPECT_EQ(back.num_nodes(), mesh.num_nodes());
  EXPECT_EQ(back.hexes, mesh.hexes);
  EXPECT_TRUE(back.points.isApprox(mesh.points, 1e-15));
  EXPECT_NEAR(mesh_volume(back), mesh_volume(mesh), 1e-18);
  EXPECT_EQ(back.node_sets, mesh.node_sets);  // theta0, theta1, z0, z1, inner, outer
  EXPECT_EQ(back.node_sets.size(), 6u);
  EXPECT_EQ(back.cell_sets.at("belly"), (std::vector<std::int32_t>{2, 3, 7}));
  EXPECT_EQ(back.cell_sets.at("all").size(), mesh.num_cells());
  ASSERT_EQ(back.fibres.size(), mesh.num_cells());
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    EXPECT_LT((back.fibres[c] - mesh.fibres[c]).norm(), 1e-6);  // stored as float
  }
  EXPECT_TRUE(back.face_sets.empty());
  EXPECT_EQ(read_mesh(file).num_cells(), mesh.num_cells());
}

TEST(ReadVtu, OtherCellTypesAreAnError) {
  TempDir dir;
  const std::string file = dir.file("mixed.vtu");
  write_vtu(make_plate({.nx = 2, .ny = 2}), file, /*add_tet=*/true);
  const std::string msg = error_message([&] { read_vtu_mesh(file); });
  expect_contains(msg, file);
  expect_contains(msg, "1 vtkTetra (VTK type 10)");
  expect_contains(msg, "VTK_HEXAHEDRON");
}

TEST(ReadVtu, InvertedHexNamesFileAndCell) {
  TempDir dir;
  VolumeMesh mesh = make_plate({.nx = 3, .ny = 1});
  for (int a = 0; a < 4; ++a) std::swap(mesh.hexes[1][a], mesh.hexes[1][a + 4]);
  const std::string file = dir.file("inverted.vtu");
  write_vtu(mesh, file);
  const std::string msg = error_message([&] { read_mesh(file); });
  expect_contains(msg, file);
  expect_contains(msg, "cell 1 ");
  expect_contains(msg, "node ordering");
}

TEST(ReadVtu, MissingNotVtkAndTruncatedFiles) {
  TempDir dir;
  std::string msg = error_message([&] { read_vtu_mesh(dir.file("none.vtu")); });
  expect_contains(msg, dir.file("none.vtu"));
  expect_contains(msg, "not found");

  const std::string text = dir.file("text.vtu");
  std::ofstream(text) << "just some text\n";
  msg = error_message([&] { read_vtu_mesh(text); });
  expect_contains(msg, text);
  expect_contains(msg, "not a VTK XML unstructured grid");

  const std::string good = dir.file("good.vtu");
  write_vtu(make_plate({.nx = 4, .ny = 4}), good);
  std::ifstream in(good, std::ios::binary);
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = dir.file("cut.vtu");
  std::ofstream(cut, std::ios::binary) << content.substr(0, content.size() / 2);
  msg = error_message([&] { read_vtu_mesh(cut); });
  expect_contains(msg, cut);
  expect_contains(msg, "VTK cannot read the file");
}

// ---------------------------------------------------------------- read_mesh

TEST(ReadMesh, UnsupportedExtensionListsTheSupportedOnes) {
  const std::string msg = error_message([] { read_mesh("/data/valve/leaflets.stl"); });
  expect_contains(msg, "/data/valve/leaflets.stl");
  expect_contains(msg, "'.stl'");
  expect_contains(msg, ".msh");
  expect_contains(msg, ".vtu");
  expect_contains(error_message([] { read_mesh("mesh"); }), "(none)");
}

TEST(ReadMesh, ExtensionIsCaseInsensitive) {
  TempDir dir;
  const std::string file = dir.file("BOX.MSH");
  write_gmsh_box(dir.file("box.msh"), 4.1, BoxKind::kHexes);  // gmsh writes by extension
  std::filesystem::rename(dir.file("box.msh"), file);
  EXPECT_EQ(read_mesh(file).num_cells(), static_cast<std::size_t>(kNx * kNy * kNz));
}

}  // namespace
}  // namespace valvesim::mesh
