// SurfaceMesh: built-in shapes against closed-form areas and volumes, the checks,
// orientation and rigid motion, the readers (.stl ASCII and binary, .vtp, .vtu, .msh,
// all written here) and the .vtp writer, and the error cases.
#include <gmsh.h>
#include <gtest/gtest.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "common/mesh/surface_mesh.hpp"
#include "mesh_test_util.hpp"

namespace valvesim::mesh {
namespace {

using test::error_message;
using test::TempDir;

constexpr double kPi = std::numbers::pi;

void expect_contains(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
}

/// A user-facing error: names `where` and gives a fix.
void expect_user_error(const std::string& msg, const std::string& where) {
  expect_contains(msg, where);
  expect_contains(msg, "Fix: ");
}

Eigen::Vector3d centroid(const SurfaceMesh& s, std::size_t t) {
  return (s.points.col(s.triangles[t][0]) + s.points.col(s.triangles[t][1]) +
          s.points.col(s.triangles[t][2])) /
         3.0;
}

/// Prints "label: measured, reference, error, tolerance" and checks |error| <= tolerance.
void expect_close(const std::string& label, double measured, double reference, double tolerance) {
  const double error = std::abs(measured - reference) / std::abs(reference);
  std::printf("  %-34s measured %.12g  reference %.12g  rel. error %.3e  tolerance %.1e\n",
              label.c_str(), measured, reference, error, tolerance);
  EXPECT_LE(error, tolerance) << label;
}

// ---------------------------------------------------------------- shapes

// The icosphere is inscribed in its sphere, so area and volume fall short by O(h^2):
// the relative error shrinks about 4x per subdivision (measured ratios 3.95 to 3.99).
// At 5 subdivisions (20480 triangles) the errors are 3.0e-4 (area) and 5.4e-4 (volume);
// the tolerances below are these plus 20 %.
TEST(SurfaceShapes, SphereAreaAndVolumeConvergeSecondOrder) {
  const Eigen::Vector3d c(0.1, -0.2, 0.3);
  const double r = 0.3;
  const double area_ref = 4 * kPi * r * r;
  const double volume_ref = 4.0 / 3.0 * kPi * r * r * r;
  double prev_area_error = 0.0, prev_volume_error = 0.0;
  for (int s = 2; s <= 5; ++s) {
    const SurfaceMesh sphere = make_sphere_surface(c, r, s);
    ASSERT_EQ(sphere.num_triangles(), 20u * (1u << (2 * s)));
    EXPECT_EQ(sphere.num_points(), 10u * (1u << (2 * s)) + 2u);  // Euler: V = F / 2 + 2
    EXPECT_NO_THROW(check_surface(sphere, sphere.source));
    EXPECT_TRUE(is_closed(sphere));
    for (Eigen::Index p = 0; p < sphere.points.cols(); ++p) {
      EXPECT_NEAR((sphere.points.col(p) - c).norm(), r, 1e-15);
    }
    for (std::size_t t = 0; t < sphere.num_triangles(); ++t) {
      EXPECT_GT(triangle_normal(sphere, t).dot(centroid(sphere, t) - c), 0.0) << "triangle " << t;
    }
    const double area_error = 1.0 - surface_area(sphere) / area_ref;
    const double volume_error = 1.0 - enclosed_volume(sphere) / volume_ref;
    std::printf("  subdivisions %d: area error %.4e, volume error %.4e\n", s, area_error,
                volume_error);
    EXPECT_GT(area_error, 0.0);  // inscribed
    EXPECT_GT(volume_error, 0.0);
    if (s > 2) {
      EXPECT_NEAR(prev_area_error / area_error, 4.0, 0.25) << "subdivisions " << s;
      EXPECT_NEAR(prev_volume_error / volume_error, 4.0, 0.25) << "subdivisions " << s;
    }
    if (s == 5) {
      expect_close("sphere area, 5 subdivisions", surface_area(sphere), area_ref, 3.6e-4);
      expect_close("sphere volume, 5 subdivisions", enclosed_volume(sphere), volume_ref, 6.5e-4);
    }
    prev_area_error = area_error;
    prev_volume_error = volume_error;
  }
}

// A closed cylinder of n segments is a prism over the inscribed n-gon: its volume is
// (n/2) r^2 sin(2 pi / n) L exactly, below pi r^2 L by about (2 pi / n)^2 / 6.
TEST(SurfaceShapes, ClosedCylinderIsAnInscribedPrism) {
  const Eigen::Vector3d base(0.5, 0.0, -1.0);
  const Eigen::Vector3d axis(1.0, 2.0, 2.0);  // normalised inside (length 3)
  const double r = 0.25, len = 1.5;
  const int n = 64, rings = 5;
  const SurfaceMesh cyl = make_cylinder_surface(base, axis, r, len, n, rings, true);
  EXPECT_NO_THROW(check_surface(cyl, cyl.source));
  EXPECT_TRUE(is_closed(cyl));
  EXPECT_EQ(cyl.num_points(), static_cast<std::size_t>(n * (rings + 1) + 2));
  EXPECT_EQ(cyl.num_triangles(), static_cast<std::size_t>(2 * n * rings + 2 * n));
  const double polygon = 0.5 * n * r * r * std::sin(2 * kPi / n);
  expect_close("cylinder volume vs prism", enclosed_volume(cyl), polygon * len, 1e-12);
  expect_close("cylinder volume vs pi r^2 L", enclosed_volume(cyl), kPi * r * r * len, 2e-3);
  const double side = n * 2 * r * std::sin(kPi / n) * len;
  expect_close("cylinder area vs prism", surface_area(cyl), side + 2 * polygon, 1e-12);

  const Eigen::Vector3d a = axis.normalized();
  for (Eigen::Index p = 0; p < cyl.points.cols() - 2; ++p) {
    const Eigen::Vector3d d = cyl.points.col(p) - base;
    EXPECT_NEAR((d - d.dot(a) * a).norm(), r, 1e-15);
  }
  // Outward: caps face -a / +a, the side away from the axis.
  for (std::size_t t = 0; t < cyl.num_triangles(); ++t) {
    const Eigen::Vector3d d = centroid(cyl, t) - base;
    const Eigen::Vector3d away = d - d.dot(a) * a;
    const Eigen::Vector3d nrm = triangle_normal(cyl, t);
    if (t < static_cast<std::size_t>(2 * n * rings)) {
      EXPECT_GT(nrm.dot(away), 0.0) << "side triangle " << t;
    } else {
      EXPECT_NEAR(std::abs(nrm.dot(a)), 1.0, 1e-12) << "cap triangle " << t;
      EXPECT_GT(nrm.dot(a) * (d.dot(a) - 0.5 * len), 0.0) << "cap triangle " << t;
    }
  }
}

TEST(SurfaceShapes, OpenTubeIsNotClosedAndPointsAwayFromTheAxis) {
  const Eigen::Vector3d base = Eigen::Vector3d::Zero();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  const double r = 0.01, len = 0.04;
  const int n = 24, rings = 3;
  const SurfaceMesh tube = make_cylinder_surface(base, axis, r, len, n, rings, false);
  EXPECT_NO_THROW(check_surface(tube, tube.source));
  EXPECT_FALSE(is_closed(tube));
  EXPECT_EQ(tube.num_points(), static_cast<std::size_t>(n * (rings + 1)));
  EXPECT_EQ(tube.num_triangles(), static_cast<std::size_t>(2 * n * rings));
  expect_close("open tube area", surface_area(tube), n * 2 * r * std::sin(kPi / n) * len, 1e-12);
  for (std::size_t t = 0; t < tube.num_triangles(); ++t) {
    const Eigen::Vector3d c = centroid(tube, t);
    EXPECT_GT(triangle_normal(tube, t).dot(Eigen::Vector3d(c.x(), c.y(), 0.0)), 0.0);
  }
  const std::string msg = error_message([&] {
    SurfaceMesh copy = tube;
    orient_outward(copy);
  });
  expect_user_error(msg, tube.source);
  expect_contains(msg, "not closed");
}

TEST(SurfaceShapes, PlateAreaAndNormal) {
  const Eigen::Vector3d origin(1.0, 2.0, 3.0);
  const Eigen::Vector3d eu(0.2, 0.0, 0.1);
  const Eigen::Vector3d ev(0.0, 0.3, 0.0);
  const SurfaceMesh plate = make_plate_surface(origin, eu, ev, 5, 3);
  EXPECT_NO_THROW(check_surface(plate, plate.source));
  EXPECT_EQ(plate.num_points(), 24u);
  EXPECT_EQ(plate.num_triangles(), 30u);
  EXPECT_FALSE(is_closed(plate));
  expect_close("plate area", surface_area(plate), eu.cross(ev).norm(), 1e-14);
  const Eigen::Vector3d expected = eu.cross(ev).normalized();
  for (std::size_t t = 0; t < plate.num_triangles(); ++t) {
    EXPECT_NEAR((triangle_normal(plate, t) - expected).norm(), 0.0, 1e-14);
  }
  EXPECT_EQ(plate.points.col(0), origin);
  EXPECT_NEAR((plate.points.col(23) - (origin + eu + ev)).norm(), 0.0, 1e-15);
}

TEST(SurfaceShapes, InvalidArgumentsAreReported) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  std::string msg = error_message([&] { make_sphere_surface(o, -1.0, 2); });
  expect_user_error(msg, "make_sphere_surface.radius");
  msg = error_message([&] { make_sphere_surface(o, 1.0, 12); });
  expect_user_error(msg, "make_sphere_surface.subdivisions");
  msg = error_message([&] { make_cylinder_surface(o, o, 1.0, 1.0, 8, 1, true); });
  expect_user_error(msg, "make_cylinder_surface.axis");
  msg = error_message([&] { make_cylinder_surface(o, z, 1.0, 1.0, 2, 1, true); });
  expect_user_error(msg, "make_cylinder_surface.segments");
  msg = error_message([&] { make_plate_surface(o, z, 2.0 * z, 1, 1); });
  expect_user_error(msg, "make_plate_surface.edge_v");
  expect_contains(msg, "parallel");
}

// ---------------------------------------------------------------- checks, orientation, motion

TEST(SurfaceChecks, OrientOutwardFlipsAnInvertedSphere) {
  const SurfaceMesh sphere = make_sphere_surface(Eigen::Vector3d(2.0, 0.0, 0.0), 0.5, 3);
  SurfaceMesh inverted = sphere;
  for (auto& tri : inverted.triangles) std::swap(tri[0], tri[1]);
  EXPECT_NEAR(enclosed_volume(inverted), -enclosed_volume(sphere), 1e-15);
  orient_outward(inverted);
  EXPECT_NEAR(enclosed_volume(inverted), enclosed_volume(sphere), 1e-15);
  for (std::size_t t = 0; t < sphere.num_triangles(); ++t) {
    EXPECT_NEAR((triangle_normal(inverted, t) - triangle_normal(sphere, t)).norm(), 0.0, 1e-12);
  }
  SurfaceMesh unchanged = sphere;
  orient_outward(unchanged);
  EXPECT_EQ(unchanged.triangles, sphere.triangles);

  SurfaceMesh mixed = sphere;
  std::swap(mixed.triangles[7][1], mixed.triangles[7][2]);
  const std::string msg = error_message([&] { orient_outward(mixed); });
  expect_user_error(msg, sphere.source);
  expect_contains(msg, "disagree in orientation");
}

TEST(SurfaceChecks, TransformedIsARigidMotion) {
  const SurfaceMesh sphere = make_sphere_surface(Eigen::Vector3d(0.1, 0.2, 0.3), 0.2, 2);
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -1.0, 2.0).normalized()).toRotationMatrix();
  const Eigen::Vector3d center(0.1, 0.2, 0.3), shift(-1.0, 0.5, 2.0);
  const SurfaceMesh moved = transformed(sphere, rot, center, shift);
  ASSERT_EQ(moved.num_points(), sphere.num_points());
  EXPECT_EQ(moved.triangles, sphere.triangles);
  for (Eigen::Index p = 0; p < sphere.points.cols(); ++p) {
    const Eigen::Vector3d expected = rot * (sphere.points.col(p) - center) + center + shift;
    EXPECT_NEAR((moved.points.col(p) - expected).norm(), 0.0, 1e-14);  // |x| ~ 2: ulp 4e-16
    EXPECT_NEAR((moved.points.col(p) - (center + shift)).norm(), 0.2, 1e-14);
  }
  EXPECT_NEAR(surface_area(moved), surface_area(sphere), 1e-14);
  EXPECT_NEAR(enclosed_volume(moved), enclosed_volume(sphere), 1e-15);

  const std::string msg =
      error_message([&] { transformed(sphere, 2.0 * Eigen::Matrix3d::Identity(), center, shift); });
  expect_user_error(msg, "transformed.rotation");
  expect_contains(msg, "not a rotation");
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  expect_contains(error_message([&] { transformed(sphere, mirror, center, shift); }), "det R = -1");
}

