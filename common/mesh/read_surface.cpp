// read_surface and write_surface_vtp: the surface file formats. STL is parsed here
// (ASCII and binary); .vtp / .vtu go through VTK's XML readers and writer, .msh through
// the gmsh API (session and lock shared with read_gmsh.cpp, VTK error capture and
// atomic output shared with valvesim_io).
//
// Binary STL layout (little-endian): an 80-byte header, a uint32 triangle count n, then
// n records of 50 bytes (normal and 3 vertices as 12 float32, a uint16 attribute), so a
// well-formed file has exactly 84 + 50 n bytes. That size test, then whether the file is
// plain text, not the header text, tells binary from ASCII: exporters often start binary
// headers with "solid" too.
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/vtk_error_capture.hpp"
#include "common/mesh/error_context.hpp"
#include "common/mesh/gmsh_session.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "common/mesh/vtk_cell_name.hpp"

namespace valvesim::mesh {
namespace {

using Triangle = std::array<std::int32_t, 3>;

constexpr int kGmshTriangle3 = 2;
constexpr int kGmshQuad4 = 3;
constexpr std::size_t kStlHeaderBytes = 84;
constexpr std::size_t kStlRecordBytes = 50;

const char* const kSupportedFormats =
    "give a surface as .stl (ASCII or binary), .vtp (VTK XML poly data), .vtu (VTK XML "
    "unstructured grid of triangles/quads) or .msh (gmsh)";
const char* const kStlFix =
    "the file is damaged or not an STL; export the surface again as ASCII or binary STL";

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// Vertex ids by exact coordinates (-0 and +0 are one vertex), in order of first use.
class VertexMerger {
 public:
  std::int32_t add(const Eigen::Vector3d& x, const ErrorContext& where) {
    const Key key{x.x() + 0.0, x.y() + 0.0, x.z() + 0.0};  // + 0.0 turns -0 into +0
    const auto [it, inserted] = ids_.try_emplace(key, static_cast<std::int32_t>(points_.size()));
    if (inserted) {
      if (points_.size() >= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
        throw Error("too many vertices for 32-bit ids", where, "split or coarsen the surface");
      }
      points_.push_back(x);
    }
    return it->second;
  }

  Eigen::Matrix3Xd points() const {
    Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(points_.size()));
    for (std::size_t i = 0; i < points_.size(); ++i) {
      out.col(static_cast<Eigen::Index>(i)) = points_[i];
    }
    return out;
  }

 private:
  using Key = std::array<double, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::size_t h = 0;
      for (double v : k) {
        h = (h * 1000003u) ^ std::hash<std::uint64_t>{}(std::bit_cast<std::uint64_t>(v));
      }
      return h;
    }
  };
  std::unordered_map<Key, std::int32_t, KeyHash> ids_;
  std::vector<Eigen::Vector3d> points_;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error("cannot open the file for reading", in_file(path),
                "check that you have read permission");
  }
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw Error("reading the file failed", in_file(path), "check the disk and read it again");
  }
  return bytes;
}

std::uint32_t little_u32(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

float little_float(const char* p) { return std::bit_cast<float>(little_u32(p)); }

SurfaceMesh read_binary_stl(const std::string& bytes, const std::string& path) {
  const ErrorContext where = in_file(path);
  const std::size_t n = little_u32(bytes.data() + 80);
  VertexMerger merger;
  SurfaceMesh surface;
  surface.triangles.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    const char* record = bytes.data() + kStlHeaderBytes + kStlRecordBytes * t;
    for (std::size_t v = 0; v < 3; ++v) {
      const char* x = record + 12 * (v + 1);  // skip the 12-byte normal
      surface.triangles[t][v] = merger.add(
          Eigen::Vector3d(little_float(x), little_float(x + 4), little_float(x + 8)), where);
    }
  }
  surface.points = merger.points();
  return surface;
}

/// Whitespace-separated words of one line.
std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > begin) words.push_back(line.substr(begin, i - begin));
  }
  return words;
}

