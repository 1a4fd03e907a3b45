#include "preprocess/synth/synth_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "common/config/describe.hpp"
#include "common/config/parse.hpp"
#include "common/core/error.hpp"

namespace valvesim::synth {

namespace {

constexpr double kMm = 1e-3;  // schema values are SI; the anatomy works in mm
constexpr double kDeg = std::numbers::pi / 180.0;

config::Schema make_schema() {
  using config::Range;
  config::Schema root;
  root.real("annulus_diameter", 25.0 * kMm, "m",
            "diameter of the virtual basal ring through the cusp nadirs (Haj-Ali et al. 2012: "
            "r = 12.5 mm; adult annuli are about 18-30 mm)",
            Range::closed(10.0 * kMm, 40.0 * kMm))
      .real("stj_ratio", 1.1, "", "sinotubular junction radius / annulus radius (Haj-Ali 2012)",
            Range::closed(1.0, 2.0))
      .real("sinus_ratio", 1.4, "", "largest sinus radius / annulus radius (Haj-Ali 2012)",
            Range::open(1.0, 2.5))
      .real("commissure_height_ratio", 1.4, "",
            "commissure height above the annulus / annulus radius (Haj-Ali 2012; Thubrikar "
            "1981 H/Rc = 1.4)",
            Range::open(0.5, 3.0))
      .real("sinus_peak_height_ratio", 0.9, "",
            "height of the largest sinus radius / annulus radius (Haj-Ali 2012: h1 = 0.9 r)",
            Range::positive())
      .real("inlet_length", 8.0 * kMm, "m",
            "length of ventricular outflow tract below the annulus in the cloud",
            Range::closed(0.0, 100.0 * kMm))
      .real("outlet_length", 12.0 * kMm, "m",
            "length of ascending aorta above the sinuses in the cloud",
            Range::closed(0.0, 100.0 * kMm));

  config::Schema raphe;
  raphe.boolean("present", true, "raphe on the conjoint cusp (86 % of BAV; Buchner 2010)")
      .real("length_fraction", 0.6, "",
            "part of the conjoint cusp the raphe covers, from its free edge toward the wall",
            Range::open(0.0, 1.0))
      .real("height", 0.4 * kMm, "m", "height of the raphe ridge toward the aorta",
            Range::closed(0.0, 3.0 * kMm))
      .real("width", 1.5 * kMm, "m", "half-width of the raphe ridge (1/e)",
            Range{0.0, 10.0 * kMm, false, true});

  config::Schema bav;
  bav.string("type", "fused",
             "fused (one conjoint cusp from two fused cusps) or two-sinus (Michelena 2021)",
             {"fused", "two-sinus"})
      .string("fusion", "R-L", "fused cusps: R-L (71 %), R-N (15 %), L-N (3 %; Sievers 2007)",
              {"R-L", "R-N", "L-N", "L-R", "N-R", "N-L"})
      .real("commissural_angle", 160.0 * kDeg, "rad",
            "angle spanned by the non-fused cusp (Michelena 2021: 160-180 symmetric, 140-159 "
            "asymmetric, 120-139 very asymmetric)",
            Range::closed(120.0 * kDeg, 180.0 * kDeg))
      .real("fused_commissure_height_ratio", 0.5, "",
            "height of the vestigial commissure between the fused sinuses / commissure height",
            Range{0.0, 1.0, false, true})
      .section("raphe", raphe, "the raphe of a fused bicuspid valve");

  config::Schema leaflets;
  leaflets
      .real("thickness", 0.4 * kMm, "m",
            "leaflet thickness (uncalcified native leaflets ~0.41 mm; pericardial ~0.4 mm; "
            "reference/valve-data.md 1)",
            Range{0.0, 3.0 * kMm, false, true})
      .real_vector("thicknesses", config::optional, -1, "m",
                   "one thickness per leaflet, overriding `thickness`",
                   Range{0.0, 3.0 * kMm, false, true})
      .real("free_edge_angle", 34.0 * kDeg, "rad",
            "mean inclination of the free edge from a commissure to the coaptation point "
            "(Thubrikar 1981: 34 deg)",
            Range::open(0.0, 80.0 * kDeg))
      .real("free_edge_length", config::optional, "m",
            "free-edge length per leaflet; overrides free_edge_angle (Swanson & Clark: 1.24 D)",
            Range{0.0, 200.0 * kMm, false, true})
      .real("bottom_angle", 20.0 * kDeg, "rad",
            "slope of the leaflet where it leaves the wall at the nadir (Thubrikar 1981: "
            "20 deg)",
            Range::closed(0.0, 80.0 * kDeg))
      .real("gap", config::optional, "m",
            "distance between neighbouring free edges at the coaptation point; default the "
            "thickness (closed leaflets in contact)",
            Range::closed(0.0, 3.0 * kMm))
      .real("fillet_radius", 2.0 * kMm, "m",
            "rounding of a tricuspid free edge at the coaptation point",
            Range::closed(0.0, 10.0 * kMm))
      .real_vector("cusp_angles", {120.0 * kDeg, 120.0 * kDeg, 120.0 * kDeg}, 3, "rad",
                   "tricuspid valve: angles spanned by the R, L and N cusps (sum 360 deg)",
                   Range::closed(60.0 * kDeg, 170.0 * kDeg))
      .section("bav", bav, "bicuspid valves (type: bav)");

  config::Schema pose;
  pose.string("mode", "random",
              "random (uniform rotation, translation within max_translation), identity, or "
              "given (axis, angle, translation)",
              {"random", "identity", "given"})
      .real("max_translation", 50.0 * kMm, "m", "random pose: largest translation per axis",
            Range::closed(0.0, 1.0))
      .real_vector("axis", {0.0, 0.0, 1.0}, 3, "", "given pose: rotation axis")
      .real("angle", 0.0, "rad", "given pose: rotation angle")
      .real_vector("translation", {0.0, 0.0, 0.0}, 3, "m", "given pose: translation");

  config::Schema cloud;
  cloud
      .real("spacing", 0.5 * kMm, "m", "point spacing (about one voxel; reference/valve-data.md 5)",
            Range::closed(0.1 * kMm, 5.0 * kMm))
      .real("noise_sigma", 0.3 * kMm, "m",
            "Gaussian noise per coordinate (3D echo ~0.6 mm mean error; valve-data.md 5)",
            Range::closed(0.0, 5.0 * kMm))
      .real("outlier_fraction", 0.02, "", "fraction of outliers in the cloud",
            Range{0.0, 0.5, true, false})
      .integer("missing_patches", 1,
               "patches without points, centred on commissures or the coaptation point (at "
               "most 4 for a tricuspid valve, 3 for a bicuspid one)",
               config::IntegerRange{0, 4})
      .real("missing_patch_radius", 2.5 * kMm, "m", "radius of a missing patch",
            Range::closed(0.0, 20.0 * kMm))
      .string("format", "ply", "file format of the cloud", {"ply", "csv"})
      .section("pose", pose, "pose of the valve in the scanner frame");

  config::Schema spec;
  spec.string("type", "tav",
              "tav (tricuspid), bav (bicuspid) or bhv (pericardial bioprosthesis on a stent)",
              {"tav", "bav", "bhv"})
      .string("id", "", "patient id; default synthetic-<type>-<seed>")
      .integer("seed", 1, "seed of every random draw (pose, sampling, noise, outliers)",
               config::IntegerRange{0, LONG_MAX})
      .section("root", root, "the aortic root")
      .section("leaflets", leaflets, "the leaflets in the closed configuration")
      .section("cloud", cloud, "the imaging-like point cloud");
  return spec;
}

// The file, line and value of a dotted key path ("leaflets.bav.commissural_angle") of the
// specification, for errors found after parsing.
ErrorContext where_in(const config::Node& root, const ErrorContext& found) {
  const std::string& path = found.field;
  config::Node node = root;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? dot : dot - start);
    const config::Field* field = node.schema().find(key);
    if (field == nullptr) return found;
    if (dot == std::string::npos || field->kind != config::Kind::section) {
      ErrorContext where = node.where(key);
      if (!found.value.empty()) where.value = found.value;
      return where;
    }
    node = node.section(key);
    start = dot + 1;
  }
}