TEST(SurfaceChecks, CheckSurfaceNamesTheProblem) {
  const SurfaceMesh plate = make_plate_surface(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                               Eigen::Vector3d::UnitY(), 2, 2);
  const std::string src = "leaflet.stl";
  SurfaceMesh s = plate;
  s.triangles.clear();
  expect_user_error(error_message([&] { check_surface(s, src); }), src);

  s = plate;
  s.triangles[3][1] = 9;
  std::string msg = error_message([&] { check_surface(s, src); });
  expect_user_error(msg, src);
  expect_contains(msg, "triangle 3 refers to vertex 9, outside [0, 9)");

  s = plate;
  s.triangles[2][2] = s.triangles[2][0];
  msg = error_message([&] { check_surface(s, src); });
  expect_user_error(msg, src);
  expect_contains(msg, "triangle 2 is degenerate");

  s = plate;
  s.points.col(3) = 0.5 * (s.points.col(0) + s.points.col(4));  // triangle 1 = (0, 4, 3)
  msg = error_message([&] { check_surface(s, src); });
  expect_user_error(msg, src);
  expect_contains(msg, "triangle 1 has zero area");

  s = plate;
  s.points(1, 5) = std::nan("");
  msg = error_message([&] { check_surface(s, src); });
  expect_user_error(msg, src);
  expect_contains(msg, "vertex 5 has a non-finite coordinate");
}