std::string lower(std::string_view word) {
  std::string out(word);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

/// ASCII STL: solid name / { facet normal n / outer loop / vertex x y z (3x) / endloop /
/// endfacet } / endsolid name, possibly several solids; keywords case-insensitive.
SurfaceMesh read_ascii_stl(const std::string& text, const std::string& path) {
  enum class State { kOutside, kSolid, kFacet, kLoop, kLoopDone };
  State state = State::kOutside;
  VertexMerger merger;
  SurfaceMesh surface;
  Triangle tri{};
  int nvertex = 0;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const auto words = split_words(line);
    if (words.empty()) continue;
    const std::string key = lower(words[0]);
    const ErrorContext where = file_context(path, {}, {}, line_no);
    auto unexpected = [&](const std::string& expected) {
      throw Error("ASCII STL: expected " + expected + ", found '" + std::string(words[0]) + "'",
                  where, kStlFix);
    };
    switch (state) {
      case State::kOutside:
        if (key != "solid") unexpected("'solid'");
        state = State::kSolid;
        break;
      case State::kSolid:
        if (key == "endsolid") {
          state = State::kOutside;
        } else if (key == "facet") {
          state = State::kFacet;
        } else {
          unexpected("'facet' or 'endsolid'");
        }
        break;
      case State::kFacet:
        if (key != "outer" || words.size() < 2 || lower(words[1]) != "loop") {
          unexpected("'outer loop'");
        }
        state = State::kLoop;
        nvertex = 0;
        break;
      case State::kLoop:
        if (key == "endloop") {
          if (nvertex != 3) {
            throw Error("ASCII STL: the facet has " + std::to_string(nvertex) +
                            " vertices; STL facets are triangles with 3",
                        where, "triangulate the surface before exporting it as STL");
          }
          surface.triangles.push_back(tri);
          state = State::kLoopDone;
          break;
        }
        if (key != "vertex") unexpected("'vertex' or 'endloop'");
        if (words.size() != 4) {
          throw Error("ASCII STL: a vertex line needs 3 coordinates, found " +
                          std::to_string(words.size() - 1),
                      where, kStlFix);
        }
        if (nvertex >= 3) {
          throw Error("ASCII STL: the facet has more than 3 vertices", where,
                      "triangulate the surface before exporting it as STL");
        }
        {
          Eigen::Vector3d x;
          for (int k = 0; k < 3; ++k) {
            std::string_view word = words[static_cast<std::size_t>(k) + 1];
            if (!word.empty() && word.front() == '+') word.remove_prefix(1);
            const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), x[k]);
            if (ec != std::errc() || end != word.data() + word.size()) {
              throw Error("ASCII STL: vertex coordinate '" +
                              std::string(words[static_cast<std::size_t>(k) + 1]) +
                              "' is not a number",
                          where, kStlFix);
            }
          }
          tri[static_cast<std::size_t>(nvertex++)] = merger.add(x, where);
        }
        break;
      case State::kLoopDone:
        if (key != "endfacet") unexpected("'endfacet'");
        state = State::kSolid;
        break;
    }
  }
  if (state != State::kOutside) {
    throw Error("ASCII STL: the file ends inside a solid (no 'endsolid' after line " +
                    std::to_string(line_no) + ")",
                in_file(path), "the file is truncated; export the surface again");
  }
  surface.points = merger.points();
  return surface;
}

SurfaceMesh read_stl(const std::string& path) {
  const ErrorContext where = in_file(path);
  const std::string bytes = read_bytes(path);
  if (bytes.empty()) {
    throw Error("the file is empty", where, "export the surface again as ASCII or binary STL");
  }
  if (bytes.size() >= kStlHeaderBytes) {
    const std::uint64_t n = little_u32(bytes.data() + 80);
    if (bytes.size() == kStlHeaderBytes + kStlRecordBytes * n) return read_binary_stl(bytes, path);
  }
  // Not the size of a binary STL: ASCII if it is text that starts with "solid".
  const bool text = std::all_of(bytes.begin(), bytes.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return (c >= 32 && c < 127) || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v';
  });
  const auto first = split_words(std::string_view(bytes).substr(0, 256));
  if (text && !first.empty() && lower(first[0]) == "solid") return read_ascii_stl(bytes, path);
  if (bytes.size() < kStlHeaderBytes) {
    throw Error("the file has " + std::to_string(bytes.size()) +
                    " bytes: too short for a binary STL (84-byte header) and it does not start "
                    "with 'solid' like an ASCII STL",
                where, kStlFix);
  }
  const std::uint64_t n = little_u32(bytes.data() + 80);
  throw Error("binary STL: the header announces " + std::to_string(n) +
                  " triangles, which need 84 + 50 x " + std::to_string(n) + " = " +
                  std::to_string(kStlHeaderBytes + kStlRecordBytes * n) +
                  " bytes, but the file has " + std::to_string(bytes.size()),
              where, "the file is truncated or its triangle count is wrong; export it again");
}