SynthSpec to_spec(const config::Node& node) {
  SynthSpec spec;
  AnatomyParameters& a = spec.anatomy;
  const std::string& type = node.string("type");
  a.type = type == "bav" ? ValveType::bav : type == "bhv" ? ValveType::bhv : ValveType::tav;
  const long seed = node.integer("seed");
  spec.id = node.string("id").empty() ? "synthetic-" + type + "-" + std::to_string(seed)
                                      : node.string("id");
  const config::Node root = node.section("root");
  a.root.annulus_radius = 0.5 * root.real("annulus_diameter") / kMm;
  a.root.stj_ratio = root.real("stj_ratio");
  a.root.sinus_ratio = root.real("sinus_ratio");
  a.root.commissure_height_ratio = root.real("commissure_height_ratio");
  a.root.sinus_peak_height_ratio = root.real("sinus_peak_height_ratio");
  a.root.inlet_length = root.real("inlet_length") / kMm;
  a.root.outlet_length = root.real("outlet_length") / kMm;

  const config::Node leaflets = node.section("leaflets");
  a.thickness = leaflets.real("thickness") / kMm;
  if (leaflets.has("thicknesses")) {
    for (double t : leaflets.real_vector("thicknesses")) a.thicknesses.push_back(t / kMm);
  }
  a.free_edge_angle_deg = leaflets.real("free_edge_angle") / kDeg;
  if (leaflets.has("free_edge_length"))
    a.free_edge_length = leaflets.real("free_edge_length") / kMm;
  a.bottom_angle_deg = leaflets.real("bottom_angle") / kDeg;
  if (leaflets.has("gap")) a.gap = leaflets.real("gap") / kMm;
  a.fillet_radius = leaflets.real("fillet_radius") / kMm;
  a.cusp_angles_deg.clear();
  for (double angle : leaflets.real_vector("cusp_angles"))
    a.cusp_angles_deg.push_back(angle / kDeg);
  const config::Node bav = leaflets.section("bav");
  a.bav_type = bav.string("type") == "two-sinus" ? BavType::two_sinus : BavType::fused;
  a.fusion = bav.string("fusion");
  if (a.fusion == "L-R") a.fusion = "R-L";
  if (a.fusion == "N-R") a.fusion = "R-N";
  if (a.fusion == "N-L") a.fusion = "L-N";
  a.commissural_angle_deg = bav.real("commissural_angle") / kDeg;
  a.fused_commissure_height_ratio = bav.real("fused_commissure_height_ratio");
  const config::Node raphe = bav.section("raphe");
  a.raphe.present = raphe.boolean("present");
  a.raphe.length_fraction = raphe.real("length_fraction");
  a.raphe.height = raphe.real("height") / kMm;
  a.raphe.width = raphe.real("width") / kMm;

  const config::Node cloud = node.section("cloud");
  CloudParameters& c = spec.cloud;
  c.spacing = cloud.real("spacing") / kMm;
  c.noise_sigma = cloud.real("noise_sigma") / kMm;
  c.outlier_fraction = cloud.real("outlier_fraction");
  c.missing_patches = static_cast<int>(cloud.integer("missing_patches"));
  c.missing_patch_radius = cloud.real("missing_patch_radius") / kMm;
  c.seed = static_cast<std::uint64_t>(seed);
  spec.cloud_format = cloud.string("format");
  const config::Node pose = cloud.section("pose");
  const std::string& mode = pose.string("mode");
  c.pose = mode == "identity" ? PoseMode::identity
           : mode == "given"  ? PoseMode::given
                              : PoseMode::random;
  c.max_translation = pose.real("max_translation") / kMm;
  const auto& axis = pose.real_vector("axis");
  c.axis = Eigen::Vector3d(axis[0], axis[1], axis[2]);
  if (c.pose == PoseMode::given && !(c.axis.norm() > 0.0)) {
    throw Error("the rotation axis has zero length", pose.where("axis"),
                "give a non-zero axis, e.g. [0, 0, 1]");
  }
  c.angle_deg = pose.real("angle") / kDeg;
  const auto& t = pose.real_vector("translation");
  c.translation = Eigen::Vector3d(t[0], t[1], t[2]) / kMm;
  spec.resolved_yaml = config::resolved_yaml(node);
  // Combinations the schema cannot check (cusp angles adding up to 360 deg, a reachable
  // free-edge length, room for the missing patches): build the anatomy now, so that the
  // error names the file and line of the key.
  try {
    const ValveAnatomy anatomy(spec.anatomy);
    std::size_t places = 0;
    for (const Landmark& l : anatomy.landmarks()) {
      places += l.name.rfind("commissure-", 0) == 0 || l.name == "coaptation";
    }
    if (static_cast<std::size_t>(c.missing_patches) > places) {
      ErrorContext where;
      where.field = "cloud.missing_patches";
      where.value = std::to_string(c.missing_patches);
      throw Error(
          "exceeds the places a patch can go (the commissures and the coaptation "
          "point: " +
              std::to_string(places) + " for this valve)",
          where, "give at most " + std::to_string(places));
    }
  } catch (const Error& e) {
    throw Error(e.problem(), where_in(node, e.where()), e.fix());
  }
  return spec;
}