// ---------------------------------------------------------------- STL

void write_ascii_stl(const SurfaceMesh& s, const std::string& file) {
  std::ofstream out(file);
  out << std::setprecision(17) << "solid test body\n";
  for (std::size_t t = 0; t < s.num_triangles(); ++t) {
    const Eigen::Vector3d n = triangle_normal(s, t);
    out << "  facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n    outer loop\n";
    for (int v = 0; v < 3; ++v) {
      const Eigen::Vector3d x = s.points.col(s.triangles[t][static_cast<std::size_t>(v)]);
      out << "      vertex " << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid test body\n";
}

void put_u32(std::string& bytes, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<char>((v >> (8 * k)) & 0xffu));
}

/// Binary STL with `count` in the header (default: the true triangle count).
void write_binary_stl(const SurfaceMesh& s, const std::string& file, std::int64_t count = -1) {
  std::string bytes = "solid but binary";  // binary headers often start with "solid" too
  bytes.resize(80, ' ');
  put_u32(bytes, static_cast<std::uint32_t>(count >= 0 ? count : s.num_triangles()));
  for (std::size_t t = 0; t < s.num_triangles(); ++t) {
    const Eigen::Vector3d n = triangle_normal(s, t);
    for (int k = 0; k < 3; ++k)
      put_u32(bytes, std::bit_cast<std::uint32_t>(static_cast<float>(n[k])));
    for (int v = 0; v < 3; ++v) {
      for (int k = 0; k < 3; ++k) {
        const double x = s.points(k, s.triangles[t][static_cast<std::size_t>(v)]);
        put_u32(bytes, std::bit_cast<std::uint32_t>(static_cast<float>(x)));
      }
    }
    bytes.append(2, '\0');
  }
  std::ofstream(file, std::ios::binary) << bytes;
}

/// Same triangles in the same order with the same corner positions (to `tol`).
void expect_same_triangles(const SurfaceMesh& read, const SurfaceMesh& ref, double tol) {
  ASSERT_EQ(read.num_triangles(), ref.num_triangles());
  double worst = 0.0;
  for (std::size_t t = 0; t < ref.num_triangles(); ++t) {
    for (std::size_t v = 0; v < 3; ++v) {
      worst = std::max(worst,
                       (read.points.col(read.triangles[t][v]) - ref.points.col(ref.triangles[t][v]))
                           .cwiseAbs()
                           .maxCoeff());
    }
  }
  EXPECT_LE(worst, tol);
}

TEST(SurfaceRead, AsciiStlRoundTripMergesVertices) {
  const TempDir dir;
  const SurfaceMesh sphere = make_sphere_surface(Eigen::Vector3d(0.01, 0.02, -0.03), 0.012, 2);
  const std::string file = dir.file("body.STL");  // extension case does not matter
  write_ascii_stl(sphere, file);
  const SurfaceMesh read = read_surface(file);
  EXPECT_EQ(read.source, file);
  EXPECT_EQ(read.num_points(), sphere.num_points());  // 3 corners per facet merged
  expect_same_triangles(read, sphere, 0.0);           // 17 digits: exact
  EXPECT_TRUE(is_closed(read));
  EXPECT_DOUBLE_EQ(enclosed_volume(read), enclosed_volume(sphere));
}

TEST(SurfaceRead, BinaryStlRoundTripMergesVertices) {
  const TempDir dir;
  const SurfaceMesh cyl = make_cylinder_surface(
      Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.0, 1.0, 1.0), 0.01, 0.03, 16, 2, true);
  const std::string file = dir.file("vessel.stl");
  write_binary_stl(cyl, file);
  const SurfaceMesh read = read_surface(file);
  EXPECT_EQ(read.num_points(), cyl.num_points());
  expect_same_triangles(read, cyl, 1e-9);  // float32 in the file: |x| <= 0.04, eps 6e-8
  EXPECT_TRUE(is_closed(read));
  expect_close("binary STL cylinder volume", enclosed_volume(read), enclosed_volume(cyl), 1e-6);
}

