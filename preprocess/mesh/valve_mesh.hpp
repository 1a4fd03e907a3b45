#pragma once
// valvesim::preprocess — the valve's CAD (STEP) and meshes, made with gmsh from the fitted
// surfaces (issue 6). Everything here is in patient coordinates, mm.
//
// Leaflets: each fitted B-spline patch goes into gmsh's OpenCASCADE kernel as the same
// B-spline surface (control points and knots unchanged, so the CAD is the fit exactly; the
// commissure columns are its two degenerate edges). Its mid-surface is meshed with
// quadrangles only (MeshAdapt triangles recombined by Blossom, then every element split
// into quadrangles and smoothed: a lune with two corners has no structured quad grid) and extruded
// by +-thickness/2 along the area-averaged node normals into one layer of 8-node solid-shell
// hexahedra. Node 0-3 / 4-7 of every hexahedron are its ventricular / aortic face (zeta = +1 points
// along S_u x S_v of the patch, from the ventricle to the aorta through the closed leaflet). Sets,
// per leaflet <L> and joined over all leaflets:
//   cell sets   leaflet-<L>, leaflets, raphe-<L> (cells touching the raphe nodes)
//   node sets   attachment-<L>, attachment (the attachment edge, both faces)
//               free-edge-<L>, free-edge
//               commissures-<L>, commissures (the two commissure corners, both faces)
//               raphe-<L> (a conjoint cusp only: the nodes within half an element of the
//               patch's u iso-line through the vestigial commissure, the patch's crease
//               (ValveFrame::fused_commissures), from wall to free edge)
//   face sets   attachment-<L>, attachment (the side faces along the attachment edge)
// Fibres: per cell, the patch's circumferential direction S_u (commissure to commissure,
// parallel to the free edge) at the cell's centre, projected on the cell's mid-surface.
//
// Root lumen: a closed, watertight triangulated surface with outward normals. The tube is
// triangulated on the fitted r(theta, z) itself, structured in (theta, z) with near
// equilateral triangles of edge ~root_element_size (every other ring turned by half a
// step), continued by straight inlet (ventricular) and outlet (aortic) extensions of the
// end cross-sections; gmsh triangulates the two flat caps inside the end rings' own
// vertices. (Given the OpenCASCADE loft of the same tube, gmsh 4.8's surface meshers can
// stall on its periodic parametrisation; the structured tube cannot.) Cell data "region":
// 0 root, 1 inlet extension, 2 outlet extension, 3 inlet cap, 4 outlet cap.
//
// CAD (write_valve_step): the leaflet patches and the lumen as one OpenCASCADE solid lofted
// through cross-sections of the fit (every ~2.5 mm; every ~5 mm in the extensions; 64
// points each) with its flat caps.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "common/mesh/surface_mesh.hpp"
#include "common/mesh/volume_mesh.hpp"
#include "preprocess/fit/leaflet_fit.hpp"
#include "preprocess/fit/root_fit.hpp"
#include "preprocess/frame/valve_frame.hpp"

namespace valvesim::preprocess {

struct ValveMeshParameters {
  std::vector<double> thickness;      ///< per leaflet, in the fits' order [mm]
  double leaflet_element_size = 0.8;  ///< target edge length of the leaflet quads [mm]
  double root_element_size = 1.0;     ///< target edge length of the lumen triangles [mm]
  double inlet_extension = 25.0;      ///< length of the straight inlet [mm]
  double outlet_extension = 50.0;     ///< length of the straight outlet [mm]
  /// The meshes are rejected (Error) when a hexahedron's scaled Jacobian falls below this:
  /// a solid-shell element that distorted (a corner angle under ~6 or over ~174 deg) is no
  /// longer accurate well before it inverts.
  double min_scaled_jacobian = 0.1;
};

struct QuadQuality {
  std::size_t elements = 0;
  double min_scaled_jacobian = 0.0;  ///< of the hexahedra (check_mesh's measure)
  double min_angle_deg = 0.0;        ///< interior angles of the mid-surface quads
  double max_angle_deg = 0.0;
  double max_aspect_ratio = 0.0;  ///< longest / shortest edge of a quad
};

struct LeafletMeshInfo {
  std::string leaflet;
  double thickness = 0.0;  ///< [mm]
  std::size_t nodes = 0;   ///< hexahedron nodes (both faces)
  QuadQuality quality;
  double midsurface_area = 0.0;  ///< of the quad mesh [mm^2]
  bool has_raphe = false;
};

struct LumenMeshInfo {
  std::size_t nodes = 0;
  std::size_t triangles = 0;
  bool closed = false;                          ///< every edge shared by exactly two triangles
  double volume = 0.0;                          ///< enclosed [mm^3]
  double area = 0.0;                            ///< [mm^2]
  double min_angle_deg = 0.0;                   ///< smallest triangle angle
  Eigen::Vector3d inlet_centre, outlet_centre;  ///< where the valve axis meets the caps
  Eigen::Vector3d axis;                         ///< unit, inlet -> outlet
};

struct ValveMeshes {
  mesh::VolumeMesh leaflets;  ///< all leaflets, with the sets above [mm]
  std::vector<LeafletMeshInfo> leaflet_info;
  mesh::SurfaceMesh lumen;           ///< closed, outward normals [mm]
  std::vector<double> lumen_region;  ///< per triangle, see above
  LumenMeshInfo lumen_info;
};

/// Meshes the leaflets and the root lumen. Throws Error naming the leaflet (or the lumen)
/// when gmsh fails, when an element is inverted or of scaled Jacobian under the threshold,
/// or when the lumen is not watertight; the fix names the setting to change.
ValveMeshes mesh_valve(const ValveFrame& frame, const std::vector<LeafletSurfaceFit>& leaflets,
                       const RootSurfaceFit& root, const ValveMeshParameters& parameters);

/// Writes the leaflet patches and the lumen (root, extensions, caps) as B-rep surfaces to a
/// STEP file through gmsh's OpenCASCADE kernel, atomically. Throws Error naming the file.
void write_valve_step(const std::filesystem::path& path, const ValveFrame& frame,
                      const std::vector<LeafletSurfaceFit>& leaflets, const RootSurfaceFit& root,
                      const ValveMeshParameters& parameters);

}  // namespace valvesim::preprocess
