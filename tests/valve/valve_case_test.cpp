// The solve stage's set-up (solver/valve/valve_case.hpp): the geometry's mapping into the
// valve frame, and the generated case, on a geometry with known answers: a straight lumen
// and a leaflet-like plate placed in the patient frame by a known rotation and offset.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "common/core/error.hpp"
#include "common/mesh/generators.hpp"
#include "common/mesh/write_mesh.hpp"
#include "solver/valve/valve_case.hpp"

namespace fs = std::filesystem;
using namespace valvesim;

namespace {

// Valve frame -> patient frame: a rotation about a skew axis, and an offset [mm].
Eigen::Matrix3d pose() {
  return Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
}
const Eigen::Vector3d kCentre(31.0, -12.0, 104.0);

Eigen::Vector3d to_patient_mm(const Eigen::Vector3d& valve_m) {
  return pose() * (valve_m * 1e3) + kCentre;
}

// In the valve frame [m]: a lumen of radius 12 mm from z = -30 to 80 mm (closed, caps), and a
// 10 x 4 mm plate of 0.4 mm in the plane x = 0 from z = 0 to 10 mm, its nodes at y = -2 mm
// as the attachment; the fibres along z.
struct Truth {
  mesh::SurfaceMesh lumen;
  mesh::VolumeMesh plate;
};

Truth truth() {
  Truth t;
  t.lumen = mesh::make_cylinder_surface({0, 0, -0.03}, {0, 0, 1}, 0.012, 0.11, 64, 40, true);
  mesh::PlateSpec spec;
  spec.Lx = 0.010;
  spec.Ly = 0.004;
  spec.thickness = 0.0004;
  spec.nx = 10;
  spec.ny = 4;
  t.plate = mesh::make_plate(spec);
  // Plate in the xy-plane -> (x, y, z) to (-z, y - 2 mm, x): a proper rotation, normal -x.
  for (Eigen::Index k = 0; k < t.plate.points.cols(); ++k) {
    const Eigen::Vector3d p = t.plate.points.col(k);
    t.plate.points.col(k) = Eigen::Vector3d(-p.z(), p.y() - 0.002, p.x());
  }
  t.plate.node_sets["attachment"] = t.plate.node_sets.at("ymin");
  t.plate.fibres.assign(t.plate.num_cells(), Eigen::Vector3d(0, 0, 1));
  return t;
}

// Writes the geometry/ folder the preprocess stage would write (the files solve reads).
fs::path write_geometry(const Truth& t) {
  const fs::path dir = fs::temp_directory_path() / "valvesim-valve-case-test" / "geometry";
  fs::remove_all(dir.parent_path());
  fs::create_directories(dir);
  mesh::SurfaceMesh lumen = t.lumen;
  for (Eigen::Index k = 0; k < lumen.points.cols(); ++k) {
    lumen.points.col(k) = to_patient_mm(t.lumen.points.col(k));
  }
  mesh::write_surface_vtp((dir / "lumen.vtp").string(), lumen);
  mesh::VolumeMesh plate = t.plate;
  for (Eigen::Index k = 0; k < plate.points.cols(); ++k) {
    plate.points.col(k) = to_patient_mm(t.plate.points.col(k));
  }
  for (Eigen::Vector3d& f : plate.fibres) f = pose() * f;
  mesh::write_vtu_mesh((dir / "leaflets.vtu").string(), plate);
  const Eigen::Vector3d axis = pose().col(2), x_axis = pose().col(0);
  std::ofstream f(dir / "frame.yaml");
  f.precision(17);
  f << "id: test-1\nvalve_type: tav\nunit: mm\n"
    << "axis: [" << axis.x() << ", " << axis.y() << ", " << axis.z() << "]\n"
    << "x_axis: [" << x_axis.x() << ", " << x_axis.y() << ", " << x_axis.z() << "]\n"
    << "annulus:\n  centre: [" << kCentre.x() << ", " << kCentre.y() << ", " << kCentre.z()
    << "]\n  diameter: 24\n";
  return dir;
}

}  // namespace

