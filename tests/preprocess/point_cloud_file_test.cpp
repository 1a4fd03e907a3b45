// Labelled point-cloud files: PLY (through CGAL) and CSV round trips, the read-only formats
// (XYZ, VTK, STL) and bad input.
#include "preprocess/io/point_cloud_file.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "common/core/error.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "tests/preprocess/synthetic_input.hpp"

namespace valvesim::preprocess {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return testing::scratch_path("pcf", name); }

LabelledPointCloud sample() {
  LabelledPointCloud c;
  c.points.resize(3, 4);
  c.points << 1.25, -3.5, 1e-3, 123.456789012, 0.0, 2.0, -7.75, 1.0 / 3.0, 5.0, 6.0, 7.0, -8.0;
  c.labels = {0, 1, 3, 2};
  return c;
}

void expect_same(const LabelledPointCloud& a, const LabelledPointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  // Written with 10 significant digits: relative error below 5e-10.
  for (Eigen::Index i = 0; i < a.points.size(); ++i) {
    EXPECT_LE(std::abs(a.points.data()[i] - b.points.data()[i]),
              5e-10 * std::max(1e-3, std::abs(a.points.data()[i])));
  }
  EXPECT_EQ(a.labels, b.labels);
}

TEST(PointCloudFile, PlyRoundTrip) {
  const fs::path path = scratch("cloud.ply");
  write_point_cloud(path, sample(), "a comment");
  expect_same(read_point_cloud(path), sample());
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "ply");
}

TEST(PointCloudFile, CsvRoundTrip) {
  const fs::path path = scratch("cloud.csv");
  write_point_cloud(path, sample());
  expect_same(read_point_cloud(path), sample());
}

TEST(PointCloudFile, CsvWithoutLabelsReadsPoints) {
  const fs::path path = scratch("plain.csv");
  std::ofstream(path) << "1 2 3\n4,5,6\n";
  const LabelledPointCloud c = read_point_cloud(path);
  EXPECT_EQ(c.size(), 2u);
  EXPECT_TRUE(c.labels.empty());
}

