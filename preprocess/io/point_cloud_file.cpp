#include "preprocess/io/point_cloud_file.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Point_set_3.h>
#include <CGAL/Point_set_3/IO.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/vtk_points.hpp"
#include "common/mesh/surface_mesh.hpp"

namespace valvesim::preprocess {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using PointSet = CGAL::Point_set_3<Kernel::Point_3>;

std::string extension_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Error unknown_extension(const std::filesystem::path& path) {
  return Error("unknown point-cloud format '" + path.extension().string() + "'", file_context(path),
               "use a .ply, .csv, .xyz, .txt, .vtp, .vtu, .vtk or .stl file");
}

/// Points and labels from a VTK file (points of any dataset, point array `label`).
LabelledPointCloud read_vtk(const std::filesystem::path& path) {
  const io::VtkPointsFile f = io::read_vtk_points(path);
  LabelledPointCloud cloud;
  cloud.points = f.points;
  if (cloud.points.cols() == 0) {
    throw Error("the file has no points", file_context(path), "export the cloud again");
  }
  for (Eigen::Index i = 0; i < cloud.points.cols(); ++i) {
    if (!cloud.points.col(i).allFinite()) {
      throw Error("point " + std::to_string(i) + " has a non-finite coordinate", file_context(path),
                  "remove or repair that point");
    }
  }
  for (std::size_t i = 0; i < f.label.size(); ++i) {
    const double l = f.label[i];
    if (!std::isfinite(l) || l != std::round(l) || std::abs(l) > 1e9) {
      throw Error(
          "point " + std::to_string(i) + " has the label " + std::to_string(l) + ", not an integer",
          file_context(path, "label"), "store the labels as integers");
    }
    cloud.labels.push_back(static_cast<int>(l));
  }
  return cloud;
}

/// The vertices of an STL surface (duplicates merged), without labels.
LabelledPointCloud read_stl(const std::filesystem::path& path) {
  const mesh::SurfaceMesh s = mesh::read_surface(path.string());
  LabelledPointCloud cloud;
  cloud.points = s.points;
  return cloud;
}

template <class T>
bool read_labels(PointSet& set, std::vector<int>& labels) {
  auto [map, found] = set.template property_map<T>("label");
  if (!found) return false;
  labels.reserve(set.size());
  for (auto index : set) labels.push_back(static_cast<int>(map[index]));
  return true;
}

/// Bytes of one value of a PLY scalar type (0 for an unknown type name).
std::size_t ply_type_size(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

/// What the PLY header says about the vertices, checked before CGAL sees the file (CGAL's
/// reader trusts the header: a property before any element, for one, is undefined
/// behaviour there).
struct PlyHeader {
  std::string format;          ///< ascii, binary_little_endian or binary_big_endian
  long long vertices = 0;      ///< count announced by `element vertex N`
  std::size_t properties = 0;  ///< vertex properties
  std::size_t record = 0;      ///< bytes of one binary vertex (without list properties)
  bool listed = false;         ///< the vertex has a list property
  bool vertex_first = false;   ///< the vertex element is the file's first element
  int lines = 0;               ///< header lines, end_header included
  std::streamoff body = 0;     ///< byte offset of the data after end_header
  std::string vertex_only;     ///< a header with the format and the vertex element only
};

/// Reads and checks the header: "ply", a known format, elements with counts, properties of
/// known types inside an element, end_header, a vertex element with x, y and z, and no more
/// vertices than the file's size can hold. @throws Error naming the file (and the line).
PlyHeader read_ply_header(const std::filesystem::path& path) {
  const std::string fix = "export the cloud again as PLY with vertex properties x, y, z";
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line)) throw Error("the file is empty", file_context(path), fix);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "ply") {
    throw Error("does not start with the line 'ply': not a PLY file (another format, or damaged)",
                file_context(path), fix);
  }
  PlyHeader h;
  h.lines = 1;
  bool header_done = false, in_vertex = false, any_element = false, found_vertex = false;
  bool has_xyz[3] = {false, false, false};
  std::string coordinate_type;
  std::set<std::string> vertex_names;
  const auto bad_line = [&](const std::string& what) {
    return Error(what, file_context(path, "", line, h.lines), fix);
  };
  while (std::getline(in, line)) {
    ++h.lines;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "end_header") {
      header_done = true;
      break;
    }
    if (word == "format") {
      h.vertex_only += line + "\n";
      words >> h.format;
      if (h.format != "ascii" && h.format != "binary_little_endian" &&
          h.format != "binary_big_endian") {
        throw bad_line("unknown PLY format '" + h.format + "'");
      }
    } else if (word == "element") {
      std::string name;
      long long count = -1;
      if (!(words >> name >> count) || count < 0) {
        throw bad_line("an element line needs a name and a count");
      }
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (found_vertex) throw bad_line("a second vertex element");
        found_vertex = true;
        h.vertex_first = !any_element;
        h.vertices = count;
        h.vertex_only += line + "\n";
      }
      any_element = true;
    } else if (word == "property") {
      if (!any_element) throw bad_line("a property before any element");
      std::string type, name;
      if (!(words >> type >> name)) throw bad_line("a property line needs a type and a name");
      if (type == "list") {
        std::string item_type;
        if (ply_type_size(name) == 0 || !(words >> item_type >> name) ||
            ply_type_size(item_type) == 0) {
          throw bad_line("a list property needs a known count type, item type and a name");
        }
        if (in_vertex) h.listed = true;
      } else if (ply_type_size(type) == 0) {
        throw bad_line("unknown property type '" + type + "'");
      }
      if (in_vertex) {
        // CGAL reads coordinates and normals as floating point only.
        static const std::set<std::string> real_valued = {"x", "y", "z", "nx", "ny", "nz"};
        if (real_valued.count(name) && type != "float" && type != "double" && type != "float32" &&
            type != "float64") {
          throw bad_line("the vertex property '" + name + "' is of type '" + type +
                         "'; coordinates and normals must be float or double");
        }
        // CGAL reads x, y and z (and nx, ny, nz) all as the type of the float ones.
        if (real_valued.count(name)) {
          const std::string real = (type == "float" || type == "float32") ? "float" : "double";
          if (coordinate_type.empty()) coordinate_type = real;
          if (real != coordinate_type) {
            throw bad_line("the vertex property '" + name + "' is " + real +
                           ", other coordinates are " + coordinate_type +
                           "; give x, y, z (and nx, ny, nz) one type");
          }
        }
        if (!vertex_names.insert(name).second) {
          throw bad_line("the vertex has two properties named '" + name + "'");
        }
        h.vertex_only += line + "\n";
        ++h.properties;
        h.record += ply_type_size(type);
        for (int k = 0; k < 3; ++k) has_xyz[k] = has_xyz[k] || name == std::string(1, "xyz"[k]);
      }
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      throw bad_line("unknown header keyword '" + word + "'");
    }
  }
  if (!header_done) {
    throw Error("the header has no end_header line (truncated, or not a PLY file)",
                file_context(path), fix);
  }
  if (h.format.empty()) throw Error("the header has no format line", file_context(path), fix);
  if (!found_vertex || h.vertices == 0) {
    throw Error("the header declares no vertices ('element vertex N' missing or N = 0)",
                file_context(path), fix);
  }
  if (!has_xyz[0] || !has_xyz[1] || !has_xyz[2]) {
    throw Error("the vertices have no x, y and z properties", file_context(path), fix);
  }
  if (!h.vertex_first || h.listed) {
    throw Error(std::string(h.listed ? "the vertex element has a list property"
                                     : "the vertex element is not the file's first element") +
                    "; valvesim reads PLY point clouds whose first element is the vertex "
                    "element with scalar properties",
                file_context(path),
                "export the points only (no faces), e.g. with MeshLab or ParaView, as PLY");
  }
  h.vertex_only = "ply\n" + h.vertex_only + "end_header\n";
  h.body = in.tellg();
  in.seekg(0, std::ios::end);
  const long long bytes = static_cast<long long>(in.tellg() - h.body);
  // Each vertex takes at least a value and a separator per property (ascii), or its
  // record (binary).
  const long long least = h.format == "ascii" ? 2 * static_cast<long long>(h.properties)
                                              : static_cast<long long>(h.record);
  if (h.vertices > bytes / std::max(1LL, least)) {
    if (h.format != "ascii" && !h.listed && h.vertex_first) {
      throw Error("the header announces " + std::to_string(h.vertices) + " vertices of " +
                      std::to_string(h.record) + " bytes each, but " + std::to_string(bytes) +
                      " bytes follow the header (truncated)",
                  file_context(path), fix);
    }
    throw Error("the header announces " + std::to_string(h.vertices) + " vertices, more than the " +
                    std::to_string(bytes) +
                    " bytes after it can hold (truncated, or a wrong count)",
                file_context(path), fix);
  }
  return h;
}