/// Triangles of polygon `ids` (`what`: "cell 7"; valid point ids): a fan from the
/// first vertex whose fan triangles all turn the polygon's way (its Newell normal), so
/// convex polygons and quads with one reflex corner split correctly.
void split_polygon(const std::vector<std::int32_t>& ids, const Eigen::Matrix3Xd& points,
                   const std::string& what, const ErrorContext& where, std::vector<Triangle>& out) {
  const std::size_t n = ids.size();
  if (n < 3) {
    throw Error(what + " has " + std::to_string(n) + " points; a polygon needs at least 3", where,
                "remove the cell or triangulate the surface");
  }
  if (n == 3) {
    out.push_back({ids[0], ids[1], ids[2]});
    return;
  }
  const Eigen::Vector3d origin = points.col(ids[0]);  // near the polygon: little round-off
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    normal += (points.col(ids[i]) - origin).cross(points.col(ids[i + 1]) - origin);
  }
  for (std::size_t start = 0; start < n; ++start) {
    auto at = [&](std::size_t k) { return ids[(start + k) % n]; };
    bool all_positive = true;
    for (std::size_t k = 1; k + 1 < n && all_positive; ++k) {
      const Eigen::Vector3d a = points.col(at(0));
      const double turn = (points.col(at(k)) - a).cross(points.col(at(k + 1)) - a).dot(normal);
      all_positive = turn > 0.0;
    }
    if (!all_positive) continue;
    for (std::size_t k = 1; k + 1 < n; ++k) out.push_back({at(0), at(k), at(k + 1)});
    return;
  }
  throw Error(what + " (a polygon of " + std::to_string(n) +
                  " points) is degenerate or too far from convex to split into triangles",
              where, "triangulate the surface before saving it (ParaView 'Triangulate' filter)");
}

/// Point ids of VTK cell `cell`, checked against the number of points.
void vtk_cell_ids(const vtkIdType* pts, vtkIdType npts, Eigen::Index num_points, std::size_t cell,
                  const ErrorContext& where, std::vector<std::int32_t>& ids) {
  ids.clear();
  for (vtkIdType k = 0; k < npts; ++k) {
    if (pts[k] < 0 || pts[k] >= num_points) {
      throw Error("cell " + std::to_string(cell) + " refers to point " + std::to_string(pts[k]) +
                      ", outside [0, " + std::to_string(num_points) + ")",
                  where,
                  "correct the connectivity (point ids are 0-based and below the number "
                  "of points)");
    }
    ids.push_back(static_cast<std::int32_t>(pts[k]));
  }
}

Eigen::Matrix3Xd vtk_points(vtkPointSet* data) {
  Eigen::Matrix3Xd points(3, data->GetNumberOfPoints());
  for (vtkIdType p = 0; p < data->GetNumberOfPoints(); ++p) data->GetPoint(p, points.col(p).data());
  return points;
}

void check_vtk_size(vtkIdType npts, vtkIdType ncells, const ErrorContext& where) {
  if (npts > std::numeric_limits<std::int32_t>::max() ||
      ncells > std::numeric_limits<std::int32_t>::max()) {
    throw Error("too many points or cells for 32-bit ids", where, "split the surface");
  }
}

/// Runs a VTK XML reader on `path` with its messages going to `capture`.
void run_xml_reader(vtkXMLReader* reader, io::detail::VtkErrorCapture& capture,
                    const std::string& path, const std::string& kind) {
  capture.watch_xml_reader(reader);
  if (reader->CanReadFile(path.c_str()) == 0) {
    throw Error("the file is not a VTK XML " + kind, in_file(path),
                "save the surface as VTK XML '" + kind + "' (ParaView 'Save Data'), or give " +
                    "it the extension of its real format");
  }
  reader->SetFileName(path.c_str());
  reader->Update();
  if (capture.has_errors() || reader->GetErrorCode() != 0) {
    throw Error("VTK cannot read the file (" + capture.text() + ")", in_file(path),
                "check that the file is complete and was written by VTK or ParaView");
  }
}