TEST(SurfaceRead, StlErrors) {
  const TempDir dir;
  const SurfaceMesh plate = make_plate_surface(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                               Eigen::Vector3d::UnitY(), 1, 1);

  const std::string empty = dir.file("empty.stl");
  std::ofstream(empty).close();
  std::string msg = error_message([&] { read_surface(empty); });
  expect_user_error(msg, empty);
  expect_contains(msg, "empty");

  const std::string wrong_count = dir.file("wrong_count.stl");
  write_binary_stl(plate, wrong_count, 3);
  msg = error_message([&] { read_surface(wrong_count); });
  expect_user_error(msg, wrong_count);
  expect_contains(msg,
                  "announces 3 triangles, which need 84 + 50 x 3 = 234 bytes, but the file "
                  "has 184");

  const std::string degenerate = dir.file("degenerate.stl");
  SurfaceMesh collapsed = plate;
  collapsed.triangles[1][2] = collapsed.triangles[1][0];  // the same corner twice
  write_ascii_stl(collapsed, degenerate);
  msg = error_message([&] { read_surface(degenerate); });
  expect_user_error(msg, degenerate);
  expect_contains(msg, "triangle 1 is degenerate");

  const std::string collinear = dir.file("collinear.stl");
  std::ofstream(collinear) << "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                              "vertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nendsolid s\n";
  msg = error_message([&] { read_surface(collinear); });
  expect_user_error(msg, collinear);
  expect_contains(msg, "zero area");

  const std::string typo = dir.file("typo.stl");
  std::ofstream(typo) << "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                         "vertex 1 0 0\nvertex 0 1 zero\nendloop\nendfacet\nendsolid s\n";
  msg = error_message([&] { read_surface(typo); });
  expect_user_error(msg, typo + ":6:");
  expect_contains(msg, "'zero' is not a number");

  const std::string quad = dir.file("quad.stl");
  std::ofstream(quad) << "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                         "vertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\n";
  msg = error_message([&] { read_surface(quad); });
  expect_user_error(msg, quad + ":7:");
  expect_contains(msg, "more than 3 vertices");

  const std::string truncated = dir.file("truncated.stl");
  std::ofstream(truncated) << "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";
  msg = error_message([&] { read_surface(truncated); });
  expect_user_error(msg, truncated);
  expect_contains(msg, "ends inside a solid");
}

