#pragma once
// valvesim::preprocess — a leaflet's mid-surface as a cubic B-spline patch fitted to its
// cleaned points by regularised least squares (issue 6), in the valve frame (mm).
//
// Parametrisation by the leaflet's attachment line and free edge, as the closed leaflet
// lies between them: u runs from one commissure (u = 0) to the other, v from the attachment
// line (v = 0) to the free edge (v = 1). Each point gets its first (u, v) by inverting, in
// top view, the ruled map (1 - v) A(u) + v F(u) between the attachment line A found by the
// valve frame and the free edge F (in top view: straight from a commissure to the
// coaptation point and on to the other commissure). Then, `iterations` times:
//  - the patch (10 control points per 120 deg of span along u, 6 along v) is fitted: its
//    control points minimise
//        sum_k |S(u_k, v_k) - x_k|^2 + lambda N sum |second differences of the control net|^2
//    with the columns u = 0 and u = 1 each collapsed to one point (the commissures, fitted
//    too: the patch is a lune with its corners at the commissures);
//  - each point's (u, v) is corrected to its closest point on the patch (Gauss-Newton).
// Reports the residuals (point to patch) of the last fit.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "common/mesh/surface_mesh.hpp"
#include "preprocess/fit/bspline_surface.hpp"
#include "preprocess/frame/valve_frame.hpp"

namespace valvesim::preprocess {

struct LeafletFitParameters {
  /// Control points along the free edge per 120 deg of the leaflet's span between its
  /// commissures (10 for a tricuspid leaflet, 17 for a 200-deg conjoint cusp).
  double control_u_per_120_deg = 10.0;
  int control_v = 6;        ///< control points from the wall to the free edge
  double smoothing = 1e-4;  ///< lambda: weight of the control net's second differences
  int iterations = 4;       ///< fit / parameter-correction rounds
  /// How far short of the coaptation line the free edge's mid-surface ends: half the
  /// thickness of closed leaflets in contact (native ~0.41 mm, pericardial ~0.4 mm;
  /// reference/valve-data.md 1) [mm].
  double free_edge_inset = 0.2;
};

struct LeafletSurfaceFit {
  std::string leaflet;
  BSplineSurface surface{4, 4};
  std::size_t points = 0;
  double rms_residual = 0.0;  ///< RMS distance of the points to the patch [mm]
  double max_residual = 0.0;
};

/// Fits one leaflet. `points` and the landmarks are in the valve frame (ValveFrame::to_frame);
/// `attachment` are the leaflet's attachment samples (frame angles, increasing); `c1`, `c2`
/// the commissures at its smaller and larger angle; `coaptation` the coaptation point (top
/// view, frame); `fused_commissure` a conjoint cusp's vestigial commissure (frame), where the
/// patch gets a crease: a u knot of multiplicity 3 (C0) on the iso-line through it, not
/// smoothed across in the half of the control net next to the wall, and the point itself
/// as a target as strong as a commissure. Throws Error naming
/// the leaflet when it has too few points for the patch.
LeafletSurfaceFit fit_leaflet_surface(const std::string& leaflet, const Eigen::Matrix3Xd& points,
                                      const std::vector<AttachmentSample>& attachment,
                                      const Eigen::Vector3d& c1, const Eigen::Vector3d& c2,
                                      const Eigen::Vector2d& coaptation,
                                      const std::optional<Eigen::Vector3d>& fused_commissure,
                                      const LeafletFitParameters& parameters = {});

/// The fits of every leaflet of a valve whose frame has been found: each leaflet's points
/// mapped to the frame, its two commissures, and the coaptation point (the commissures'
/// chord midpoint for two leaflets; for more, the mean of the leaflets' innermost points).
std::vector<LeafletSurfaceFit> fit_leaflet_surfaces(const ValveFrame& frame,
                                                    const std::vector<LeafletPoints>& leaflets,
                                                    const LeafletFitParameters& parameters = {});

/// The patch triangulated on an n_u x n_v grid of its parameters (the u = 0 and u = 1
/// columns collapsed to single vertices), mapped by `to_patient` (valve frame -> patient).
template <class Map>
mesh::SurfaceMesh triangulate(const BSplineSurface& s, int n_u, int n_v, const Map& to_patient);

/// Area of a patch (Gauss-Legendre, 4 x 4 points in each of 16 x 16 cells of the
/// parameter square).
double surface_area(const BSplineSurface& surface);

template <class Map>
mesh::SurfaceMesh triangulate(const BSplineSurface& s, int n_u, int n_v, const Map& to_patient) {
  mesh::SurfaceMesh out;
  const Eigen::Index rows = n_v + 1;
  out.points.resize(3, 2 + (n_u - 1) * rows);
  out.points.col(0) = to_patient(s.point(0.0, 0.0));
  out.points.col(1) = to_patient(s.point(1.0, 0.0));
  auto id = [&](int i, int j) { return static_cast<std::int32_t>(2 + (i - 1) * rows + j); };
  for (int i = 1; i < n_u; ++i) {
    for (int j = 0; j <= n_v; ++j) {
      out.points.col(id(i, j)) =
          to_patient(s.point(static_cast<double>(i) / n_u, static_cast<double>(j) / n_v));
    }
  }
  for (int j = 0; j < n_v; ++j) {
    out.triangles.push_back({0, id(1, j), id(1, j + 1)});
    out.triangles.push_back({id(n_u - 1, j), 1, id(n_u - 1, j + 1)});
    for (int i = 1; i + 1 < n_u; ++i) {
      out.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      out.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return out;
}

}  // namespace valvesim::preprocess
