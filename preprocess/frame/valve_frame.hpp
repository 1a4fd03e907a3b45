#pragma once
// valvesim::preprocess — the valve frame and its landmarks, found from cleaned point clouds
// in any pose (issue 6). All lengths in mm.
//
//  1. Flow axis: the root lumen is nearly a surface of revolution, so its normals are nearly
//     perpendicular to the axis: the direction is the eigenvector of sum(n n^T) with the
//     smallest eigenvalue. A point on the axis: circles fitted to 1 mm slices of the root
//     (Kasa fit), keeping the round ones (RMS radial misfit < 0.25 mm: the outflow tract
//     and the aorta, whose centres the sinuses do not bias) when there are four or more;
//     the axis is refined as the principal line through those centres.
//  2. Orientation (ventricle -> aorta): a closed leaflet's points gather low (belly,
//     nadirs) with the commissures as thin tips on top, so their mean height lies below the
//     middle of their height range; the axis is turned so that it does.
//  3. Attachment lines, every 2 degrees about the axis: in a window of +-3 degrees, a plane
//     z = a + b (r - r_ref) + c (theta - theta_c) fitted to the leaflet points within 2 mm
//     of the outermost ones, evaluated at the wall radius (a line r(z) through the window's
//     root points). Windows are dropped where the leaflet does not come within 1 mm of the
//     wall, where the near-wall points crowd to one side or are under half the usual count,
//     and where under half the usual number of points lie within 2 mm (a gap's edge).
//  4. Nadirs: the minima of each attachment line with a topographic prominence of 3 mm or
//     more, refined by a parabola over +-12 degrees.
//  5. Commissures: where two neighbouring leaflets' attachment lines meet: both fitted over
//     their 25 degrees next to it by parabolas with one shared curvature (convex into the
//     tip; the difference is a line, so they meet once), which bridges a missing patch at
//     the tip; the radius from straight-line fits of the wall radius. The angle is averaged
//     with where the two leaflets' coaptation line (their boundary in top view, between 35
//     and 85 % of the radius) reaches the wall; the height is the attachment fits' there.
//     A leaflet with two nadirs (bicuspid conjoint cusp): the vestigial commissure between
//     them, fitted the same way at the attachment line's highest point between the nadirs.
//  6. Annulus: the plane through the nadirs (least squares; perpendicular to the axis through
//     their mean when there are two); its centre and diameter from a circle fitted to the
//     root points within 0.75 mm of the plane.
//  7. Sinotubular junction: the lowest 1 mm slice above the most lobed one where the root is
//     round again (binned radii within 0.5 mm of each other); its centre and diameter from
//     the slice's circle fit. Not found (stj_found false, NaN values, a warning) when the
//     root's cloud has no such slice.
// Leaflets are taken in increasing angle starting with the first one given, so the frame's
// x axis (toward the first commissure) does not depend on the pose.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace valvesim::preprocess {

struct LeafletPoints {
  std::string name;
  Eigen::Matrix3Xd points;
};

struct NamedPoint {
  std::string name;
  Eigen::Vector3d position;
};

struct AttachmentSample {
  double theta = 0.0;  ///< about the axis [rad], in the frame's x-y plane
  double height = 0.0;
  double radius = 0.0;
};

struct ValveFrame {
  Eigen::Vector3d axis;  ///< unit, ventricle -> aorta
  Eigen::Vector3d annulus_centre;
  Eigen::Vector3d annulus_normal;  ///< unit, along the axis
  double annulus_diameter = 0.0;
  Eigen::Vector3d x_axis;  ///< unit, in the annulus plane toward the first commissure
  bool stj_found = false;
  Eigen::Vector3d stj_centre;           ///< NaN when not found
  double stj_diameter = 0.0;            ///< NaN when not found
  std::vector<NamedPoint> commissures;  ///< "commissure-A-B", leaflets in increasing angle
  std::vector<NamedPoint> nadirs;       ///< "nadir-<leaflet>[-1|-2]"
  /// The vestigial commissure between the two sinuses of a conjoint cusp (a leaflet with two
  /// nadirs): "fused-commissure-<leaflet>".
  std::vector<NamedPoint> fused_commissures;
  struct Attachment {
    std::string leaflet;
    std::vector<AttachmentSample> samples;  ///< frame angles and heights
  };
  std::vector<Attachment> attachment;  ///< per leaflet, in the order given

  /// Patient coordinates -> valve frame (origin annulus centre, z = annulus normal).
  Eigen::Vector3d to_frame(const Eigen::Vector3d& x) const;
  /// Valve frame -> patient coordinates.
  Eigen::Vector3d from_frame(const Eigen::Vector3d& x) const;
};

/// Finds the frame. Throws Error (naming the structure) when there are fewer than two
/// leaflets, when the root or a leaflet is too small to tell, or when two neighbouring
/// leaflets' attachment lines do not meet.
ValveFrame find_valve_frame(const Eigen::Matrix3Xd& root_points,
                            const Eigen::Matrix3Xd& root_normals,
                            const std::vector<LeafletPoints>& leaflets);

}  // namespace valvesim::preprocess