TEST(ValveCase, GeometryIsMappedIntoTheValveFrameInMetres) {
  const Truth t = truth();
  const valve::ValveGeometry g = valve::read_valve_geometry(write_geometry(t));
  EXPECT_EQ(g.id, "test-1");
  EXPECT_NEAR(g.annulus_diameter, 0.024, 1e-15);
  ASSERT_EQ(g.leaflets.num_nodes(), t.plate.num_nodes());
  // The files hold 10 significant digits of mm: 1e-9 m.
  EXPECT_LT((g.leaflets.points - t.plate.points).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(g.lumen.num_points(), t.lumen.num_points());
  EXPECT_LT((g.lumen.points - t.lumen.points).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(g.leaflets.fibres.size(), t.plate.num_cells());
  EXPECT_LT((g.leaflets.fibres[3] - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9);
  EXPECT_EQ(g.leaflets.node_sets.at("attachment"), t.plate.node_sets.at("ymin"));
  EXPECT_GT(mesh::enclosed_volume(g.lumen), 0.0);  // outward
}

TEST(ValveCase, CaseCoversTheLumenAndResolvesTheLeaflets) {
  const Truth t = truth();
  valve::ValveGeometry g;
  g.id = "test-1";
  g.valve_type = "tav";
  g.annulus_diameter = 0.024;
  g.lumen = t.lumen;
  g.leaflets = t.plate;
  valve::ValveCaseSettings s;
  const valve::ValveCase c = valve::make_valve_case(g, s);
  const valve::ValveCaseSummary& sum = c.summary;
  const double h = 1e-3;  // preview spacing
  // z faces 3 cells inside the caps at -30 and 80 mm.
  EXPECT_NEAR(sum.z[0], -0.027, 1e-12);
  EXPECT_NEAR(sum.z[1], 0.077, 1e-12);
  // Across: the lumen's 24 mm (its 64-gon's extent) plus 3 cells each side, whole cells.
  EXPECT_EQ(sum.cells[0], 30);
  EXPECT_EQ(sum.cells[1], 30);
  EXPECT_NEAR(sum.x[1] - sum.x[0], 30 * h, 1e-12);
  EXPECT_NEAR(sum.lumen_max_radius, 0.012, 1e-12);
  // Uniform cells from 2 mm below the leaflet (z = 0) to half a diameter above it (10 mm).
  EXPECT_NEAR(sum.core_z[0], -0.002, 1e-12);
  EXPECT_NEAR(sum.core_z[1], 0.022, 1e-12);
  EXPECT_EQ(sum.solid_cells, 40u);

  const YAML::Node root = YAML::Load(c.text);
  const YAML::Node fluid = root["fluid"];
  EXPECT_EQ(fluid["grid"]["x"]["cells"].as<int>(), 30);
  EXPECT_DOUBLE_EQ(fluid["grid"]["z"]["spacing"].as<double>(), h);
  EXPECT_EQ(fluid["boundaries"]["zmin"]["type"].as<std::string>(), "pressure");
  // Inertance of the straight lumen between the z faces, rho L / (pi r^2), with r the mean
  // distance of the 64-gon's vertices (its circumradius 12 mm).
  const double inertance = 1060 * 0.104 / (M_PI * 0.012 * 0.012);
  EXPECT_NEAR(sum.inertance / inertance, 1.0, 1e-9);
  EXPECT_NEAR(sum.annulus_area, M_PI * 0.012 * 0.012, 1e-15);
  // p = ramp (I Qp pi/Ts cos(pi t/Ts) + rho/2 (Qp/A)^2 sin^2(pi t/Ts)), Qp 450 ml/s, Ts 0.3 s.
  const double a = inertance * 4.5e-4 * M_PI / 0.3;
  const double b = 0.5 * 1060 * std::pow(4.5e-4 / (M_PI * 0.012 * 0.012), 2);
  EXPECT_EQ(fluid["boundaries"]["zmin"]["pressure"].as<std::string>(),
            fmt::format("sin(pi*min(t, 0.005)/(2*0.005))^2*({:.10g}*cos({:.10g}*t) + "
                        "{:.10g}*sin({:.10g}*t)^2)",
                        a, M_PI / 0.3, b, M_PI / 0.3));
  EXPECT_NEAR(a, 1148.3, 0.1);  // 8.6 mmHg accelerate the column at t = 0
  EXPECT_EQ(fluid["boundaries"]["zmax"]["pressure"].as<std::string>(), "0");
  EXPECT_EQ(fluid["bodies"][0]["kind"].as<std::string>(), "lumen");
  EXPECT_EQ(fluid["bodies"][1]["surface"]["type"].as<std::string>(), "solid");
  EXPECT_EQ(fluid["output"]["probes"].size(), 4u);
  EXPECT_EQ(root["solid"]["materials"][0]["type"].as<std::string>(), "neo_hooke");
  EXPECT_EQ(root["solid"]["constraints"][0]["nodes"].as<std::string>(), "attachment");
  EXPECT_EQ(root["coupling"]["accelerator"]["method"].as<std::string>(), "iqn-ils");
  EXPECT_DOUBLE_EQ(root["coupling"]["tolerance"].as<double>(), 1e-3);
  // The added mass of the numerical thickness (2 cells); pressure fits without the wall
  // momentum condition (docs/solve.md, "Status").
  EXPECT_DOUBLE_EQ(root["coupling"]["added_mass_length"].as<double>(), 2 * h);
  EXPECT_FALSE(root["coupling"]["traction"]["wall_pressure_gradient"].as<bool>());
  // Gaps of up to two cells between the leaflets closed (docs/solve.md, "Status").
  EXPECT_EQ(fluid["solver"]["immersed"]["close_gaps"].as<int>(), 2);
  EXPECT_EQ(fluid["solver"]["poisson"]["max_iterations"].as<int>(), 2000);
}

TEST(ValveCase, FungMaterialTakesTheMeshFibres) {
  const Truth t = truth();
  valve::ValveGeometry g;
  g.annulus_diameter = 0.024;
  g.lumen = t.lumen;
  g.leaflets = t.plate;
  valve::ValveCaseSettings s;
  s.material.type = "fung";
  s.material.c = 5e3;
  s.material.bulk_modulus = 5e5;
  s.material.fung_coefficients = {{"E11E11", 60}, {"E13E13", 10}};
  s.inlet_pressure = "1000*t";  // a user's waveform replaces the flow-equivalent one
  const YAML::Node root = YAML::Load(valve::make_valve_case(g, s).text);
  const YAML::Node m = root["solid"]["materials"][0];
  EXPECT_EQ(root["fluid"]["boundaries"]["zmin"]["pressure"].as<std::string>(), "1000*t");
  EXPECT_EQ(m["type"].as<std::string>(), "fung");
  EXPECT_DOUBLE_EQ(m["E11E11"].as<double>(), 60);
  EXPECT_EQ(root["solid"]["sections"][0]["fibre"]["rule"].as<std::string>(), "mesh");
}

TEST(ValveCase, ErrorsNameTheCauseAndTheFix) {
  EXPECT_THROW(
      {
        try {
          valve::fidelity_preset("ultra");
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("preview, standard, fine"), std::string::npos);
          throw;
        }
      },
      Error);
  const fs::path empty = fs::temp_directory_path() / "valvesim-valve-case-empty";
  fs::create_directories(empty);
  try {
    valve::read_valve_geometry(empty);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("valvesim preprocess"), std::string::npos) << e.what();
  }
  // A lumen that ends at the leaflets leaves no room for the grid.
  const Truth t = truth();
  valve::ValveGeometry g;
  g.annulus_diameter = 0.024;
  g.lumen = mesh::make_cylinder_surface({0, 0, 0.001}, {0, 0, 1}, 0.012, 0.05, 32, 10, true);
  g.leaflets = t.plate;
  try {
    valve::make_valve_case(g, {});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inlet_extension"), std::string::npos) << e.what();
  }
}

// Three closed leaflets in top view, the valve axis at the origin: leaflet k covers the
// 120-degree sector about the angle theta_k = 90 + 120 k degrees, its attachment (v = 0) on
// the arc of radius R from commissure c1 to c2, its free edge (v = 1) the two radii
// c1 -> centre -> c2, where it meets its neighbours (the coaptation lines). One layer of
// hexahedra 0.4 mm thick, the thickness along z.
mesh::VolumeMesh closed_trileaflet(double R) {
  mesh::VolumeMesh out;
  out.points.resize(3, 0);
  for (int k = 0; k < 3; ++k) {
    mesh::PlateSpec spec;
    spec.Lx = 1.0;
    spec.Ly = 1.0;
    spec.thickness = 0.0004;
    spec.nx = 12;
    spec.ny = 6;
    mesh::VolumeMesh p = mesh::make_plate(spec);
    const double theta = (90.0 + 120.0 * k) * std::numbers::pi / 180.0;
    const double half = 60.0 * std::numbers::pi / 180.0;
    for (Eigen::Index i = 0; i < p.points.cols(); ++i) {
      const double u = p.points(0, i), v = p.points(1, i);
      const double a = theta - half + 2 * half * u;
      const Eigen::Vector2d arc = R * Eigen::Vector2d(std::cos(a), std::sin(a));
      const Eigen::Vector2d c1 =
          R * Eigen::Vector2d(std::cos(theta - half), std::sin(theta - half));
      const Eigen::Vector2d c2 =
          R * Eigen::Vector2d(std::cos(theta + half), std::sin(theta + half));
      const Eigen::Vector2d edge =
          u < 0.5 ? Eigen::Vector2d((1 - 2 * u) * c1) : Eigen::Vector2d((2 * u - 1) * c2);
      p.points.col(i).head<2>() = (1 - v) * arc + v * edge;
      p.points(2, i) += 0.01;
    }
    const auto base = static_cast<std::int32_t>(out.points.cols());
    const auto cell_base = static_cast<std::int32_t>(out.hexes.size());
    out.points.conservativeResize(3, base + p.points.cols());
    out.points.rightCols(p.points.cols()) = p.points;
    const std::string L = std::to_string(k);
    for (std::size_t c = 0; c < p.hexes.size(); ++c) {
      auto hex = p.hexes[c];
      for (auto& v : hex) v += base;
      out.hexes.push_back(hex);
      out.cell_sets["leaflet-" + L].push_back(cell_base + static_cast<std::int32_t>(c));
      out.fibres.push_back(Eigen::Vector3d(1, 0, 0));
    }
    for (std::int32_t v : p.node_sets.at("ymin"))
      out.node_sets["attachment-" + L].push_back(base + v);
  }
  return out;
}

// solve.initial_gap (docs/solve.md): the closed leaflets' free edges move back from the axis
// along each leaflet's direction by gap * d / d_max, d the distance to the attachment. By
// construction here d = R - |x| on the free edge, so the free edges' centres (all at the
// axis) move to gap * e_k, the nearest node is gap from the axis, and two neighbours' free
// edges, coincident before, are sqrt(3) gap (1 - |x| / R) apart (|e_k - e_j| = sqrt(3)).
TEST(ValveCase, InitialGapOpensTheFreeEdgesAndKeepsTheAttachment) {
  const double R = 0.012, gap = 0.003;
  const mesh::VolumeMesh closed = closed_trileaflet(R);
  mesh::VolumeMesh open = closed;
  EXPECT_EQ(valve::open_free_edges(open, gap), 3);
  for (int k = 0; k < 3; ++k) {
    for (std::int32_t a : closed.node_sets.at("attachment-" + std::to_string(k))) {
      EXPECT_EQ(open.points.col(a), closed.points.col(a));
    }
  }
  double clearance = 1e9;
  for (Eigen::Index i = 0; i < open.points.cols(); ++i) {
    clearance = std::min(clearance, open.points.col(i).head<2>().norm());
  }
  EXPECT_NEAR(clearance, gap, 1e-12);
  // Pairs of nodes coincident before on a coaptation line (not at the commissure): apart by
  // sqrt(3) gap (1 - r / R) now.
  int pairs = 0;
  for (Eigen::Index i = 0; i < closed.points.cols(); ++i) {
    for (Eigen::Index j = i + 1; j < closed.points.cols(); ++j) {
      if ((closed.points.col(i) - closed.points.col(j)).norm() > 1e-12) continue;
      const double r = closed.points.col(i).head<2>().norm();
      if (r > 0.99 * R) continue;  // commissure corners: attachment
      if (r < 1e-9) continue;      // the three centres: checked by the clearance
      EXPECT_NEAR((open.points.col(i) - open.points.col(j)).norm(),
                  std::sqrt(3.0) * gap * (1 - r / R), 1e-9)
          << "at r = " << r;
      ++pairs;
    }
  }
  EXPECT_GE(pairs, 2 * 3 * 5);  // 5 interior nodes per coaptation line, both faces
  for (const Eigen::Vector3d& f : open.fibres) EXPECT_NEAR(f.norm(), 1.0, 1e-12);

  mesh::VolumeMesh same = closed;
  EXPECT_EQ(valve::open_free_edges(same, 0.0), 0);
  EXPECT_EQ(same.points, closed.points);
  mesh::VolumeMesh broken = closed;
  broken.node_sets.erase("attachment-1");
  try {
    valve::open_free_edges(broken, gap);
    FAIL() << "a leaflet without its attachment set was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("attachment-1"), std::string::npos) << e.what();
  }
}