SurfaceMesh read_vtp(const std::string& path) {
  const ErrorContext where = in_file(path);
  io::detail::VtkErrorCapture capture;
  vtkNew<vtkXMLPolyDataReader> reader;
  run_xml_reader(reader, capture, path, "PolyData");
  vtkPolyData* data = reader->GetOutput();
  check_vtk_size(data->GetNumberOfPoints(), data->GetNumberOfCells(), where);
  const vtkIdType others =
      data->GetNumberOfVerts() + data->GetNumberOfLines() + data->GetNumberOfStrips();
  if (others > 0) {
    throw Error("the file has cells other than polygons (" +
                    std::to_string(data->GetNumberOfVerts()) + " vertices, " +
                    std::to_string(data->GetNumberOfLines()) + " lines, " +
                    std::to_string(data->GetNumberOfStrips()) + " triangle strips)",
                where,
                "keep only the surface polygons: in ParaView apply 'Extract Surface' and "
                "'Triangulate', then save the result");
  }
  SurfaceMesh surface;
  surface.points = vtk_points(data);
  vtkCellArray* polys = data->GetPolys();
  std::vector<std::int32_t> ids;
  for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c) {
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    polys->GetCellAtId(c, npts, pts);
    vtk_cell_ids(pts, npts, surface.points.cols(), static_cast<std::size_t>(c), where, ids);
    split_polygon(ids, surface.points, "cell " + std::to_string(c), where, surface.triangles);
  }
  return surface;
}

SurfaceMesh read_vtu_surface(const std::string& path) {
  const ErrorContext where = in_file(path);
  io::detail::VtkErrorCapture capture;
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  run_xml_reader(reader, capture, path, "UnstructuredGrid");
  vtkUnstructuredGrid* grid = reader->GetOutput();
  const vtkIdType ncells = grid->GetNumberOfCells();
  check_vtk_size(grid->GetNumberOfPoints(), ncells, where);
  std::map<int, vtkIdType> other_types;
  for (vtkIdType c = 0; c < ncells; ++c) {
    const int type = grid->GetCellType(c);
    if (type != VTK_TRIANGLE && type != VTK_QUAD) ++other_types[type];
  }
  if (!other_types.empty()) {
    std::string found;
    for (const auto& [type, count] : other_types) {
      if (!found.empty()) found += ", ";
      found += std::to_string(count) + " " + detail::vtk_cell_type_name(type);
    }
    throw Error("the file has cells other than triangles and quads: " + found, where,
                "a surface .vtu may hold only VTK_TRIANGLE (5) and VTK_QUAD (9) cells; for a "
                "volume mesh apply ParaView's 'Extract Surface' and save that");
  }
  SurfaceMesh surface;
  surface.points = vtk_points(grid);
  std::vector<std::int32_t> ids;
  for (vtkIdType c = 0; c < ncells; ++c) {
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    grid->GetCellPoints(c, npts, pts);
    vtk_cell_ids(pts, npts, surface.points.cols(), static_cast<std::size_t>(c), where, ids);
    split_polygon(ids, surface.points, "cell " + std::to_string(c), where, surface.triangles);
  }
  return surface;
}

