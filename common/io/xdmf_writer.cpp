#include "common/io/xdmf_writer.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <utility>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/xml_text.hpp"

namespace valvesim::io {
namespace {

using Attributes = detail::XmlAttributes;
using detail::line_of;
using detail::xml_escape;
using detail::xml_unescape;

const char* const kAxisNames[3] = {"x", "y", "z"};

std::string with_leading_slash(const std::string& dataset) {
  return !dataset.empty() && dataset.front() == '/' ? dataset : "/" + dataset;
}

const char* center_name(XdmfAttribute::Center center) {
  return center == XdmfAttribute::Center::kCell ? "Cell" : "Node";
}

// ---- writing

// {nz, ny, nx} of a grid with `cells` cells (plus `extra` per axis: 1 for nodes), slowest
// first, then the vector component for a 3-component field.
std::vector<int> dimensions(const std::array<int, 3>& cells, int extra, int components = 1) {
  std::vector<int> dims = {cells[2] + extra, cells[1] + extra, cells[0] + extra};
  if (components == 3) dims.push_back(3);
  return dims;
}

std::string join(const std::vector<int>& dims) { return fmt::format("{}", fmt::join(dims, " ")); }

std::string data_item(const std::string& dims, const std::string& h5_file,
                      const std::string& dataset) {
  // No white space around the content: readers split "file:dataset" at the colon as is.
  return fmt::format(
      "<DataItem Dimensions=\"{}\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"HDF\">{}:{}</DataItem>",
      dims, xml_escape(h5_file), xml_escape(dataset));
}

void append_step_xml(std::string& xml, std::size_t index, const XdmfStep& step) {
  const std::string indent = "      ";
  xml += fmt::format("{}<Grid Name=\"step_{}\" GridType=\"Uniform\">\n", indent, index);
  xml += fmt::format("{}  <Time Value=\"{:.17g}\"/>\n", indent, step.time);
  xml += fmt::format("{}  <Topology TopologyType=\"3DRectMesh\" Dimensions=\"{}\"/>\n", indent,
                     join(dimensions(step.cells, 1)));
  xml += indent + "  <Geometry GeometryType=\"VXVYVZ\">\n";
  for (int axis = 0; axis < 3; ++axis) {
    xml +=
        indent + "    " +
        data_item(std::to_string(step.cells[axis] + 1), step.h5_file, step.node_coordinates[axis]) +
        "\n";
  }
  xml += indent + "  </Geometry>\n";
  for (const XdmfAttribute& a : step.attributes) {
    const int extra = a.center == XdmfAttribute::Center::kCell ? 0 : 1;
    const std::string dims = join(dimensions(step.cells, extra, a.components));
    xml += fmt::format("{}  <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n", indent,
                       xml_escape(a.name), a.components == 3 ? "Vector" : "Scalar",
                       center_name(a.center));
    xml += indent + "    " + data_item(dims, step.h5_file, a.dataset) + "\n";
    xml += indent + "  </Attribute>\n";
  }
  xml += indent + "</Grid>\n";
}

// ---- checks shared by add_step() and resume()

// Throws Error about `field` of a step of the series in `file` (line 0 when unknown).
[[noreturn]] void step_error(const std::filesystem::path& file, int line,
                             const std::string& problem, const std::string& field,
                             const std::string& value, const std::string& fix) {
  throw Error(problem, file_context(file, field, value, line), fix);
}

void check_step(const XdmfStep& step, const std::filesystem::path& file, int line) {
  if (!std::isfinite(step.time)) {
    step_error(file, line, "step time is not finite", "time", fmt::format("{}", step.time),
               "pass the simulation time of the step");
  }
  if (step.h5_file.empty()) {
    step_error(file, line, "the step names no HDF5 file", "h5_file", {},
               "give the HDF5 file's path relative to the .xdmf's folder");
  }
  if (step.h5_file.find(':') != std::string::npos) {
    step_error(file, line, "the HDF5 file name contains ':'", "h5_file", step.h5_file,
               "XDMF readers split \"file:dataset\" at the first ':'; choose a file name "
               "without one");
  }
  for (int axis = 0; axis < 3; ++axis) {
    const std::string field = fmt::format("cells[{}]", axis);
    if (step.cells[axis] < 1) {
      step_error(file, line,
                 fmt::format("the number of cells along {} is below 1", kAxisNames[axis]), field,
                 std::to_string(step.cells[axis]),
                 "give the cell counts nx, ny, nz of the grid, each at least 1");
    }
    if (step.node_coordinates[axis].empty()) {
      step_error(file, line,
                 fmt::format("no dataset is given for the {} node coordinates", kAxisNames[axis]),
                 fmt::format("node_coordinates[{}]", axis), {},
                 "give the HDF5 path of the 1-D dataset of cell-face coordinates");
    }
  }
  for (std::size_t i = 0; i < step.attributes.size(); ++i) {
    const XdmfAttribute& a = step.attributes[i];
    const std::string field = fmt::format("attributes[{}]", i);
    if (a.name.empty()) {
      step_error(file, line, "an attribute has no name", field + ".name", {},
                 "give each field the name ParaView should show");
    }
    if (a.components != 1 && a.components != 3) {
      step_error(file, line, fmt::format("attribute '{}' has {} components", a.name, a.components),
                 field + ".components", std::to_string(a.components),
                 "use 1 for a scalar field or 3 for a vector field");
    }
    if (a.dataset.empty()) {
      step_error(file, line, fmt::format("attribute '{}' names no dataset", a.name),
                 field + ".dataset", {}, "give the HDF5 path of the field's dataset");
    }
  }
}

void check_time_increases(double previous, double time, const std::filesystem::path& file,
                          int line) {
  if (!(time > previous)) {
    step_error(file, line,
               fmt::format("step time {:.17g} is not after the previous step's time {:.17g}", time,
                           previous),
               "time", fmt::format("{:.17g}", time),
               "add steps in increasing time; when restarting, resume the series with the "
               "restart time so later steps are dropped");
  }
}

// ---- reading back what rewrite() wrote

std::optional<std::string> attribute(const Attributes& attrs, const std::string& name) {
  for (const auto& [k, v] : attrs) {
    if (k == name) return v;
  }
  return std::nullopt;
}

// Pulls the pieces of one .xdmf out of its text; every error names the file and line.
class SeriesParser {
 public:
  SeriesParser(std::filesystem::path file, std::string text)
      : file_(std::move(file)), text_(std::move(text)) {}

