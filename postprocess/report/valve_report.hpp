#pragma once
// valvesim::postprocess — the report stage (`valvesim report PATIENT_DIR`, docs/report.md):
// reads the solve stage's files (PATIENT/solve/case.yaml and leaflets.vtu, PATIENT/results/:
// the solid's .vtu series, the fluid's field files, probes.csv, coupling.csv), computes the
// valve metrics of docs/metrics.md over time and writes PATIENT/report/metrics.json,
// metrics.h5 and report.html. Reads files only (never solver internals); VTK, HDF5 and JSON
// stay in the .cpp.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::postprocess {

/// The free edge of leaflet `leaflet` (cell set leaflet-<L>, node sets free-edge-<L> and
/// commissures-<L> of a solid-shell mesh whose hexahedra run 0-3 -> 4-7 through the
/// thickness) as the ordered mid-surface node pairs from one commissure to the other:
/// {bottom node, top node} per point. Throws std::invalid_argument naming the leaflet when
/// the sets are missing or do not form one chain.
std::vector<std::array<std::int32_t, 2>> ordered_free_edge(const mesh::VolumeMesh& mesh,
                                                           const std::string& leaflet);

/// One value of a series per output time (NaN where undefined, e.g. a jet before any
/// forward flow).
struct MetricSeries {
  std::string name;  ///< key in metrics.json / metrics.h5
  std::string unit;
  std::string description;
  std::vector<double> values;
};

/// An image of the report: PNG bytes, or empty with the reason in `skipped`.
struct ReportImage {
  std::string title;    ///< e.g. "axial velocity, mid-plane y = 0"
  std::string event;    ///< "opening", "full opening" or "peak flow"
  double time = 0;      ///< [s] of the output shown
  std::string png;      ///< PNG bytes
  std::string legend;   ///< inline SVG colour bar
  std::string skipped;  ///< why there is no image
};

/// A leaflet result to render (by `valvesim render-leaflets`, which needs an X display).
struct LeafletFrame {
  std::string event;
  double time = 0;            ///< [s]
  std::filesystem::path vtu;  ///< results/solid/solid_NNNNNN.vtu
  double vm_max = 0;          ///< [Pa] top of the colour scale (same for every frame)
};

struct ValveReport {
  std::string patient_id, valve_type, software;
  std::vector<std::string> leaflets;
  std::vector<double> solid_time;   ///< [s] the solid's output times
  std::vector<MetricSeries> solid;  ///< goa, aspect ratio, stresses per leaflet
  std::vector<double> fluid_time;   ///< [s] the fluid's field times
  std::vector<MetricSeries> fluid;  ///< flow rate, jet
  std::vector<double> step_time;    ///< [s] every coupled step
  std::vector<MetricSeries> steps;  ///< subiterations, pressure drop
  /// Summary values (name -> value in the stated unit) with their units and definitions.
  std::vector<std::array<std::string, 3>> summary_text;  ///< name, value, definition
  std::map<std::string, double> summary;                 ///< name -> value (SI or stated)
  std::vector<std::string> notes;                        ///< what could not be computed, and why
  /// Where each leaflet's largest von Mises stress sits at full opening: the region and the
  /// cell centroid in the valve frame (reference configuration) [m].
  struct StressLocation {
    std::string leaflet, region;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double value = 0;  ///< [kPa]
  };
  std::vector<StressLocation> stress_locations;
  /// Axial velocity on the mid-plane and the sinotubular-junction plane at opening, full
  /// opening and peak flow (nearest field output), then the leaflet renderings.
  std::vector<ReportImage> images;
  std::vector<LeafletFrame> leaflet_frames;  ///< to render, at the same events
};

/// The inline SVG colour bar (`unit` label) of the stress colours over [0, vm_max] (in the
/// unit shown: kPa).
std::string stress_legend(double vm_max_kpa);

/// Computes the report of PATIENT_DIR (after `valvesim solve`). Throws Error naming the
/// missing file and the command that writes it.
ValveReport compute_valve_report(const std::filesystem::path& patient_folder);

/// Writes PATIENT_DIR/report/{metrics.json, metrics.h5, report.html} (staged: the folder
/// appears complete or not at all).
void write_valve_report(const std::filesystem::path& patient_folder, const ValveReport& report);

}  // namespace valvesim::postprocess
