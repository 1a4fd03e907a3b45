#include "preprocess/verify/preprocess_verification.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "common/core/log.hpp"
#include "common/mesh/checks.hpp"
#include "common/mesh/hex_geometry.hpp"
#include "preprocess/preprocess_stage.hpp"
#include "preprocess/synth/synth_spec.hpp"
#include "preprocess/synth/synthetic_cloud.hpp"
#include "preprocess/synth/valve_anatomy.hpp"
#include "preprocess/verify/surface_distance.hpp"

namespace valvesim::preprocess {

namespace {

// Issue 6, "Verification — valvesim verify preprocess": commissure and nadir landmarks
// within 1.0 mm; annulus diameter within 2 %; the same for 5 random poses.
constexpr const char* kSource = "issue 6: landmarks within 1.0 mm, annulus diameter within 2 %";
constexpr double kLandmarkTolerance = 1.0;  // mm
constexpr double kDiameterTolerance = 0.02;

// Issue 6: fitted leaflet surfaces vs truth: RMS distance <= 0.15 mm, Hausdorff <= 0.6 mm;
// leaflet areas within 3 %.
constexpr const char* kSurfaceSource =
    "issue 6: leaflet fit vs truth RMS <= 0.15 mm, Hausdorff <= 0.6 mm, area within 3 %";

struct SurfaceErrors {
  double rms = 0.0;        ///< worst leaflet: area-weighted RMS distance of the fit to the truth
  double hausdorff = 0.0;  ///< worst leaflet: max of both directed distances
  double area = 0.0;       ///< worst leaflet: relative area error
  double residual = 0.0;   ///< worst leaflet: RMS distance of the points to the fit
  std::string worst_leaflet;
  double root_rms = 0.0, root_max = 0.0;          ///< the lumen fit against the truth
  double root_max_theta = 0.0, root_max_z = 0.0;  ///< where root_max is (frame, deg / mm)
};

struct LandmarkErrors {
  double axis_deg = 0.0;
  double commissure = 0.0;  ///< largest distance of a true commissure to the nearest found one
  double nadir = 0.0;
  double fused_commissure = 0.0;  ///< vestigial commissures of conjoint cusps
  bool has_fused = false;         ///< the valve has any
  double annulus = 0.0;           ///< relative
  double annulus_diameter = 0.0, annulus_truth = 0.0;
  double stj_diameter = 0.0, stj_truth = 0.0;
  long missing = 0;  ///< |found - true| landmarks of either kind
};

PreprocessInput input_from(const synth::ValveAnatomy& anatomy, const synth::SyntheticCloud& cloud,
                           const std::string& id) {
  PreprocessInput input;
  input.id = id;
  input.valve_type = synth::valve_type_name(anatomy.parameters().type);
  for (int k = 0; k < anatomy.num_leaflets(); ++k)
    input.leaflets.push_back(anatomy.leaflet_name(k));
  std::vector<std::vector<Eigen::Vector3d>> by_label(cloud.label_names.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    by_label[static_cast<std::size_t>(cloud.labels[i])].push_back(
        cloud.points.col(static_cast<Eigen::Index>(i)));
  }
  for (std::size_t s = 0; s < by_label.size(); ++s) {
    StructurePoints sp;
    sp.structure = cloud.label_names[s];
    sp.points.resize(3, static_cast<Eigen::Index>(by_label[s].size()));
    for (std::size_t i = 0; i < by_label[s].size(); ++i) {
      sp.points.col(static_cast<Eigen::Index>(i)) = by_label[s][i];
    }
    input.structures.push_back(std::move(sp));
  }
  return input;
}

double worst_match(const std::vector<Eigen::Vector3d>& truth,
                   const std::vector<NamedPoint>& found) {
  double worst = 0.0;
  for (const Eigen::Vector3d& t : truth) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const NamedPoint& f : found) nearest = std::min(nearest, (f.position - t).norm());
    worst = std::max(worst, nearest);
  }
  return worst;
}

struct MeshMeasures {
  double lumen_open = 1.0;  ///< 1 when the lumen is not watertight
  double inverted = 0.0;    ///< hexahedra with a non-positive corner Jacobian
  double min_scaled_jacobian = 0.0;
  double hexahedra = 0.0;
  double lumen_to_fit = 0.0;  ///< largest distance of a root-region lumen vertex to the fit [mm]
  double area_error = 0.0;    ///< largest |quad mid-surface area / patch area - 1|
  double sets_missing = 0.0;  ///< leaflets whose attachment/free-edge/commissure sets are empty
};

struct Measured {
  LandmarkErrors landmarks;
  SurfaceErrors surfaces;
  MeshMeasures meshes;
};