/// Why CGAL could not read a PLY file whose header is sound: for an ascii file the first
/// vertex line whose values are missing, not numbers or not finite, or the end of the file
/// before the last vertex.
Error ply_body_error(const std::filesystem::path& path, const PlyHeader& h) {
  const std::string fix = "export the cloud again as PLY with vertex properties x, y, z";
  if (h.format == "ascii" && !h.listed && h.vertex_first) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(h.body);
    std::string line;
    int line_number = h.lines;
    for (long long v = 0; v < h.vertices; ++v) {
      if (!std::getline(in, line)) {
        return Error("the header announces " + std::to_string(h.vertices) +
                         " vertices, but the file ends after " + std::to_string(v) + " (truncated)",
                     file_context(path), fix);
      }
      ++line_number;
      std::istringstream values(line);
      std::string value;
      std::size_t count = 0;
      while (values >> value) {
        char* end = nullptr;
        const double x = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0') {
          return Error("'" + value + "' is not a number", file_context(path, "", line, line_number),
                       "fix or remove this vertex");
        }
        if (!std::isfinite(x)) {
          return Error("has a non-finite value '" + value + "'",
                       file_context(path, "", line, line_number), "fix or remove this vertex");
        }
        ++count;
      }
      if (count < h.properties && in.peek() == std::char_traits<char>::eof()) {
        return Error("the file ends inside vertex " + std::to_string(v + 1) + " of the " +
                         std::to_string(h.vertices) + " the header announces (truncated)",
                     file_context(path, "", line, line_number), fix);
      }
      if (count != h.properties) {
        return Error("has " + std::to_string(count) + " values, the vertex has " +
                         std::to_string(h.properties) + " properties",
                     file_context(path, "", line, line_number), "fix or remove this vertex");
      }
    }
  }
  return Error("is not a readable PLY point cloud (damaged data after the header)",
               file_context(path), fix);
}

