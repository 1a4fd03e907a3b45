#include "preprocess/io/markups_file.hpp"

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "common/core/error.hpp"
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

std::vector<std::pair<std::string, Eigen::Vector3d>> read_markups(
    const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw Error("cannot open the landmarks file", file_context(path),
                "check the path (relative to the patient folder)");
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const auto upto = std::min<std::size_t>(e.byte, text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + upto, '\n'));
    throw Error(std::string("the landmarks file is not valid JSON: ") + e.what(),
                file_context(path, {}, {}, line),
                "save the markups again from 3D Slicer (Markups module, .mrk.json)");
  }
  if (!doc.is_object() || !doc.contains("markups") || !doc["markups"].is_array() ||
      doc["markups"].empty()) {
    throw Error("the file has no `markups` list", file_context(path, "markups"),
                "give a 3D Slicer markups file (.mrk.json) with a point list");
  }
  std::vector<std::pair<std::string, Eigen::Vector3d>> out;
  int m = 0;
  for (const auto& markup : doc["markups"]) {
    const std::string where = "markups[" + std::to_string(m++) + "]";
    if (!markup.is_object()) {
      throw Error("a markup is not a JSON object", file_context(path, where),
                  "save the markups again from 3D Slicer");
    }
    const std::string system = markup.value("coordinateSystem", std::string("LPS"));
    if (system != "LPS" && system != "RAS") {
      throw Error("unknown coordinate system '" + system + "'",
                  file_context(path, where + ".coordinateSystem"), "use LPS or RAS");
    }
    const std::string units = markup.value("coordinateUnits", std::string("mm"));
    if (units != "mm") {
      throw Error("coordinate units '" + units + "' (valvesim reads landmarks in mm)",
                  file_context(path, where + ".coordinateUnits"),
                  "export the landmarks in mm from 3D Slicer");
    }
    if (!markup.contains("controlPoints") || !markup["controlPoints"].is_array()) continue;
    int k = 0;
    for (const auto& p : markup["controlPoints"]) {
      const std::string at = where + ".controlPoints[" + std::to_string(k++) + "]";
      if (!p.is_object() || !p.contains("label") || !p["label"].is_string()) {
        throw Error("a control point has no label", file_context(path, at),
                    "name each landmark (e.g. commissure-R-L, nadir-N)");
      }
      const auto& pos = p.contains("position") ? p["position"] : nlohmann::json();
      if (!pos.is_array() || pos.size() != 3 || !pos[0].is_number() || !pos[1].is_number() ||
          !pos[2].is_number()) {
        throw Error("control point '" + p["label"].get<std::string>() +
                        "' has no position of three numbers",
                    file_context(path, at + ".position"), "give position: [x, y, z] in mm");
      }
      Eigen::Vector3d x(pos[0].get<double>(), pos[1].get<double>(), pos[2].get<double>());
      if (!x.allFinite()) {
        throw Error(
            "control point '" + p["label"].get<std::string>() + "' has a non-finite coordinate",
            file_context(path, at + ".position"), "correct the position");
      }
      if (system == "RAS") {
        x.x() = -x.x();
        x.y() = -x.y();
      }
      out.emplace_back(p["label"].get<std::string>(), x);
    }
  }
  if (out.empty()) {
    throw Error("the markups have no control points", file_context(path, "markups"),
                "place the landmarks in 3D Slicer and save them again");
  }
  return out;
}

YAML::Node yaml_vector(const Eigen::Vector3d& x) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(x[i]);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

}  // namespace valvesim::preprocess
