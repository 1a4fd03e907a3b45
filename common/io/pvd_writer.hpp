#pragma once
// valvesim::io::PvdWriter — ParaView time series (.pvd collection files).
//
// VTK 9.1 has no .pvd writer; the format is a few lines of XML:
//
//   <?xml version="1.0"?>
//   <VTKFile type="Collection" version="0.1" byte_order="LittleEndian">
//     <Collection>
//       <DataSet timestep="0.001" part="0" file="fields/step_000001.vtu"/>
//     </Collection>
//   </VTKFile>
//
// File paths are stored relative to the .pvd's folder, so a results folder can be
// moved or copied as a whole. Times are printed with 17 significant digits (exact
// round trip of a double). The whole .pvd is rewritten atomically after each add(),
// so a run killed at any moment leaves a valid .pvd listing the steps completed.
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace valvesim::io {

/// Writes (atomically) a collection of datasets shown together at time 0, one part each
/// (part = index), file paths as given (relative to the .pvd's folder, '/' separated).
/// @throws valvesim::Error if the file cannot be written.
void write_parts_pvd(const std::filesystem::path& pvd_path, const std::vector<std::string>& files);

class PvdWriter {
 public:
  struct Entry {
    double time = 0.0;
    std::string file;  ///< relative to the .pvd's folder, '/' separated
    int part = 0;
  };

  /// Starts a new series: writes an empty collection to `pvd_path` at once (so an
  /// unwritable location fails before any work is done), replacing an existing file.
  /// @throws valvesim::Error if the file cannot be written.
  explicit PvdWriter(std::filesystem::path pvd_path);

  /// Continues a series written earlier (e.g. by a run that is being restarted):
  /// re-reads `pvd_path`, drops entries with time > restart_time, and rewrites it.
  /// @throws valvesim::Error naming the file if it is missing or not a .pvd collection.
  static PvdWriter resume(const std::filesystem::path& pvd_path,
                          double restart_time = std::numeric_limits<double>::infinity());

  /// Adds a dataset at `time` and rewrites the .pvd. `dataset` is a path as the
  /// program sees it (absolute, or relative to the working directory), usually the
  /// path just given to write_vtu; it is stored relative to the .pvd's folder.
  /// @throws valvesim::Error if time is not finite or not greater than the last entry's
  ///         time, if the dataset file does not exist, or if the .pvd cannot be written.
  void add(double time, const std::filesystem::path& dataset);

  const std::filesystem::path& path() const { return path_; }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  PvdWriter(std::filesystem::path pvd_path, std::vector<Entry> entries);
  void rewrite() const;

  std::filesystem::path path_;
  std::vector<Entry> entries_;
};

}  // namespace valvesim::io