TEST(SurfaceRead, MissingFileAndUnknownExtension) {
  const TempDir dir;
  const std::string missing = dir.file("nowhere.stl");
  std::string msg = error_message([&] { read_surface(missing); });
  expect_user_error(msg, missing);
  expect_contains(msg, "not found");

  const std::string obj = dir.file("body.obj");
  std::ofstream(obj) << "v 0 0 0\n";
  msg = error_message([&] { read_surface(obj); });
  expect_user_error(msg, obj);
  expect_contains(msg, "unsupported surface file extension '.obj'");
  expect_contains(msg, ".stl");
  expect_contains(msg, ".vtp");
  expect_contains(msg, ".vtu");
  expect_contains(msg, ".msh");
}

// ---------------------------------------------------------------- VTK

TEST(SurfaceWrite, VtpRoundTripWithPointAndCellData) {
  const TempDir dir;
  const SurfaceMesh sphere = make_sphere_surface(Eigen::Vector3d(0.0, 0.0, 0.01), 0.0125, 2);
  SurfaceFields fields;
  fields.point_data["displacement"] = 1e-3 * sphere.points;
  fields.point_data["pressure"] = sphere.points.row(2);
  Eigen::MatrixXd area(1, static_cast<Eigen::Index>(sphere.num_triangles()));
  for (std::size_t t = 0; t < sphere.num_triangles(); ++t) {
    SurfaceMesh one = sphere;
    one.triangles = {sphere.triangles[t]};
    area(0, static_cast<Eigen::Index>(t)) = surface_area(one);
  }
  fields.cell_data["area"] = area;
  const std::string file = dir.file("out/body_0001.vtp");  // the folder is created
  write_surface_vtp(file, sphere, fields);

  // No temporary file is left next to the result.
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("out"))) {
    EXPECT_EQ(e.path().filename().string(), "body_0001.vtp");
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  expect_contains(text, "vtkZLibDataCompressor");
  expect_contains(text, "format=\"appended\"");
  expect_contains(text, "<AppendedData encoding=\"raw\">");

  const SurfaceMesh read = read_surface(file);
  EXPECT_TRUE(read.points == sphere.points);  // doubles, same order
  EXPECT_EQ(read.triangles, sphere.triangles);

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkPolyData* data = reader->GetOutput();
  vtkDataArray* disp = data->GetPointData()->GetArray("displacement");
  vtkDataArray* pressure = data->GetPointData()->GetArray("pressure");
  vtkDataArray* cell_area = data->GetCellData()->GetArray("area");
  ASSERT_NE(disp, nullptr);
  ASSERT_NE(pressure, nullptr);
  ASSERT_NE(cell_area, nullptr);
  EXPECT_EQ(disp->GetNumberOfComponents(), 3);
  EXPECT_EQ(pressure->GetNumberOfComponents(), 1);
  EXPECT_EQ(cell_area->GetNumberOfTuples(), static_cast<vtkIdType>(sphere.num_triangles()));
  for (Eigen::Index p = 0; p < sphere.points.cols(); ++p) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(disp->GetComponent(p, k), 1e-3 * sphere.points(k, p));
    EXPECT_EQ(pressure->GetComponent(p, 0), sphere.points(2, p));
  }
  for (Eigen::Index t = 0; t < area.cols(); ++t)
    EXPECT_EQ(cell_area->GetComponent(t, 0), area(0, t));
}