MeshMeasures measure_meshes(const PreprocessResult& result) {
  MeshMeasures m;
  if (!result.meshes) return m;
  const ValveMeshes& v = *result.meshes;
  m.lumen_open = mesh::is_closed(v.lumen) ? 0.0 : 1.0;
  m.hexahedra = static_cast<double>(v.leaflets.num_cells());
  for (std::size_t c = 0; c < v.leaflets.num_cells(); ++c) {
    const auto j = mesh::hex_corner_jacobians(mesh::cell_coordinates(v.leaflets, c));
    if (*std::min_element(j.begin(), j.end()) <= 0.0) m.inverted += 1.0;
  }
  m.min_scaled_jacobian = mesh::min_scaled_jacobian(v.leaflets);
  const RootSurfaceFit& root = *result.root_fit;
  for (std::size_t t = 0; t < v.lumen.num_triangles(); ++t) {
    if (v.lumen_region[t] != 0.0) continue;
    // The triangles' centres: the chord error of the triangulation.
    const auto& tri = v.lumen.triangles[t];
    const Eigen::Vector3d x = result.frame.to_frame(
        (v.lumen.points.col(tri[0]) + v.lumen.points.col(tri[1]) + v.lumen.points.col(tri[2])) /
        3.0);
    const double d = std::hypot(x.x(), x.y()) - root.radius(std::atan2(x.y(), x.x()), x.z());
    m.lumen_to_fit = std::max(m.lumen_to_fit, std::abs(d));
  }
  for (std::size_t k = 0; k < v.leaflet_info.size(); ++k) {
    const double patch = surface_area(result.leaflet_fits[k].surface);
    m.area_error =
        std::max(m.area_error, std::abs(v.leaflet_info[k].midsurface_area / patch - 1.0));
    const std::string& L = v.leaflet_info[k].leaflet;
    for (const char* set : {"attachment-", "free-edge-", "commissures-"}) {
      const auto it = v.leaflets.node_sets.find(set + L);
      if (it == v.leaflets.node_sets.end() || it->second.empty()) m.sets_missing += 1.0;
    }
  }
  return m;
}

