#include "preprocess/io/markups_file.hpp"

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "common/io/atomic_file.hpp"

namespace valvesim::preprocess {

void write_markups(const std::filesystem::path& path,
                   const std::vector<std::pair<std::string, Eigen::Vector3d>>& points) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [label, x] : points) {
    list.push_back({{"label", label}, {"position", {x.x(), x.y(), x.z()}}});
  }
  const nlohmann::json doc = {
      {"@schema",
       "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/"
       "Resources/Schema/markups-schema-v1.0.3.json#"},
      {"markups",
       {{{"type", "Fiducial"},
         {"coordinateSystem", "LPS"},
         {"coordinateUnits", "mm"},
         {"controlPoints", list}}}}};
  io::write_text_atomic(path, doc.dump(2) + "\n");
}

YAML::Node yaml_vector(const Eigen::Vector3d& x) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(x[i]);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

}  // namespace valvesim::preprocess