TEST(SurfaceWrite, VtpWriterErrors) {
  const TempDir dir;
  const SurfaceMesh plate = make_plate_surface(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                               Eigen::Vector3d::UnitY(), 2, 1);
  const std::string file = dir.file("plate.vtp");
  SurfaceFields fields;
  fields.point_data["velocity"] = Eigen::MatrixXd::Zero(3, 5);  // 6 points
  std::string msg = error_message([&] { write_surface_vtp(file, plate, fields); });
  expect_user_error(msg, file);
  expect_contains(msg, "point_data.velocity");
  expect_contains(msg, "5 columns, but the surface has 6 points");

  fields.point_data.clear();
  fields.point_data["strain"] = Eigen::MatrixXd::Zero(2, 6);
  msg = error_message([&] { write_surface_vtp(file, plate, fields); });
  expect_user_error(msg, "point_data.strain");

  fields.point_data.clear();
  fields.cell_data["stress"] = Eigen::MatrixXd::Zero(1, 3);  // 4 triangles
  msg = error_message([&] { write_surface_vtp(file, plate, fields); });
  expect_user_error(msg, "cell_data.stress");
  expect_contains(msg, "3 columns, but the surface has 4 triangles");
  EXPECT_FALSE(std::filesystem::exists(file));

  const std::string blocked = dir.file("a_file");
  std::ofstream(blocked) << "x";
  const std::string under_file = blocked + "/plate.vtp";
  msg = error_message([&] { write_surface_vtp(under_file, plate); });
  expect_user_error(msg, under_file);
}

