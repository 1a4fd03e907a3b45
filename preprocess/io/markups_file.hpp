#pragma once
// valvesim::preprocess — landmarks as 3D Slicer markups files (JSON, schema v1.0.3: written
// as one Fiducial list, LPS, mm; read from any markups file), and a 3-vector as a YAML flow
// sequence. No JSON or YAML header here.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace YAML {
class Node;
}

namespace valvesim::preprocess {

/// Writes the named points (patient coordinates, mm) atomically to `path`.
void write_markups(const std::filesystem::path& path,
                   const std::vector<std::pair<std::string, Eigen::Vector3d>>& points);

/// Reads the control points of a 3D Slicer markups file (JSON; every markup list in it, in
/// order), as (label, position) in LPS mm: points of a list whose coordinateSystem is RAS
/// get x and y negated. Throws Error naming the file (and the markup / point) for unreadable
/// JSON (with its line), no markups, a point without label or position, a position that is
/// not three finite numbers, units other than mm, a coordinate system other than LPS/RAS.
std::vector<std::pair<std::string, Eigen::Vector3d>> read_markups(
    const std::filesystem::path& path);

/// [x, y, z] in flow style.
YAML::Node yaml_vector(const Eigen::Vector3d& x);

}  // namespace valvesim::preprocess
