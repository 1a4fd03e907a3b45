#include "common/io/pvd_writer.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/xml_text.hpp"

namespace valvesim::io {
namespace {

using detail::line_of;
using detail::xml_escape;

std::filesystem::path absolute_normal(const std::filesystem::path& p) {
  return std::filesystem::absolute(p).lexically_normal();
}

std::vector<PvdWriter::Entry> parse_pvd(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error("time-series file not found", file_context(path),
                "check the path, or start a new series instead of resuming one");
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (!in) {
    throw Error("cannot read the file", file_context(path), "check the file's read permission");
  }
  const std::string text = buffer.str();
  const char* const fix =
      "the .pvd is not a VTK collection written by valvesim or ParaView; restore it or start a "
      "new series";

  const std::size_t root = text.find("<VTKFile");
  if (root == std::string::npos) throw Error("no <VTKFile> element", file_context(path), fix);
  const std::size_t root_end = text.find('>', root);
  const auto root_attrs = detail::parse_xml_attributes(
      text.substr(root + 8, root_end == std::string::npos ? 0 : root_end - root - 8));
  bool is_collection = false;
  if (root_attrs) {
    for (const auto& [k, v] : *root_attrs) is_collection |= (k == "type" && v == "Collection");
  }
  if (!is_collection) {
    throw Error("<VTKFile> is not of type=\"Collection\"",
                file_context(path, {}, {}, line_of(text, root)), fix);
  }
  if (text.find("</VTKFile>") == std::string::npos) {
    throw Error("file ends before </VTKFile> (truncated)", file_context(path), fix);
  }

  std::vector<PvdWriter::Entry> entries;
  for (std::size_t pos = text.find("<DataSet", root); pos != std::string::npos;
       pos = text.find("<DataSet", pos + 1)) {
    const int line = line_of(text, pos);
    const std::size_t end = text.find('>', pos);
    if (end == std::string::npos)
      throw Error("unterminated <DataSet", file_context(path, {}, {}, line), fix);
    const auto parsed = detail::parse_xml_attributes(text.substr(pos + 8, end - pos - 8));
    if (!parsed)
      throw Error("malformed <DataSet> attributes", file_context(path, {}, {}, line), fix);
    const detail::XmlAttributes& attrs = *parsed;
    PvdWriter::Entry e;
    bool has_time = false;
    bool has_file = false;
    for (const auto& [k, v] : attrs) {
      if (k == "timestep") {
        char* parse_end = nullptr;
        e.time = std::strtod(v.c_str(), &parse_end);
        has_time = parse_end != v.c_str() && *parse_end == '\0' && std::isfinite(e.time);
        if (!has_time) {
          throw Error("timestep is not a finite number", file_context(path, "timestep", v, line),
                      fix);
        }
      } else if (k == "part") {
        e.part = std::atoi(v.c_str());
      } else if (k == "file") {
        e.file = v;
        has_file = !v.empty();
      }
    }
    if (!has_time || !has_file) {
      throw Error("<DataSet> needs both timestep and file attributes",
                  file_context(path, {}, {}, line), fix);
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

}  // namespace

PvdWriter::PvdWriter(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) { rewrite(); }

PvdWriter::PvdWriter(std::filesystem::path pvd_path, std::vector<Entry> entries)
    : path_(std::move(pvd_path)), entries_(std::move(entries)) {
  rewrite();
}

PvdWriter PvdWriter::resume(const std::filesystem::path& pvd_path, double restart_time) {
  if (std::isnan(restart_time)) {
    throw Error("restart time is NaN", file_context(pvd_path),
                "give the time the run restarts from");
  }
  std::vector<Entry> entries = parse_pvd(pvd_path);
  std::erase_if(entries, [restart_time](const Entry& e) { return e.time > restart_time; });
  return PvdWriter(pvd_path, std::move(entries));
}

void PvdWriter::add(double time, const std::filesystem::path& dataset) {
  if (!std::isfinite(time)) {
    throw Error("time step is not finite", file_context(path_, "timestep", fmt::format("{}", time)),
                "pass the simulation time of the dataset");
  }
  if (!entries_.empty() && !(time > entries_.back().time)) {
    throw Error(fmt::format("time {:.17g} is not after the last entry's time {:.17g}", time,
                            entries_.back().time),
                file_context(path_, "timestep", fmt::format("{:.17g}", time)),
                "add datasets in increasing time; when restarting, resume the series with the "
                "restart time so later entries are dropped");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(dataset, ec)) {
    throw Error("dataset '" + dataset.string() + "' does not exist", file_context(path_),
                "write the dataset before adding it to the time series");
  }
  std::filesystem::path folder = absolute_normal(path_).parent_path();
  std::filesystem::path relative = absolute_normal(dataset).lexically_relative(folder);
  if (relative.empty()) relative = absolute_normal(dataset);
  entries_.push_back(Entry{time, relative.generic_string(), 0});
  try {
    rewrite();
  } catch (...) {
    entries_.pop_back();  // keep the object consistent with the file on disk
    throw;
  }
}

namespace {

void write_collection(const std::filesystem::path& path,
                      const std::vector<PvdWriter::Entry>& entries) {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const PvdWriter::Entry& e : entries) {
    xml += fmt::format("    <DataSet timestep=\"{:.17g}\" part=\"{}\" file=\"{}\"/>\n", e.time,
                       e.part, xml_escape(e.file));
  }
  xml += "  </Collection>\n</VTKFile>\n";
  write_text_atomic(path, xml);
}

}  // namespace

void PvdWriter::rewrite() const { write_collection(path_, entries_); }

void write_parts_pvd(const std::filesystem::path& pvd_path, const std::vector<std::string>& files) {
  std::vector<PvdWriter::Entry> entries;
  for (std::size_t i = 0; i < files.size(); ++i) {
    entries.push_back({0.0, files[i], static_cast<int>(i)});
  }
  write_collection(pvd_path, entries);
}

}  // namespace valvesim::io
