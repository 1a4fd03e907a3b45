#pragma once
// valvesim::synth::ValveAnatomy — a parametric aortic root with closed leaflets whose
// surfaces are known exactly: the ground truth of synthetic patients (issue 6).
//
// Valve frame (lengths in mm): z is the flow axis from the ventricle to the aorta, the
// annulus (the virtual basal ring through the cusp nadirs) is the circle of radius r in
// z = 0, centred on the axis. Angles theta are measured about z.
//
// Root lumen (after the Haj-Ali et al. 2012 ratios, reference/valve-data.md 1): the
// wall radius is
//     R(theta, z) = R0(z) + B * sin^2(pi t) * sin^2(pi s^gamma)       (inside a sinus)
// with R0(z) the radius along the inter-sinus pillars (r below z_lo, r_STJ above z_hi,
// a C1 smoothstep between), t in [0, 1] the angular position inside the sinus, s in [0, 1]
// the height between the leaflet attachment line and the top of the sinus z_hi. The
// exponent gamma puts the largest bulge of the sinus centre at height h1 = 0.9 r, and B
// makes it reach r_sinus = 1.4 r there. The bulge is zero on and below the attachment line,
// so the ventricular side of each leaflet sees a plain tube, and zero at the pillars.
//
// Attachment line: inside a sinus spanning [theta_a, theta_b] with boundary heights h_a,
// h_b (the commissure height H at a commissure, lower at the vestigial commissure of a
// fused bicuspid valve) it is z_att = ((1 - t) h_a + t h_b) (1 - sin(pi t)), a U with its
// nadir on the annulus at the sinus centre; its points lie on the wall (radius R0(z_att)).
//
// Leaflet k, spanning commissures C1 (u = 0) and C2 (u = 1), is the patch
//     S(u, v) = (1 - v) A(u) + v F(u) - delta * sin(pi u) sin(pi v) e_z  (+ raphe ridge)
// between its attachment line A (v = 0) and its free edge F (v = 1), both running from C1
// to C2. In top view the free edge runs straight from C1 to the coaptation point P_k and
// on to C2 (rounded at P_k by a circular fillet where it turns by more than 10 deg; for a
// bicuspid valve the coaptation line is the chord C1 C2), parametrised by arc length; its
// height falls from H at the
// commissures to H - drop at P_k as sin(pi u). P_k is the valve's coaptation point moved
// into the leaflet's own side by half the free-edge gap, so neighbouring leaflets are
// separated by the lines through the coaptation point and the commissures: they never
// intersect, and their mid-surfaces are `gap` apart at the centre (gap = thickness: closed
// leaflets in contact). drop follows from the free-edge angle (Thubrikar 1981: 34 deg, the
// mean inclination of the free edge from a commissure to the coaptation point) or from a
// given free-edge length; delta from the bottom-surface angle (Thubrikar 1981: 20 deg, the
// leaflet's slope where it leaves the wall at the nadir).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "common/mesh/surface_mesh.hpp"

namespace valvesim::synth {

enum class ValveType { tav, bav, bhv };
enum class BavType { fused, two_sinus };

/// "tav", "bav", "bhv".
const char* valve_type_name(ValveType type);

struct RootParameters {
  double annulus_radius = 12.5;          ///< r [mm] (Haj-Ali 2012: ~12 mm, generators 12.5)
  double stj_ratio = 1.1;                ///< r_STJ / r (Haj-Ali 2012)
  double sinus_ratio = 1.4;              ///< largest sinus radius / r (Haj-Ali 2012)
  double commissure_height_ratio = 1.4;  ///< H / r (Haj-Ali 2012; Thubrikar H/Rc = 1.4)
  double sinus_peak_height_ratio = 0.9;  ///< height of the largest sinus radius / r (Haj-Ali)
  double inlet_length = 8.0;             ///< LVOT length below the annulus [mm]
  double outlet_length = 12.0;           ///< ascending aorta above the sinuses [mm]
};

struct RapheParameters {
  bool present = true;
  double length_fraction = 0.6;  ///< of the leaflet, from the free edge toward the wall
  double height = 0.4;           ///< ridge height toward the aorta [mm]
  double width = 1.5;            ///< ridge width (Gaussian 1/e half-width) [mm]
};

struct AnatomyParameters {
  ValveType type = ValveType::tav;
  RootParameters root;
  double thickness = 0.4;                  ///< leaflet thickness [mm]
  std::vector<double> thicknesses;         ///< per leaflet; empty = `thickness` for all
  double free_edge_angle_deg = 34.0;       ///< Thubrikar 1981
  std::optional<double> free_edge_length;  ///< [mm]; overrides the angle when given
  double bottom_angle_deg = 20.0;          ///< Thubrikar 1981
  std::optional<double> gap;               ///< free-edge gap [mm]; default: the thickness
  double fillet_radius = 2.0;              ///< rounding of the free edge at the coaptation point
  std::vector<double> cusp_angles_deg{120.0, 120.0, 120.0};  ///< TAV: R, L, N
  // Bicuspid valves (Sievers & Schmidtke 2007; Michelena 2021 consensus).
  BavType bav_type = BavType::fused;
  std::string fusion = "R-L";                  ///< R-L, R-N or L-N
  double commissural_angle_deg = 160.0;        ///< angle spanned by the non-fused cusp
  double fused_commissure_height_ratio = 0.5;  ///< vestigial commissure height / H
  RapheParameters raphe;
};

/// A named point of the anatomy (valve frame, mm).
struct Landmark {
  std::string name;
  Eigen::Vector3d position;
};

/// A leaflet mid-surface triangulated on a (u, v) grid: the u = 0 and u = 1 columns are
/// single vertices (the commissures). uv holds each vertex's parameters.
struct LeafletMesh {
  mesh::SurfaceMesh surface;
  Eigen::Matrix2Xd uv;
};

/// The root lumen triangulated on a (theta, z) grid (an open tube); theta_z per vertex.
struct RootMesh {
  mesh::SurfaceMesh surface;
  Eigen::Matrix2Xd theta_z;
};

class ValveAnatomy {
 public:
  /// Builds the anatomy; throws Error naming the parameter when the combination is
  /// impossible (cusp angles that do not add up to 360 deg or lie outside 60-170 deg, a
  /// commissural angle outside 120-180 deg, a free-edge length out of reach, ...).
  explicit ValveAnatomy(const AnatomyParameters& parameters);