/// The surface of the model open in gmsh: 3-node triangles and split 4-node quadrangles.
SurfaceMesh read_open_gmsh_surface(const std::string& path) {
  const ErrorContext where = in_file(path);
  std::vector<int> types;
  gmsh::model::mesh::getElementTypes(types);
  std::vector<int> kept, other_surface;
  for (int type : types) {
    std::string name;
    int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
    std::vector<double> local;
    gmsh::model::mesh::getElementProperties(type, name, dim, order, num_nodes, local, num_primary);
    if (type == kGmshTriangle3 || type == kGmshQuad4) {
      kept.push_back(type);
    } else if (dim == 2) {
      other_surface.push_back(type);
    }
  }
  if (!other_surface.empty()) {
    const std::string found = detail::describe_elements(other_surface);
    throw Error(
        "the file has surface elements other than 3-node triangles and 4-node quadrangles (" +
            found + ")",
        where,
        "mesh the surface with first-order elements (Mesh.ElementOrder = 1, or "
        "'gmsh -2 -order 1 model.geo -o model.msh')");
  }
  if (kept.empty()) {
    throw Error("the file contains no 3-node triangles or 4-node quadrangles (found " +
                    detail::describe_elements(types) + ")",
                where,
                "mesh the surface in gmsh ('gmsh -2 model.geo -o model.msh'); if the file has "
                "physical groups, gmsh saves only their elements, so put the surfaces in a "
                "physical group or set Mesh.SaveAll = 1");
  }

  std::vector<std::size_t> node_tags;
  std::vector<double> coords, param;
  gmsh::model::mesh::getNodes(node_tags, coords, param, -1, -1, false, false);
  if (node_tags.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw Error("too many nodes for 32-bit ids", where, "split or coarsen the surface");
  }
  SurfaceMesh surface;
  surface.points.resize(3, static_cast<Eigen::Index>(node_tags.size()));
  std::unordered_map<std::size_t, std::int32_t> node_id;
  node_id.reserve(node_tags.size());
  for (std::size_t i = 0; i < node_tags.size(); ++i) {
    surface.points.col(static_cast<Eigen::Index>(i)) =
        Eigen::Vector3d(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]);
    node_id[node_tags[i]] = static_cast<std::int32_t>(i);
  }
  std::vector<std::int32_t> ids;
  for (int type : kept) {
    const std::size_t per_element = type == kGmshTriangle3 ? 3 : 4;
    std::vector<std::size_t> tags, nodes;
    gmsh::model::mesh::getElementsByType(type, tags, nodes);
    for (std::size_t e = 0; e < tags.size(); ++e) {
      ids.clear();
      for (std::size_t a = 0; a < per_element; ++a) {
        const auto it = node_id.find(nodes[per_element * e + a]);
        if (it == node_id.end()) {
          throw Error("element " + std::to_string(tags[e]) + " refers to node " +
                          std::to_string(nodes[per_element * e + a]) +
                          ", which the file does not define",
                      where, "regenerate the mesh file with gmsh");
        }
        ids.push_back(it->second);
      }
      split_polygon(ids, surface.points, "element " + std::to_string(tags[e]) + " (gmsh tag)",
                    where, surface.triangles);
    }
  }
  return surface;
}

SurfaceMesh read_msh(const std::string& path) {
  const ErrorContext where = in_file(path);
  const std::lock_guard<std::mutex> lock(detail::gmsh_mutex());
  const detail::GmshSession session;
  detail::open_in_gmsh(path, where,
                       "give a gmsh mesh file (.msh, format 2.2 or 4), e.g. written by "
                       "'gmsh -2 model.geo -o model.msh'");
  try {
    return read_open_gmsh_surface(path);
  } catch (const std::string& msg) {
    throw Error("gmsh failed while reading the mesh: " + msg, where,
                "check the file with 'gmsh " + path + "'");
  }
}

/// Drops the vertices no triangle uses, keeping the others in their order.
void drop_unused_vertices(SurfaceMesh& surface) {
  std::vector<std::int32_t> new_id(surface.num_points(), -1);
  for (const auto& tri : surface.triangles) {
    for (std::int32_t v : tri) new_id[static_cast<std::size_t>(v)] = 0;
  }
  std::int32_t next = 0;
  for (auto& id : new_id) {
    if (id == 0) id = next++;
  }
  if (next == surface.points.cols()) return;
  Eigen::Matrix3Xd kept(3, next);
  for (std::size_t v = 0; v < new_id.size(); ++v) {
    if (new_id[v] >= 0) kept.col(new_id[v]) = surface.points.col(static_cast<Eigen::Index>(v));
  }
  surface.points = std::move(kept);
  for (auto& tri : surface.triangles) {
    for (auto& v : tri) v = new_id[static_cast<std::size_t>(v)];
  }
}