  std::vector<XdmfStep> steps() {
    const std::size_t root = text_.find("<Xdmf");
    if (root == std::string::npos) fail(0, "no <Xdmf> element");
    if (text_.find("</Xdmf>", root) == std::string::npos) {
      fail(text_.size(), "file ends before </Xdmf> (truncated)");
    }
    const std::size_t collection = text_.find("<Grid", root);
    if (collection == std::string::npos ||
        attribute(tag(collection, "Grid").attrs, "CollectionType") != "Temporal") {
      fail(collection == std::string::npos ? root : collection,
           "no <Grid GridType=\"Collection\" CollectionType=\"Temporal\">");
    }
    std::vector<XdmfStep> out;
    for (std::size_t pos = text_.find("<Grid", collection + 1); pos != std::string::npos;
         pos = text_.find("<Grid", pos + 1)) {
      const std::size_t end = text_.find("</Grid>", pos);
      if (end == std::string::npos) fail(pos, "<Grid> without </Grid>");
      XdmfStep step = parse_step(pos, end);
      check_step(step, file_, line_of(text_, pos));
      if (!out.empty())
        check_time_increases(out.back().time, step.time, file_, line_of(text_, pos));
      out.push_back(std::move(step));
    }
    return out;
  }

 private:
  struct Tag {
    Attributes attrs;
    std::size_t end = 0;  ///< one past the closing '>'
  };

  [[noreturn]] void fail(std::size_t pos, const std::string& problem) const {
    throw Error(problem, file_context(file_, {}, {}, line_of(text_, pos)),
                "the .xdmf is not a series written by valvesim's XdmfSeriesWriter; restore it "
                "or start a new series");
  }

  Tag tag(std::size_t pos, const std::string& name) const {
    const std::size_t end = text_.find('>', pos);
    if (end == std::string::npos) fail(pos, "unterminated <" + name);
    const std::size_t body = pos + 1 + name.size();
    auto attrs = detail::parse_xml_attributes(text_.substr(body, end - body));
    if (!attrs) fail(pos, "malformed attributes of <" + name + ">");
    return {std::move(*attrs), end + 1};
  }