Measured measure(const std::filesystem::path& spec_file, long seed, bool make_meshes = false) {
  const synth::SynthSpec spec = synth::read_synth_spec(spec_file, {{"seed", std::to_string(seed)}});
  const synth::ValveAnatomy anatomy(spec.anatomy);
  const synth::SyntheticCloud cloud = synth::make_synthetic_cloud(anatomy, spec.cloud);
  const PreprocessInput input = input_from(anatomy, cloud, spec.id);
  const PreprocessResult result = run_preprocess(input, {}, make_meshes);
  const ValveFrame& f = result.frame;

  std::vector<Eigen::Vector3d> commissures, nadirs, fused;
  Eigen::Vector3d stj = Eigen::Vector3d::Zero();
  for (const synth::Landmark& l : anatomy.landmarks()) {
    const Eigen::Vector3d x = cloud.pose.apply(l.position);
    if (l.name.rfind("commissure-", 0) == 0) commissures.push_back(x);
    if (l.name.rfind("fused-commissure-", 0) == 0) fused.push_back(x);
    if (l.name.rfind("nadir-", 0) == 0) nadirs.push_back(x);
    if (l.name == "stj-centre") stj = x;
  }
  for (const Eigen::Vector3d& c : cloud.patch_centres) {
    const Eigen::Vector3d x = f.to_frame(c);
    log::info("verify preprocess: missing patch centred at ({:.2f} {:.2f} {:.2f}) in the frame",
              x.x(), x.y(), x.z());
  }
  // The fitted leaflet patches against the true mid-surfaces (patient frame).
  Measured measured;
  measured.meshes = measure_meshes(result);
  SurfaceErrors& se = measured.surfaces;
  for (std::size_t k = 0; k < result.leaflet_fits.size(); ++k) {
    const LeafletSurfaceFit& fit = result.leaflet_fits[k];
    const auto to_patient = [&](const Eigen::Vector3d& x) { return f.from_frame(x); };
    mesh::SurfaceMesh truth = anatomy.leaflet_mesh(static_cast<int>(k), 200, 100).surface;
    for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
      truth.points.col(i) = cloud.pose.apply(truth.points.col(i));
    }
    const SurfaceDistance to_truth(truth);
    const SurfaceDistance to_fit(triangulate(fit.surface, 200, 100, to_patient));
    double sum = 0.0, weight = 0.0, worst = 0.0;
    std::string worst_where;
    const int n = 120;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n / 2; ++j) {
        const double u = (i + 0.5) / n, v = (j + 0.5) / (n / 2);
        Eigen::Vector3d x, su, sv;
        fit.surface.derivatives(u, v, x, su, sv);
        const double w = su.cross(sv).norm();
        const double d = to_truth(to_patient(x));
        sum += w * d * d;
        weight += w;
        if (d > worst) {
          worst = d;
          const Eigen::Vector3d a = x, b = f.to_frame(to_truth.closest(to_patient(x)));
          worst_where = fmt::format(
              "fit (u, v) = ({:.3f}, {:.3f}): fit ({:.2f} {:.2f} {:.2f}), "
              "truth ({:.2f} {:.2f} {:.2f}) in the frame",
              u, v, a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
        }
      }
    }
    const synth::LeafletMesh truth_uv = anatomy.leaflet_mesh(static_cast<int>(k), 200, 100);
    for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
      const double d = to_fit(truth.points.col(i));
      if (d > worst) {
        worst = d;
        const Eigen::Vector3d t = f.to_frame(truth.points.col(i)),
                              c = f.to_frame(to_fit.closest(truth.points.col(i)));
        worst_where = fmt::format(
            "truth (u, v) = ({:.3f}, {:.3f}): truth ({:.2f} {:.2f} {:.2f}), fit ({:.2f} {:.2f} "
            "{:.2f}) in the frame",
            truth_uv.uv(0, i), truth_uv.uv(1, i), t.x(), t.y(), t.z(), c.x(), c.y(), c.z());
      }
    }
    const double rms = std::sqrt(sum / weight);
    const double truth_area = mesh::surface_area(truth);
    const double area = std::abs(surface_area(fit.surface) - truth_area) / truth_area;
    log::info(
        "verify preprocess: leaflet {}: fit vs truth RMS {:.3f} mm, Hausdorff {:.3f} mm (at "
        "{}), area {:.1f} / {:.1f} mm^2, residual RMS {:.3f} mm",
        fit.leaflet, rms, worst, worst_where, surface_area(fit.surface), truth_area,
        fit.rms_residual);
    if (rms > se.rms) {
      se.rms = rms;
      se.worst_leaflet = fit.leaflet;
    }
    se.hausdorff = std::max(se.hausdorff, worst);
    se.area = std::max(se.area, area);
    se.residual = std::max(se.residual, fit.rms_residual);
  }

  // The root lumen against the true one, over the fit's height range less 1 mm at each end.
  se.root_rms = se.root_max = 0.0;
  if (result.root_fit) {
    mesh::SurfaceMesh truth = anatomy.root_mesh(360, 160).surface;
    for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
      truth.points.col(i) = cloud.pose.apply(truth.points.col(i));
    }
    const SurfaceDistance to_truth(truth);
    const RootSurfaceFit& root = *result.root_fit;
    double sum = 0.0;
    int n = 0;
    for (int i = 0; i < 180; ++i) {
      for (int j = 0; j <= 60; ++j) {
        const double z = root.z_min() + 1.0 + (root.z_max() - root.z_min() - 2.0) * j / 60.0;
        const double d = to_truth(f.from_frame(root.point(2 * std::numbers::pi * i / 180, z)));
        sum += d * d;
        if (d > se.root_max) {
          se.root_max = d;
          se.root_max_theta = 360.0 * i / 180;
          se.root_max_z = z;
        }
        ++n;
      }
    }
    se.root_rms = std::sqrt(sum / n);
    log::info(
        "verify preprocess: root: fit vs truth RMS {:.3f} mm, max {:.3f} mm (at {:.0f} deg, z "
        "{:.1f} mm in the frame; fit z {:.1f} to {:.1f} mm)",
        se.root_rms, se.root_max, se.root_max_theta, se.root_max_z, root.z_min(), root.z_max());
  }

  LandmarkErrors& e = measured.landmarks;
  const Eigen::Vector3d axis = cloud.pose.rotation.col(2);
  e.axis_deg = std::acos(std::clamp(f.axis.dot(axis), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  e.commissure = worst_match(commissures, f.commissures);
  e.nadir = worst_match(nadirs, f.nadirs);
  e.has_fused = !fused.empty();
  e.fused_commissure = e.has_fused ? worst_match(fused, f.fused_commissures) : 0.0;
  e.missing =
      std::labs(static_cast<long>(commissures.size()) - static_cast<long>(f.commissures.size())) +
      std::labs(static_cast<long>(nadirs.size()) - static_cast<long>(f.nadirs.size())) +
      std::labs(static_cast<long>(fused.size()) - static_cast<long>(f.fused_commissures.size()));
  e.annulus_truth = 2.0 * anatomy.annulus_radius();
  e.annulus_diameter = f.annulus_diameter;
  e.annulus = std::abs(f.annulus_diameter - e.annulus_truth) / e.annulus_truth;
  e.stj_truth = 2.0 * anatomy.stj_radius();
  e.stj_diameter = f.stj_diameter;
  log::info(
      "verify preprocess: {} seed {}: axis {:.3f} deg, commissures {:.3f} mm, nadirs {:.3f} "
      "mm, vestigial commissures {:.3f} mm, annulus {:.3f} / {:.3f} mm, {} landmarks missing or "
      "extra, STJ centre off by {:.2f} mm "
      "(NaN: not found)",
      spec_file.filename().string(), seed, e.axis_deg, e.commissure, e.nadir, e.fused_commissure,
      e.annulus_diameter, e.annulus_truth, e.missing, (f.stj_centre - stj).norm());
  return measured;
}

void add_records(std::vector<VerificationRecord>& out, const std::string& name,
                 const std::string& what, const LandmarkErrors& e) {
  out.push_back(at_most(name, what + "commissures: largest error [mm]", e.commissure,
                        kLandmarkTolerance, kSource));
  out.push_back(
      at_most(name, what + "nadirs: largest error [mm]", e.nadir, kLandmarkTolerance, kSource));
  if (e.has_fused) {
    out.push_back(at_most(name, what + "vestigial commissures: largest error [mm]",
                          e.fused_commissure, kLandmarkTolerance, kSource));
  }
  out.push_back(make_record(name, what + "annulus diameter [mm]", e.annulus_diameter,
                            e.annulus_truth, kDiameterTolerance, kSource));
  out.push_back(at_most(name, what + "landmarks missing or extra", static_cast<double>(e.missing),
                        0.0, "issue 6: every commissure (vestigial ones too) and nadir found"));
  out.push_back(informational(name, what + "flow axis error [deg]", e.axis_deg, 0.0, kSource));
  out.push_back(informational(name, what + "STJ diameter [mm]", e.stj_diameter, e.stj_truth,
                              "truth: 2 r_STJ"));
}

void add_surface_records(std::vector<VerificationRecord>& out, const std::string& name,
                         const std::string& what, const SurfaceErrors& e) {
  out.push_back(at_most(name, what + "leaflet fit vs truth, RMS [mm] (worst leaflet)", e.rms, 0.15,
                        kSurfaceSource));
  out.push_back(at_most(name, what + "leaflet fit vs truth, Hausdorff [mm]", e.hausdorff, 0.6,
                        kSurfaceSource));
  out.push_back(at_most(name, what + "leaflet area, relative error", e.area, 0.03, kSurfaceSource));
  out.push_back(
      informational(name, what + "points to fit, RMS [mm]", e.residual, 0.0, kSurfaceSource));
}

}  // namespace