LabelledPointCloud read_ply(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open the point-cloud file", file_context(path), "check the path");
  const PlyHeader header = read_ply_header(path);
  // CGAL sees the vertices only: the checked header of the vertex element and its data (a
  // binary file: the vertices' records; ascii: their lines). Other elements (faces, with
  // list counts CGAL would trust) are not read.
  std::string vertices = header.vertex_only;
  in.seekg(header.body);
  if (header.format == "ascii") {
    std::string line;
    for (long long v = 0; v < header.vertices && std::getline(in, line); ++v) {
      vertices += line + "\n";
    }
  } else {
    const auto bytes = static_cast<std::size_t>(header.vertices) * header.record;
    const std::size_t start = vertices.size();
    vertices.resize(start + bytes);
    in.read(vertices.data() + start, static_cast<std::streamsize>(bytes));
    vertices.resize(start + static_cast<std::size_t>(in.gcount()));
  }
  std::istringstream vertex_stream(vertices, std::ios::binary);
  PointSet set;
  bool read = false;
  {
    // CGAL reports its own parse failures on std::cerr; the error below says more.
    std::ostringstream cgal_messages;
    std::streambuf* const cerr = std::cerr.rdbuf(cgal_messages.rdbuf());
    try {
      read = CGAL::IO::read_PLY(vertex_stream, set);
    } catch (const std::exception&) {
      read = false;  // CGAL's own checks (assertions, sizes) on data it cannot read
    } catch (...) {
      std::cerr.rdbuf(cerr);
      throw;
    }
    std::cerr.rdbuf(cerr);
  }
  if (!read || set.size() == 0) throw ply_body_error(path, header);
  LabelledPointCloud cloud;
  cloud.points.resize(3, static_cast<Eigen::Index>(set.size()));
  Eigen::Index i = 0;
  for (auto index : set) {
    const auto& p = set.point(index);
    cloud.points.col(i) = Eigen::Vector3d(p.x(), p.y(), p.z());
    if (!cloud.points.col(i).allFinite()) {
      throw Error("vertex " + std::to_string(i) + " has a non-finite coordinate",
                  file_context(path), "remove or repair that point");
    }
    ++i;
  }
  read_labels<std::int32_t>(set, cloud.labels) || read_labels<std::uint32_t>(set, cloud.labels) ||
      read_labels<std::int16_t>(set, cloud.labels) ||
      read_labels<std::uint16_t>(set, cloud.labels) ||
      read_labels<std::int8_t>(set, cloud.labels) || read_labels<std::uint8_t>(set, cloud.labels);
  return cloud;
}

