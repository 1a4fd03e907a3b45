#pragma once
// Structured hexahedral meshes of shells for the solid-shell solver.
//
// Every generator returns positive-volume hexahedra in VTK_HEXAHEDRON order with
// `nz` elements through the thickness; local zeta runs along the thickness, so
// faces 0 (zeta=-1) of the first layer form the bottom surface and faces 1
// (zeta=+1) of the last layer the top surface, on the side the surface normal
// points to. Node sets and face sets with the same name are made for every
// boundary (the node set holds all nodes of the boundary, through the whole
// thickness); cell set "all" holds every cell. Sets of a boundary that a closed
// (merged) seam removes are not made. Invalid specs throw valvesim::Error.
#include <Eigen/Core>
#include <array>
#include <numbers>
#include <vector>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::mesh {

/// Flat plate / strip / cantilever spanning origin + [0,Lx] x [0,Ly] x [-t/2, t/2].
/// Surface normal +z.
/// Sets: xmin, xmax, ymin, ymax (x = origin.x, ...), bottom (z = origin.z - t/2),
/// top (z = origin.z + t/2); cell set all.
struct PlateSpec {
  double Lx = 1.0;
  double Ly = 1.0;
  double thickness = 0.01;
  int nx = 1;
  int ny = 1;
  int nz = 1;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< corner of the mid-surface
};
VolumeMesh make_plate(const PlateSpec& spec);

/// Annular plate (sector) in the xy-plane centred at the origin, thickness along z,
/// surface normal +z; nr elements radially, ntheta circumferentially. A full circle
/// (theta1 - theta0 = 2 pi) stays slit along theta0 (two coincident but distinct
/// radial node lines, as the Sze slit annular plate needs) unless `closed`, which
/// merges them (then no theta0/theta1 sets are made).
/// Sets: inner, outer, theta0, theta1, bottom (z = -t/2), top (z = +t/2); cell set all.
struct AnnularSpec {
  double r_inner = 0.5;
  double r_outer = 1.0;
  double theta0 = 0.0;                   ///< [rad]
  double theta1 = 2 * std::numbers::pi;  ///< [rad]
  double thickness = 0.01;
  int nr = 1;
  int ntheta = 8;
  int nz = 1;
  bool closed = false;  ///< merge the seam of a full circle
};
VolumeMesh make_annular_plate(const AnnularSpec& spec);

/// Cylindrical shell segment: axis z from 0 to length, mid-surface radius `radius`,
/// thickness radial (zeta and the surface normal point outward). A full circle is
/// merged at the seam (then no theta0/theta1 sets are made).
/// Sets: theta0, theta1, z0, z1, inner (r = R - t/2), outer (r = R + t/2); cell set all.
struct CylinderSpec {
  double radius = 1.0;
  double length = 1.0;
  double theta0 = 0.0;
  double theta1 = 2 * std::numbers::pi;
  double thickness = 0.01;
  int ncirc = 8;
  int naxial = 1;
  int nz = 1;
};
VolumeMesh make_cylinder_segment(const CylinderSpec& spec);

/// Hemispherical shell with a hole at the pole: pole on +z, equator at z = 0,
/// mid-surface radius `radius`, thickness radial (normal outward). The polar angle
/// runs from hole_angle to pi/2 (nmerid elements), the azimuth from phi0 to phi1
/// (ncirc elements), both uniformly spaced; a full azimuth circle is merged.
/// Sets: equator, hole, phi0, phi1, inner, outer; cell set all; node sets load_x and
/// load_y: the equator nodes (all through the thickness) on the +x and +y axes,
/// made only where a meridian of the mesh lies on that axis (e.g. phi0 = 0,
/// phi1 = pi/2 makes both: the MacNeal-Harder pinched hemisphere quarter).
struct HemisphereSpec {
  double radius = 10.0;
  double thickness = 0.04;
  double hole_angle = std::numbers::pi / 10;  ///< polar half-angle of the hole (18 deg)
  double phi0 = 0.0;
  double phi1 = std::numbers::pi / 2;
  int nmerid = 8;
  int ncirc = 8;
  int nz = 1;
};
VolumeMesh make_hemisphere(const HemisphereSpec& spec);

/// A 2D quad mesh in the xy-plane (quads counter-clockwise seen from +z) extruded
/// symmetrically about z = 0 into nz layers; surface normal +z. Every point must be
/// used by a quad. Sets: bottom, top (node and face sets), face set boundary_sides
/// and node set boundary (the side faces / nodes on 2D boundary edges, all layers);
/// cell set all. Node id of point p in layer k (k = 0 at the bottom): k * N + p.
VolumeMesh make_extruded_quads(const Eigen::Matrix2Xd& points2d,
                               const std::vector<std::array<int, 4>>& quads, double thickness,
                               int nz = 1);

/// Sets mesh.fibres to the unit circumferential direction about the axis
/// (axis_dir x radial) at each cell centroid, projected onto the cell's mid-surface
/// tangent plane. Throws Error if a centroid lies on the axis or the direction is
/// normal to the cell's mid-surface.
void add_fibres_circumferential(VolumeMesh& mesh, const Eigen::Vector3d& axis_point,
                                const Eigen::Vector3d& axis_dir);

/// Sets mesh.fibres to dir / |dir| for every cell.
void add_fibres_constant(VolumeMesh& mesh, const Eigen::Vector3d& dir);

}  // namespace valvesim::mesh
