#pragma once
// valvesim::preprocess — small writers shared by the preprocess outputs: landmarks as a
// 3D Slicer markups file (JSON, schema v1.0.3: one Fiducial list, LPS, mm), and a 3-vector
// as a YAML flow sequence. No JSON or YAML header here.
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

/// [x, y, z] in flow style.
YAML::Node yaml_vector(const Eigen::Vector3d& x);

}  // namespace valvesim::preprocess