// A header after comments, columns named in any order; four columns without a header are
// x, y, z, label.
TEST(PointCloudFile, CsvColumnsByHeaderOrPosition) {
  const fs::path named = scratch("named.csv");
  std::ofstream(named) << "# exported by a segmentation tool\n\nlabel,z,y,x\n2,3,2,1\n0,6,5,4\n";
  const LabelledPointCloud a = read_point_cloud(named);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.points.col(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(a.labels, (std::vector<int>{2, 0}));
  const fs::path four = scratch("four.csv");
  std::ofstream(four) << "1 2 3 5\n4 5 6 1\n";
  const LabelledPointCloud b = read_point_cloud(four);
  EXPECT_EQ(b.labels, (std::vector<int>{5, 1}));
  const fs::path bad = scratch("noxyz.csv");
  std::ofstream(bad) << "a,b,c\n1,2,3\n";
  EXPECT_THROW(read_point_cloud(bad), Error);
}

TEST(PointCloudFile, BadInputNamesFileAndLine) {
  const fs::path path = scratch("bad.csv");
  std::ofstream(path) << "x,y,z,label\n1,2,3,0\n1,2\n";
  try {
    read_point_cloud(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos);
  }
  const fs::path nan = scratch("nan.csv");
  std::ofstream(nan) << "x,y,z,label\n1,nan,3,0\n";
  EXPECT_THROW(read_point_cloud(nan), Error);
  const fs::path empty = scratch("empty.csv");
  std::ofstream(empty) << "x,y,z,label\n";
  EXPECT_THROW(read_point_cloud(empty), Error);
  // A PLY file cut off in the middle of its vertices.
  const fs::path ply = scratch("whole.ply");
  write_point_cloud(ply, sample());
  std::ifstream whole(ply);
  std::string text((std::istreambuf_iterator<char>(whole)), std::istreambuf_iterator<char>());
  const fs::path cut = scratch("cut.ply");
  std::ofstream(cut) << text.substr(0, text.size() - 30);
  EXPECT_THROW(read_point_cloud(cut), Error);
  EXPECT_THROW(read_point_cloud(scratch("missing.ply")), Error);
  EXPECT_THROW(write_point_cloud(scratch("cloud.xyzw"), sample()), Error);
  LabelledPointCloud unlabelled = sample();
  unlabelled.labels.pop_back();
  EXPECT_THROW(write_point_cloud(scratch("x.ply"), unlabelled), Error);
}

// The read-only formats: .xyz/.txt as CSV, the points (and `label`) of VTK files, the
// vertices of an STL surface.
TEST(PointCloudFile, XyzVtkAndStlReaders) {
  const LabelledPointCloud c = sample();
  const fs::path xyz = scratch("cloud.xyz");
  {
    std::ofstream out(xyz);
    out.precision(12);
    for (Eigen::Index i = 0; i < c.points.cols(); ++i) {
      out << c.points(0, i) << " " << c.points(1, i) << "\t" << c.points(2, i) << " "
          << c.labels[static_cast<std::size_t>(i)] << "\n";
    }
  }
  expect_same(read_point_cloud(xyz), c);

  // A legacy ASCII .vtk poly data with vertices and a label array.
  const fs::path vtk = scratch("cloud.vtk");
  {
    std::ofstream out(vtk);
    out.precision(12);
    out << "# vtk DataFile Version 3.0\nvalvesim test\nASCII\nDATASET POLYDATA\nPOINTS "
        << c.points.cols() << " double\n";
    for (Eigen::Index i = 0; i < c.points.cols(); ++i) {
      out << c.points(0, i) << " " << c.points(1, i) << " " << c.points(2, i) << "\n";
    }
    out << "POINT_DATA " << c.points.cols() << "\nSCALARS label int 1\nLOOKUP_TABLE default\n";
    for (int l : c.labels) out << l << "\n";
  }
  expect_same(read_point_cloud(vtk), c);

  // A .vtp (through the surface writer, with a point array `label`) and its points.
  mesh::SurfaceMesh tri;
  tri.points = c.points;
  tri.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh::SurfaceFields fields;
  Eigen::MatrixXd label(1, 4);
  label << 0, 1, 3, 2;
  fields.point_data["label"] = label;
  const fs::path vtp = scratch("cloud.vtp");
  mesh::write_surface_vtp(vtp.string(), tri, fields);
  expect_same(read_point_cloud(vtp), c);

  // An ASCII STL of the same two triangles: four vertices (shared ones merged), no labels.
  const fs::path stl = scratch("cloud.stl");
  {
    std::ofstream out(stl);
    out.precision(12);
    out << "solid s\n";
    for (const auto& t : tri.triangles) {
      out << " facet normal 0 0 1\n  outer loop\n";
      for (auto v : t) {
        out << "   vertex " << c.points(0, v) << " " << c.points(1, v) << " " << c.points(2, v)
            << "\n";
      }
      out << "  endloop\n endfacet\n";
    }
    out << "endsolid s\n";
  }
  const LabelledPointCloud from_stl = read_point_cloud(stl);
  EXPECT_EQ(from_stl.size(), 4u);
  EXPECT_TRUE(from_stl.labels.empty());

  // Bad input: a label that is not an integer; a file that is not VTK; unknown extension.
  fields.point_data["label"](0, 1) = 0.5;
  const fs::path half = scratch("half.vtp");
  mesh::write_surface_vtp(half.string(), tri, fields);
  try {
    read_point_cloud(half);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not an integer"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("half.vtp"), std::string::npos) << e.what();
  }
  const fs::path garbage = scratch("garbage.vtu");
  std::ofstream(garbage) << "this is not a VTK file\n";
  EXPECT_THROW(read_point_cloud(garbage), Error);
  const fs::path unknown = scratch("cloud.las");
  std::ofstream(unknown) << "1 2 3\n";
  try {
    read_point_cloud(unknown);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(".stl"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace valvesim::preprocess