SynthSpec parse_with_overrides(const std::string& yaml, const std::string& source,
                               const std::map<std::string, std::string>& overrides) {
  config::Node node = config::parse_string(yaml, synth_schema(), source);
  if (overrides.empty()) return to_spec(node);
  // Apply the command-line values to the resolved specification and validate again.
  YAML::Node tree = YAML::Load(config::resolved_yaml(node));
  for (const auto& [key, value] : overrides) tree[key] = value;
  YAML::Emitter out;
  out << tree;
  return to_spec(
      config::parse_string(out.c_str(), synth_schema(), source + " (with the command line)"));
}

}  // namespace

const config::Schema& synth_schema() {
  static const config::Schema schema = make_schema();
  return schema;
}

SynthSpec parse_synth_spec(const std::string& yaml, const std::string& source,
                           const std::map<std::string, std::string>& overrides) {
  return parse_with_overrides(yaml, source, overrides);
}

SynthSpec read_synth_spec(const std::filesystem::path& path,
                          const std::map<std::string, std::string>& overrides) {
  if (path.empty()) return parse_with_overrides("{}", "<defaults>", overrides);
  std::ifstream in(path);
  if (!in) {
    throw Error("cannot open the synthetic-patient specification", file_context(path),
                "check the path, or leave --spec out to use the defaults "
                "(`valvesim synth --print-defaults` lists them)");
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse_with_overrides(text.str(), path.string(), overrides);
}

}  // namespace valvesim::synth
