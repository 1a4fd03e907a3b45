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
//  3. Attachment lines: per leaflet, in 2-degree bins about the axis, the leaflet points
//     within 0.6 mm of the bin's outermost one (where the leaflet meets the wall): their
//     median height and radius.
//  4. Nadirs: the minima of each attachment line deeper than 2 mm below the maxima on either
//     side, refined by a parabola over +-12 degrees.
//  5. Commissures: where two neighbouring leaflets' attachment lines meet: a line fitted to
//     each over the last 20 degrees of its bins toward the other leaflet (a missing patch at
//     the tip does not matter), intersected in (angle, height); the radius from the same
//     fits.
//  6. Annulus: the plane through the nadirs (least squares; perpendicular to the axis through
//     their mean when there are two); its centre and diameter from a circle fitted to the
//     root points within 0.75 mm of the plane.
//  7. Sinotubular junction: the lowest 1 mm slice above the widest sinus slice where the
//     root is round again (binned radii within 0.5 mm of each other); its centre and
//     diameter from the slice's circle fit.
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
  Eigen::Vector3d stj_centre;
  double stj_diameter = 0.0;
  std::vector<NamedPoint> commissures;  ///< "commissure-A-B", leaflets in increasing angle
  std::vector<NamedPoint> nadirs;       ///< "nadir-<leaflet>[-1|-2]"
  std::vector<std::vector<AttachmentSample>> attachment;  ///< per leaflet (frame angles)

  /// Patient coordinates -> valve frame (origin annulus centre, z = annulus normal).
  Eigen::Vector3d to_frame(const Eigen::Vector3d& x) const;
};

/// Finds the frame. Throws Error when the root or a leaflet is too small to tell, or when
/// two neighbouring leaflets' attachment lines cannot be told apart.
ValveFrame find_valve_frame(const Eigen::Matrix3Xd& root_points,
                            const Eigen::Matrix3Xd& root_normals,
                            const std::vector<LeafletPoints>& leaflets);

}  // namespace valvesim::preprocess