std::vector<std::string> preprocess_verification_cases() {
  return {"landmarks-tav", "landmarks-bav", "landmarks-bhv", "landmarks-poses", "root-tav",
          "root-bav",      "root-bhv",      "surfaces-tav",  "surfaces-bav",    "surfaces-bhv",
          "meshes-tav",    "meshes-bav",    "meshes-bhv",    "surfaces-poses"};
}

std::vector<VerificationRecord> run_preprocess_verification(const VerifyOptions& options) {
  const std::filesystem::path dir = std::filesystem::path(options.data_dir) / "preprocess";
  std::vector<VerificationCase> cases;
  for (const char* type : {"tav", "bav", "bhv"}) {
    cases.emplace_back(std::string("landmarks-") + type, [dir, type] {
      std::vector<VerificationRecord> out;
      add_records(out, std::string("landmarks-") + type, "",
                  measure(dir / (std::string(type) + ".yaml"), 1).landmarks);
      return out;
    });
  }
  for (const char* type : {"tav", "bav", "bhv"}) {
    cases.emplace_back(std::string("root-") + type, [dir, type] {
      std::vector<VerificationRecord> out;
      const SurfaceErrors e = measure(dir / (std::string(type) + ".yaml"), 1).surfaces;
      const std::string name = std::string("root-") + type;
      out.push_back(at_most(name, "root lumen fit vs truth, RMS [mm]", e.root_rms, 0.15,
                            "issue 6: root lumen vs truth RMS <= 0.15 mm"));
      out.push_back(informational(name, "root lumen fit vs truth, largest distance [mm]",
                                  e.root_max, 0.0, "issue 6"));
      return out;
    });
  }
  for (const char* type : {"tav", "bav", "bhv"}) {
    cases.emplace_back(std::string("surfaces-") + type, [dir, type] {
      std::vector<VerificationRecord> out;
      add_surface_records(out, std::string("surfaces-") + type, "",
                          measure(dir / (std::string(type) + ".yaml"), 1).surfaces);
      return out;
    });
  }
  for (const char* type : {"tav", "bav", "bhv"}) {
    cases.emplace_back(std::string("meshes-") + type, [dir, type] {
      std::vector<VerificationRecord> out;
      const MeshMeasures m = measure(dir / (std::string(type) + ".yaml"), 1, true).meshes;
      const std::string name = std::string("meshes-") + type;
      const char* src = "issue 6: watertight root surface, no inverted hexahedra";
      out.push_back(at_most(name, "lumen not watertight (1 = open)", m.lumen_open, 0.0, src));
      out.push_back(at_most(name, "inverted hexahedra", m.inverted, 0.0, src));
      out.push_back(at_most(name, "leaflets without attachment/free-edge/commissure sets",
                            m.sets_missing, 0.0, "issue 6: node sets per leaflet"));
      out.push_back(informational(name, "leaflet hexahedra", m.hexahedra, 0.0, "issue 6"));
      out.push_back(informational(name, "minimum scaled Jacobian", m.min_scaled_jacobian, 1.0,
                                  "issue 6: reported; 1 = rectangular"));
      out.push_back(informational(name, "lumen triangle centres off the root fit, largest [mm]",
                                  m.lumen_to_fit, 0.0, "issue 6"));
      out.push_back(informational(name, "quad mid-surface vs patch area, relative", m.area_error,
                                  0.0, "issue 6"));
      return out;
    });
  }
  cases.emplace_back("surfaces-poses", [dir] {
    // The leaflet and root fits of the same five more poses per type: the worst of each.
    std::vector<VerificationRecord> out;
    for (const char* type : {"tav", "bav", "bhv"}) {
      SurfaceErrors worst;
      worst.root_rms = 0.0;
      for (long seed = 2; seed <= 6; ++seed) {
        const SurfaceErrors e = measure(dir / (std::string(type) + ".yaml"), seed).surfaces;
        worst.rms = std::max(worst.rms, e.rms);
        worst.hausdorff = std::max(worst.hausdorff, e.hausdorff);
        worst.area = std::max(worst.area, e.area);
        worst.residual = std::max(worst.residual, e.residual);
        worst.root_rms = std::max(worst.root_rms, e.root_rms);
      }
      const std::string what = std::string(type) + ", worst of 5 poses: ";
      add_surface_records(out, "surfaces-poses", what, worst);
      out.push_back(at_most("surfaces-poses", what + "root lumen fit vs truth, RMS [mm]",
                            worst.root_rms, 0.15, "issue 6: root lumen vs truth RMS <= 0.15 mm"));
    }
    return out;
  });
  cases.emplace_back("landmarks-poses", [dir] {
    // Five more random poses (and noise draws) per valve type: the worst of each measure.
    std::vector<VerificationRecord> out;
    for (const char* type : {"tav", "bav", "bhv"}) {
      LandmarkErrors worst;
      for (long seed = 2; seed <= 6; ++seed) {
        const LandmarkErrors e = measure(dir / (std::string(type) + ".yaml"), seed).landmarks;
        worst.axis_deg = std::max(worst.axis_deg, e.axis_deg);
        worst.commissure = std::max(worst.commissure, e.commissure);
        worst.fused_commissure = std::max(worst.fused_commissure, e.fused_commissure);
        worst.has_fused = worst.has_fused || e.has_fused;
        worst.nadir = std::max(worst.nadir, e.nadir);
        worst.missing = std::max(worst.missing, e.missing);
        if (e.annulus >= worst.annulus) {
          worst.annulus = e.annulus;
          worst.annulus_diameter = e.annulus_diameter;
          worst.annulus_truth = e.annulus_truth;
        }
        // The worst STJ: a missing one (NaN) beats any measured one.
        const bool have = worst.stj_truth > 0.0;
        const bool worst_missing = have && std::isnan(worst.stj_diameter);
        const double this_error = std::abs(e.stj_diameter - e.stj_truth);
        if (!have ||
            (!worst_missing && (std::isnan(this_error) ||
                                this_error >= std::abs(worst.stj_diameter - worst.stj_truth)))) {
          worst.stj_diameter = e.stj_diameter;
          worst.stj_truth = e.stj_truth;
        }
      }
      add_records(out, "landmarks-poses", std::string(type) + ", worst of 5 poses: ", worst);
    }
    return out;
  });
  return run_verification_cases("preprocess", cases, options);
}

}  // namespace valvesim::preprocess