vtkNew<vtkDoubleArray> to_vtk_array(const std::string& name, const Eigen::MatrixXd& values) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name.c_str());
  array->SetNumberOfComponents(static_cast<int>(values.rows()));
  array->SetNumberOfTuples(values.cols());
  // Column-major storage: one column (tuple) after the other, VTK's order.
  if (values.size() > 0) {
    std::memcpy(array->GetPointer(0), values.data(),
                static_cast<std::size_t>(values.size()) * sizeof(double));
  }
  return array;
}

void check_arrays(const std::map<std::string, Eigen::MatrixXd>& arrays, const std::string& kind,
                  Eigen::Index columns, const std::string& owners, bool vectors_only,
                  const std::string& path) {
  for (const auto& [name, values] : arrays) {
    const std::string field = kind + "_data." + name;
    if (name.empty()) {
      throw Error(kind + " data array has an empty name", file_context(path, field),
                  "give every array a name (ParaView shows it)");
    }
    if (values.cols() != columns) {
      throw Error(
          "array has " + std::to_string(values.cols()) + " columns, but the surface has " +
              std::to_string(columns) + " " + owners,
          file_context(path, field),
          "give one column per " + kind + " (" + (kind == "point" ? "vertex" : "triangle") + ")");
    }
    const bool rows_ok =
        vectors_only ? (values.rows() == 1 || values.rows() == 3) : values.rows() >= 1;
    if (!rows_ok) {
      throw Error("array has " + std::to_string(values.rows()) + " rows", file_context(path, field),
                  vectors_only ? "give 1 row (a scalar) or 3 rows (a vector) per vertex"
                               : "give at least 1 row (component) per triangle");
    }
  }
}

}  // namespace

SurfaceMesh read_surface(const std::string& path) {
  const ErrorContext where = in_file(path);
  const std::string ext = lower_extension(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(std::filesystem::exists(path, ec) ? "not a regular file" : "surface file not found",
                where, "check the path and the file name");
  }
  SurfaceMesh surface;
  if (ext == ".stl") {
    surface = read_stl(path);
  } else if (ext == ".vtp") {
    surface = read_vtp(path);
  } else if (ext == ".vtu") {
    surface = read_vtu_surface(path);
  } else if (ext == ".msh") {
    surface = read_msh(path);
  } else {
    throw Error("unsupported surface file extension '" + (ext.empty() ? "(none)" : ext) + "'",
                where, kSupportedFormats);
  }
  drop_unused_vertices(surface);
  surface.source = path;
  check_surface(surface, path);
  return surface;
}

void write_surface_vtp(const std::string& path, const SurfaceMesh& surface,
                       const SurfaceFields& fields) {
  const Eigen::Index np = surface.points.cols();
  const auto nt = static_cast<Eigen::Index>(surface.num_triangles());
  for (std::size_t t = 0; t < surface.num_triangles(); ++t) {
    for (std::int32_t v : surface.triangles[t]) {
      if (v < 0 || v >= np) {
        throw Error("triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) +
                        ", outside [0, " + std::to_string(np) + ")",
                    file_context(path, "triangles"),
                    "fix the code that built the surface (vertex ids are 0-based)");
      }
    }
  }
  check_arrays(fields.point_data, "point", np, "points", true, path);
  check_arrays(fields.cell_data, "cell", nt, "triangles", false, path);

  vtkNew<vtkDoubleArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(np);
  if (np > 0) {
    std::memcpy(coords->GetPointer(0), surface.points.data(),
                static_cast<std::size_t>(surface.points.size()) * sizeof(double));
  }
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(nt + 1);
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfValues(3 * nt);
  offsets->SetValue(0, 0);
  for (Eigen::Index t = 0; t < nt; ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      connectivity->SetValue(3 * t + static_cast<vtkIdType>(k),
                             surface.triangles[static_cast<std::size_t>(t)][k]);
    }
    offsets->SetValue(t + 1, 3 * (t + 1));
  }
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetPolys(polys);
  for (const auto& [name, values] : fields.point_data) {
    data->GetPointData()->AddArray(to_vtk_array(name, values));
  }
  for (const auto& [name, values] : fields.cell_data) {
    data->GetCellData()->AddArray(to_vtk_array(name, values));
  }

  vtkNew<vtkXMLPolyDataWriter> writer;
  io::detail::write_vtk_xml(writer, data, path);
}

}  // namespace valvesim::mesh