  // The first <name ...> in [from, to); fails if there is none.
  std::size_t find(const std::string& name, std::size_t from, std::size_t to) const {
    const std::size_t pos = text_.find("<" + name, from);
    if (pos == std::string::npos || pos >= to) fail(from, "step without <" + name + ">");
    return pos;
  }

  std::string required(const Tag& t, std::size_t pos, const std::string& name) const {
    auto value = attribute(t.attrs, name);
    if (!value) fail(pos, "missing attribute " + name);
    return *value;
  }

  std::vector<int> integers(const std::string& s, std::size_t pos) const {
    std::vector<int> out;
    std::istringstream in(s);
    for (std::string word; in >> word;) {
      int v = 0;
      const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
      if (ec != std::errc() || ptr != word.data() + word.size()) {
        fail(pos, "Dimensions=\"" + s + "\" is not a list of integers");
      }
      out.push_back(v);
    }
    return out;
  }

  // A <DataItem>: its Dimensions and "file:dataset" content.
  struct Item {
    std::vector<int> dims;
    std::string h5_file;
    std::string dataset;
  };

  Item data_item(std::size_t from, std::size_t to, XdmfStep& step) const {
    const std::size_t pos = find("DataItem", from, to);
    const Tag t = tag(pos, "DataItem");
    const std::size_t close = text_.find("</DataItem>", t.end);
    if (close == std::string::npos || close > to) fail(pos, "<DataItem> without </DataItem>");
    if (attribute(t.attrs, "Format") != "HDF") fail(pos, "<DataItem> is not Format=\"HDF\"");
    const std::string content = xml_unescape(text_.substr(t.end, close - t.end));
    const std::size_t colon = content.find(':');
    if (colon == std::string::npos) fail(pos, "<DataItem> content is not \"file.h5:/dataset\"");
    Item item{integers(required(t, pos, "Dimensions"), pos), content.substr(0, colon),
              content.substr(colon + 1)};
    if (step.h5_file.empty()) step.h5_file = item.h5_file;
    if (item.h5_file != step.h5_file) {
      fail(pos, "the step's data items name different HDF5 files ('" + step.h5_file + "', '" +
                    item.h5_file + "')");
    }
    return item;
  }

  XdmfStep parse_step(std::size_t begin, std::size_t end) const {
    XdmfStep step;
    if (attribute(tag(begin, "Grid").attrs, "GridType") != "Uniform") {
      fail(begin, "a step's <Grid> is not GridType=\"Uniform\"");
    }
    const std::size_t time_pos = find("Time", begin, end);
    const std::string time = required(tag(time_pos, "Time"), time_pos, "Value");
    char* parse_end = nullptr;
    step.time = std::strtod(time.c_str(), &parse_end);
    if (parse_end == time.c_str() || *parse_end != '\0') {
      fail(time_pos, "<Time Value=\"" + time + "\"> is not a number");
    }

    const std::size_t topo_pos = find("Topology", begin, end);
    const Tag topo = tag(topo_pos, "Topology");
    if (attribute(topo.attrs, "TopologyType") != "3DRectMesh") {
      fail(topo_pos, "<Topology> is not TopologyType=\"3DRectMesh\"");
    }
    const std::vector<int> nodes = integers(required(topo, topo_pos, "Dimensions"), topo_pos);
    if (nodes.size() != 3) fail(topo_pos, "<Topology> Dimensions are not three numbers");
    for (int axis = 0; axis < 3; ++axis) step.cells[axis] = nodes[2 - axis] - 1;

    const std::size_t geo_pos = find("Geometry", begin, end);
    if (attribute(tag(geo_pos, "Geometry").attrs, "GeometryType") != "VXVYVZ") {
      fail(geo_pos, "<Geometry> is not GeometryType=\"VXVYVZ\"");
    }
    std::size_t pos = geo_pos;
    for (int axis = 0; axis < 3; ++axis) {
      pos = find("DataItem", pos, end);
      const Item item = data_item(pos, end, step);
      if (item.dims != std::vector<int>{step.cells[axis] + 1}) {
        fail(pos, fmt::format("<DataItem> of the {} coordinates does not have {} values",
                              kAxisNames[axis], step.cells[axis] + 1));
      }
      step.node_coordinates[axis] = item.dataset;
      ++pos;
    }

    for (pos = text_.find("<Attribute", pos); pos != std::string::npos && pos < end;
         pos = text_.find("<Attribute", pos + 1)) {
      const Tag t = tag(pos, "Attribute");
      XdmfAttribute a;
      a.name = required(t, pos, "Name");
      const std::string type = required(t, pos, "AttributeType");
      const std::string center = required(t, pos, "Center");
      if (type != "Scalar" && type != "Vector") fail(pos, "AttributeType is not Scalar or Vector");
      if (center != "Cell" && center != "Node") fail(pos, "Center is not Cell or Node");
      a.components = type == "Vector" ? 3 : 1;
      a.center = center == "Cell" ? XdmfAttribute::Center::kCell : XdmfAttribute::Center::kNode;
      const Item item = data_item(t.end, end, step);
      const int extra = a.center == XdmfAttribute::Center::kCell ? 0 : 1;
      if (item.dims != dimensions(step.cells, extra, a.components)) {
        fail(pos, "the Dimensions of attribute '" + a.name + "' do not match the grid");
      }
      a.dataset = item.dataset;
      step.attributes.push_back(std::move(a));
    }
    return step;
  }