/// A .vtu of VTK cells: `cells` are point lists, `types` the VTK cell types.
void write_grid(const Eigen::Matrix3Xd& pts, const std::vector<std::vector<vtkIdType>>& cells,
                const std::vector<int>& types, const std::string& file) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (Eigen::Index p = 0; p < pts.cols(); ++p) points->InsertNextPoint(pts.col(p).data());
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    grid->InsertNextCell(types[c], static_cast<vtkIdType>(cells[c].size()), cells[c].data());
  }
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(file.c_str());
  ASSERT_EQ(writer->Write(), 1);
}

TEST(SurfaceRead, VtuOfTrianglesAndQuads) {
  const TempDir dir;
  const SurfaceMesh sphere = make_sphere_surface(Eigen::Vector3d::Zero(), 1.0, 1);
  std::vector<std::vector<vtkIdType>> cells;
  for (const auto& tri : sphere.triangles) cells.push_back({tri[0], tri[1], tri[2]});
  const std::string file = dir.file("sphere.vtu");
  write_grid(sphere.points, cells, std::vector<int>(cells.size(), VTK_TRIANGLE), file);
  const SurfaceMesh read = read_surface(file);
  EXPECT_TRUE(read.points == sphere.points);
  EXPECT_EQ(read.triangles, sphere.triangles);

  // A dart (reflex corner at point 3) plus one unused point: the quad is split along
  // its inner diagonal 1-3 and the unused point is dropped.
  Eigen::Matrix3Xd dart(3, 5);
  dart << 0.0, 2.0, 0.0, 0.5, 9.0,  //
      0.0, 1.0, 2.0, 1.0, 9.0,      //
      0.0, 0.0, 0.0, 0.0, 9.0;
  const std::string quad_file = dir.file("dart.vtu");
  write_grid(dart, {{0, 1, 2, 3}}, {VTK_QUAD}, quad_file);
  const SurfaceMesh quad = read_surface(quad_file);
  EXPECT_EQ(quad.num_points(), 4u);
  EXPECT_EQ(quad.num_triangles(), 2u);
  EXPECT_NEAR(surface_area(quad), 1.5, 1e-15);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR(triangle_normal(quad, t).z(), 1.0, 1e-15);

  const std::string tet_file = dir.file("tet.vtu");
  write_grid(dart, {{0, 1, 2}, {0, 1, 2, 4}}, {VTK_TRIANGLE, VTK_TETRA}, tet_file);
  const std::string msg = error_message([&] { read_surface(tet_file); });
  expect_user_error(msg, tet_file);
  expect_contains(msg, "1 vtkTetra (VTK type 10)");
}