LabelledPointCloud read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open the point-cloud file", file_context(path), "check the path");
  std::string line;
  int line_number = 0;
  std::vector<Eigen::Vector3d> points;
  std::vector<int> labels;
  // Columns: from a header (the first line that is not blank or a comment and does not
  // start with a number), by name; without one, x, y, z[, label] by position.
  std::array<int, 4> column{0, 1, 2, 3};  // x, y, z, label (-1: none)
  bool first = true;
  int columns = -1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto begin = line.find_first_not_of(" \t");
    if (begin == std::string::npos || line[begin] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<std::string> words;
    for (std::string w; fields >> w;) words.push_back(w);
    if (first) {
      first = false;
      const char c = line[begin];
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        column = {-1, -1, -1, -1};
        const std::array<const char*, 4> names{"x", "y", "z", "label"};
        for (std::size_t i = 0; i < words.size(); ++i) {
          std::string w = words[i];
          std::transform(w.begin(), w.end(), w.begin(),
                         [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
          for (std::size_t k = 0; k < 4; ++k) {
            if (w == names[k]) column[k] = static_cast<int>(i);
          }
        }
        if (column[0] < 0 || column[1] < 0 || column[2] < 0) {
          throw Error("the header names no x, y and z columns",
                      file_context(path, {}, line, line_number),
                      "name the columns x, y, z (and label), or leave the header out");
        }
        columns = static_cast<int>(words.size());
        continue;
      }
      columns = static_cast<int>(words.size());
      if (columns < 3 || columns > 4) {
        throw Error("expects x, y, z and optionally a label per line, found " +
                        std::to_string(columns) + " values",
                    file_context(path, {}, line, line_number), "fix the file or add a header");
      }
      if (columns == 3) column[3] = -1;
    }
    if (static_cast<int>(words.size()) != columns) {
      throw Error("has " + std::to_string(words.size()) + " values, the file's lines have " +
                      std::to_string(columns),
                  file_context(path, {}, line, line_number), "fix or remove this line");
    }
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      const std::string& w = words[static_cast<std::size_t>(column[static_cast<std::size_t>(k)])];
      x[k] = std::strtod(w.c_str(), &end);
      if (end == w.c_str() || *end != '\0') {
        throw Error("'" + w + "' is not a number", file_context(path, {}, line, line_number),
                    "fix or remove this line");
      }
    }
    if (!x.allFinite()) {
      throw Error("has a non-finite coordinate", file_context(path, {}, line, line_number),
                  "fix or remove this point");
    }
    if (column[3] >= 0) {
      const std::string& w = words[static_cast<std::size_t>(column[3])];
      char* end = nullptr;
      const double label = std::strtod(w.c_str(), &end);
      if (end == w.c_str() || *end != '\0' || label != std::floor(label) || std::abs(label) > 1e9) {
        throw Error("expects an integer label, found '" + w + "'",
                    file_context(path, "label", line, line_number), "fix this line");
      }
      labels.push_back(static_cast<int>(label));
    }
    points.push_back(x);
  }
  if (points.empty()) {
    throw Error("holds no points", file_context(path), "check that the file is complete");
  }
  LabelledPointCloud cloud;
  cloud.points.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud.points.col(static_cast<Eigen::Index>(i)) = points[i];
  }
  cloud.labels = std::move(labels);
  return cloud;
}

}  // namespace

void write_point_cloud(const std::filesystem::path& path, const LabelledPointCloud& cloud,
                       const std::string& comment) {
  if (cloud.labels.size() != cloud.size()) {
    throw Error("the cloud has " + std::to_string(cloud.size()) + " points but " +
                    std::to_string(cloud.labels.size()) + " labels",
                file_context(path), "give one label per point");
  }
  const std::string ext = extension_of(path);
  if (ext != ".ply" && ext != ".csv") throw unknown_extension(path);
  io::AtomicFile out(path);
  {
    std::ofstream os(out.temp_path(), std::ios::binary);
    if (!os) {
      throw Error("cannot write the point-cloud file", file_context(path),
                  "check that the folder is writable");
    }
    if (ext == ".ply") {
      PointSet set;
      set.reserve(cloud.size());
      auto [label_map, created] = set.add_property_map<std::int32_t>("label", 0);
      (void)created;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d x = cloud.points.col(static_cast<Eigen::Index>(i));
        const auto index = *set.insert(Kernel::Point_3(x.x(), x.y(), x.z()));
        label_map[index] = cloud.labels[i];
      }
      CGAL::IO::set_mode(os, CGAL::IO::ASCII);
      if (!CGAL::IO::write_PLY(os, set, comment, CGAL::parameters::stream_precision(10))) {
        throw Error("writing the PLY file failed", file_context(path), "check the disk");
      }
    } else {
      os << "x,y,z,label\n";
      os.precision(10);
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d x = cloud.points.col(static_cast<Eigen::Index>(i));
        os << x.x() << ',' << x.y() << ',' << x.z() << ',' << cloud.labels[i] << '\n';
      }
    }
    if (!os.flush()) {
      throw Error("writing the point-cloud file failed", file_context(path), "check the disk");
    }
  }
  out.commit();
}

LabelledPointCloud read_point_cloud(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    throw Error("the point-cloud file does not exist", file_context(path), "check the path");
  }
  const std::string ext = extension_of(path);
  if (ext == ".ply") return read_ply(path);
  if (ext == ".csv" || ext == ".xyz" || ext == ".txt") return read_csv(path);
  if (ext == ".vtp" || ext == ".vtu" || ext == ".vtk") return read_vtk(path);
  if (ext == ".stl") return read_stl(path);
  throw unknown_extension(path);
}

}  // namespace valvesim::preprocess