  const AnatomyParameters& parameters() const { return p_; }
  int num_leaflets() const { return static_cast<int>(leaflets_.size()); }
  const std::string& leaflet_name(int k) const;
  /// Commissure angles of leaflet k [rad], theta2 > theta1.
  double leaflet_theta1(int k) const;
  double leaflet_theta2(int k) const;
  double leaflet_thickness(int k) const;
  /// True where leaflet k carries the raphe (fused bicuspid valve with a raphe).
  bool has_raphe(int k) const;

  // ---- root ------------------------------------------------------------------------
  double annulus_radius() const { return p_.root.annulus_radius; }
  double stj_radius() const;
  double commissure_height() const { return commissure_height_; }
  /// Height where the lumen reaches the STJ radius (top of the sinuses).
  double sinus_top() const { return z_hi_; }
  double root_z_min() const { return -p_.root.inlet_length; }
  double root_z_max() const { return z_hi_ + p_.root.outlet_length; }
  /// R0(z): the radius along the inter-sinus pillars.
  double pillar_radius(double z) const;
  /// R(theta, z): the lumen radius.
  double wall_radius(double theta, double z) const;
  /// Height of the leaflet attachment line at angle theta.
  double attachment_height(double theta) const;
  Eigen::Vector3d root_point(double theta, double z) const;

  // ---- leaflets --------------------------------------------------------------------
  Eigen::Vector3d attachment_point(int k, double u) const;
  Eigen::Vector3d free_edge_point(int k, double u) const;
  Eigen::Vector3d leaflet_point(int k, double u, double v) const;
  /// Unit normal of the mid-surface (S_u x S_v, pointing toward the aorta side).
  Eigen::Vector3d leaflet_normal(int k, double u, double v) const;
  /// Local thickness: the leaflet's, doubled along the raphe ridge.
  double thickness_at(int k, double u, double v) const;
  /// Coaptation point of the valve (before the gap offset), top view, and its height.
  Eigen::Vector2d coaptation_point() const { return coaptation_; }
  double coaptation_height() const { return coaptation_height_; }

  // ---- derived measures and truth meshes -------------------------------------------
  double free_edge_length(int k) const;
  std::vector<Landmark> landmarks() const;
  LeafletMesh leaflet_mesh(int k, int nu, int nv) const;
  RootMesh root_mesh(int n_theta, int n_z) const;

 private:
  struct Sinus {
    double theta_a, theta_b;  ///< theta_b > theta_a
    double h_a, h_b;
    std::string name;
  };
  struct FreeEdge {
    Eigen::Vector2d c1, p, c2;  ///< polyline, P shifted by the gap
    Eigen::Vector2d t1, t2, centre;
    double radius = 0.0;  ///< fillet radius, 0 = no fillet
    double l1 = 0.0, arc = 0.0, l2 = 0.0;
    double drop = 0.0;
    double arc_start = 0.0, arc_sweep = 0.0;  ///< fillet angles
  };
  struct Leaflet {
    std::string name;
    double theta1, theta2;
    double thickness;
    FreeEdge edge;
    double belly = 0.0;
    bool raphe = false;
  };

  const Sinus& sinus_at(double theta, double& t) const;
  Eigen::Vector2d free_edge_xy(const Leaflet& leaflet, double u) const;
  double raphe_ridge(const Leaflet& leaflet, double u, double v) const;
  void build_free_edge(Leaflet& leaflet, double drop_or_negative);
  double free_edge_length_for(const Leaflet& leaflet) const;

  AnatomyParameters p_;
  double commissure_height_ = 0.0;
  double z_lo_ = 0.0, z_hi_ = 0.0;
  double bulge_ = 0.0, gamma_ = 1.0;
  Eigen::Vector2d coaptation_ = Eigen::Vector2d::Zero();
  double coaptation_height_ = 0.0;
  std::vector<Sinus> sinuses_;
  std::vector<Leaflet> leaflets_;
};

}  // namespace valvesim::synth
