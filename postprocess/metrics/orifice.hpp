#pragma once
// valvesim::postprocess — the valve orifice seen along the valve axis (issue 7): the
// geometric orifice area bounded by the leaflets' free edges and its shape by the ellipse
// with the same area and second moments. Pure geometry (no I/O); lengths in the caller's
// unit, areas in its square.
//
// Geometric orifice area (GOA, reference/valve-data.md 4: "the projected open area bounded
// by the leaflet free edges"): the free edges, each a polyline from one commissure to the
// next, are projected on the plane normal to the axis and joined in the order given into
// one closed loop; the GOA is the area of that loop (shoelace formula). A closed valve's
// free edges run out to the coaptation point and back, so the loop encloses (nearly) no
// area; where projected free edges cross (an overlapping, partly open valve) the lobes
// traversed the other way round subtract.
//
// Orifice shape: the ellipse with the polygon's area, centroid and second central area
// moments (a uniform ellipse of semi-axes a >= b has moments A a^2 / 4 and A b^2 / 4 about
// its axes, A = pi a b), with aspect ratio a / b and eccentricity sqrt(1 - b^2 / a^2).
#include <Eigen/Core>
#include <vector>

namespace valvesim::postprocess {

/// Signed area of a closed polygon (counter-clockwise positive; the last vertex joins the
/// first).
double signed_area(const std::vector<Eigen::Vector2d>& polygon);

struct EquivalentEllipse {
  double area = 0.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double major = 0.0;  ///< semi-axis a
  double minor = 0.0;  ///< semi-axis b <= a
  Eigen::Vector2d major_direction = Eigen::Vector2d::UnitX();
  double aspect_ratio() const { return minor > 0.0 ? major / minor : 0.0; }
  double eccentricity() const;
};

/// The ellipse with the polygon's area and moments. Throws std::invalid_argument for fewer
/// than three vertices or a polygon of zero area.
EquivalentEllipse equivalent_ellipse(const std::vector<Eigen::Vector2d>& polygon);

/// The angle [deg, in [0, 180)] of the major axis of `e`, an ellipse of a loop from
/// orifice_loop(..., axis), from `x_axis` (projected on the plane), counter-clockwise about
/// `axis`.
double major_axis_angle(const EquivalentEllipse& e, const Eigen::Vector3d& axis,
                        const Eigen::Vector3d& x_axis);

/// The free edges projected on the plane through `origin` normal to `axis`, in a basis
/// (e1, e2) of that plane with e1 x e2 = axis (unit): the closed orifice loop.
std::vector<Eigen::Vector2d> orifice_loop(const std::vector<Eigen::Matrix3Xd>& free_edges,
                                          const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& axis);

/// GOA: |signed area| of the orifice loop.
double geometric_orifice_area(const std::vector<Eigen::Matrix3Xd>& free_edges,
                              const Eigen::Vector3d& origin, const Eigen::Vector3d& axis);

}  // namespace valvesim::postprocess