TEST(SurfaceRead, VtpPolygonsAreSplit) {
  const TempDir dir;
  // A unit square (quad) and a regular pentagon of circumradius 1 beside it.
  Eigen::Matrix3Xd pts(3, 9);
  pts.setZero();
  pts.col(0) << 0, 0, 0;
  pts.col(1) << 1, 0, 0;
  pts.col(2) << 1, 1, 0;
  pts.col(3) << 0, 1, 0;
  for (int k = 0; k < 5; ++k) {
    pts.col(4 + k) << 3.0 + std::cos(2 * kPi * k / 5), std::sin(2 * kPi * k / 5), 0.0;
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (Eigen::Index p = 0; p < pts.cols(); ++p) points->InsertNextPoint(pts.col(p).data());
  vtkNew<vtkCellArray> polys;
  const vtkIdType quad[4] = {0, 1, 2, 3};
  const vtkIdType pentagon[5] = {4, 5, 6, 7, 8};
  polys->InsertNextCell(4, quad);
  polys->InsertNextCell(5, pentagon);
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetPolys(polys);
  const std::string file = dir.file("polygons.vtp");
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(data);
  writer->SetFileName(file.c_str());
  ASSERT_EQ(writer->Write(), 1);

  const SurfaceMesh read = read_surface(file);
  EXPECT_EQ(read.num_triangles(), 2u + 3u);
  const double pentagon_area = 2.5 * std::sin(2 * kPi / 5);
  EXPECT_NEAR(surface_area(read), 1.0 + pentagon_area, 1e-14);
}

TEST(SurfaceRead, VtpErrors) {
  const TempDir dir;
  // Hand-written ASCII poly data whose second triangle uses point 5 of 4.
  const std::string bad_index = dir.file("bad_index.vtp");
  std::ofstream(bad_index) << R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <PolyData>
    <Piece NumberOfPoints="4" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="2">
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 1 1 0 0 1 0</DataArray>
      </Points>
      <Polys>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 0 2 5</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">3 6</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
)";
  std::string msg = error_message([&] { read_surface(bad_index); });
  expect_user_error(msg, bad_index);
  expect_contains(msg, "cell 1 refers to point 5, outside [0, 4)");

  const std::string empty = dir.file("empty.vtp");
  std::ofstream(empty).close();
  msg = error_message([&] { read_surface(empty); });
  expect_user_error(msg, empty);
  expect_contains(msg, "not a VTK XML PolyData");

  const std::string truncated = dir.file("truncated.vtp");
  std::ofstream(truncated)
      << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\">\n"
         "  <PolyData>\n    <Piece NumberOfPoints=\"4\"";
  msg = error_message([&] { read_surface(truncated); });
  expect_user_error(msg, truncated);
}

// ---------------------------------------------------------------- gmsh

/// The surface of an a x b x c box meshed by gmsh (OpenCASCADE kernel) up to dimension
/// `dim`, with triangles or (recombined) quadrangles.
void write_gmsh_box_surface(const std::string& file, double a, double b, double c, int dim,
                            bool quads = false) {
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::model::add("box");
  gmsh::model::occ::addBox(0.0, 0.0, 0.0, a, b, c);
  gmsh::model::occ::synchronize();
  gmsh::option::setNumber("Mesh.MeshSizeMax", 0.3 * std::min({a, b, c}));
  gmsh::option::setNumber("Mesh.RecombineAll", quads ? 1 : 0);
  gmsh::model::mesh::generate(dim);
  gmsh::write(file);
  gmsh::finalize();
}

TEST(SurfaceRead, GmshBoxSurface) {
  const TempDir dir;
  const double a = 0.02, b = 0.01, c = 0.015;
  const std::string file = dir.file("box.msh");
  write_gmsh_box_surface(file, a, b, c, 2);
  SurfaceMesh box = read_surface(file);
  EXPECT_GT(box.num_triangles(), 12u);
  EXPECT_TRUE(is_closed(box));  // faces share their edge nodes
  expect_close("gmsh box area", surface_area(box), 2 * (a * b + b * c + c * a), 1e-12);
  orient_outward(box);
  expect_close("gmsh box volume", enclosed_volume(box), a * b * c, 1e-12);

  const std::string quad_file = dir.file("box_quads.msh");
  write_gmsh_box_surface(quad_file, a, b, c, 2, true);
  {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::open(quad_file);
    std::vector<int> types;
    gmsh::model::mesh::getElementTypes(types);
    gmsh::finalize();
    EXPECT_NE(std::find(types.begin(), types.end(), 3), types.end()) << "no 4-node quadrangles";
  }
  SurfaceMesh quads = read_surface(quad_file);
  EXPECT_TRUE(is_closed(quads));
  expect_close("gmsh quad box area", surface_area(quads), 2 * (a * b + b * c + c * a), 1e-12);
  orient_outward(quads);
  expect_close("gmsh quad box volume", enclosed_volume(quads), a * b * c, 1e-12);

  const std::string lines = dir.file("edges.msh");
  write_gmsh_box_surface(lines, a, b, c, 1);
  const std::string msg = error_message([&] { read_surface(lines); });
  expect_user_error(msg, lines);
  expect_contains(msg, "no 3-node triangles or 4-node quadrangles");
  expect_contains(msg, "Line 2 (gmsh type 1)");

  const std::string bad = dir.file("bad.msh");
  std::ofstream(bad) << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\nnot a node block\n";
  expect_user_error(error_message([&] { read_surface(bad); }), bad);
}

}  // namespace
}  // namespace valvesim::mesh