  std::filesystem::path file_;
  std::string text_;
};

std::vector<XdmfStep> read_series(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (!in) {
    throw Error("cannot read the file", file_context(path),
                "check that it is a readable file, not a folder");
  }
  return SeriesParser(path, buffer.str()).steps();
}

}  // namespace

XdmfSeriesWriter::XdmfSeriesWriter(std::filesystem::path xdmf_path) : path_(std::move(xdmf_path)) {
  rewrite();
}

XdmfSeriesWriter::XdmfSeriesWriter(std::filesystem::path xdmf_path, std::vector<XdmfStep> steps)
    : path_(std::move(xdmf_path)), steps_(std::move(steps)) {
  rewrite();
}

XdmfSeriesWriter XdmfSeriesWriter::resume(std::filesystem::path xdmf_path, double keep_until) {
  if (std::isnan(keep_until)) {
    throw Error("restart time is NaN", file_context(xdmf_path),
                "give the time the run restarts from");
  }
  std::error_code ec;
  if (!std::filesystem::exists(xdmf_path, ec)) return XdmfSeriesWriter(std::move(xdmf_path));
  std::vector<XdmfStep> steps = read_series(xdmf_path);
  std::erase_if(steps, [keep_until](const XdmfStep& s) { return s.time > keep_until; });
  return XdmfSeriesWriter(std::move(xdmf_path), std::move(steps));
}

void XdmfSeriesWriter::add_step(const XdmfStep& step) {
  check_step(step, path_, 0);
  if (!steps_.empty()) check_time_increases(steps_.back().time, step.time, path_, 0);
  const std::filesystem::path h5 = path_.parent_path() / step.h5_file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(h5, ec)) {
    throw Error("HDF5 file '" + h5.string() + "' of the step at time " +
                    fmt::format("{:.17g}", step.time) + " does not exist",
                file_context(path_, "h5_file", step.h5_file),
                "close the step's HDF5 file before adding it, and give its path relative to "
                "the .xdmf's folder");
  }
  XdmfStep stored = step;
  for (std::string& d : stored.node_coordinates) d = with_leading_slash(d);
  for (XdmfAttribute& a : stored.attributes) a.dataset = with_leading_slash(a.dataset);
  steps_.push_back(std::move(stored));
  try {
    rewrite();
  } catch (...) {
    steps_.pop_back();  // keep the object consistent with the file on disk
    throw;
  }
}

void XdmfSeriesWriter::rewrite() const {
  std::string xml = fmt::format(
      "<?xml version=\"1.0\"?>\n"
      "<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
      xml_escape(path_.stem().string()));
  for (std::size_t i = 0; i < steps_.size(); ++i) append_step_xml(xml, i, steps_[i]);
  xml +=
      "    </Grid>\n"
      "  </Domain>\n"
      "</Xdmf>\n";
  write_text_atomic(path_, xml);
}

}  // namespace valvesim::io
