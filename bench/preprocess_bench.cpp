// valvesim_bench_preprocess: the whole preprocess stage of a synthetic patient of about
// --points points (default 50 000; issue 6: goal <= 60 s on one core), per step, against a
// baseline measured in the same run: one k-nearest-neighbour pass (CGAL k-d tree, k = 16)
// over the same cloud, the elementary operation of every cleaning step. See bench/README.md.
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "preprocess/patient_file.hpp"
#include "preprocess/preprocess_stage.hpp"
#include "preprocess/synth/synth_spec.hpp"
#include "preprocess/synth/synthetic_patient.hpp"

namespace {

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace valvesim;
  CLI::App app{"valvesim_bench_preprocess: the preprocess stage of a synthetic patient"};
  long points = 50000;
  std::string type = "tav", json_file;
  app.add_option("--points", points, "about this many points in the cloud")->capture_default_str();
  app.add_option("--type", type, "tav, bav or bhv")->capture_default_str();
  app.add_option("--json", json_file, "also write the results as JSON");
  CLI11_PARSE(app, argc, argv);
  log::set_level("warn");
  try {
    namespace fs = std::filesystem;
    const fs::path folder =
        fs::temp_directory_path() / ("valvesim-bench-preprocess-" + std::to_string(::getpid()));
    // The default patient has about 17 300 points at 0.5 mm; the count goes as 1/spacing^2.
    const double spacing = 0.5 * std::sqrt(17300.0 / static_cast<double>(points));
    const std::string spec_text =
        "type: " + type + "\ncloud: {spacing: " + std::to_string(spacing) + " mm}\n";
    const synth::SynthSpec spec = synth::parse_synth_spec(spec_text, "bench");
    const auto summary = synth::write_synthetic_patient(folder, spec, true);

    auto t0 = std::chrono::steady_clock::now();
    const preprocess::PatientFile patient = preprocess::read_patient_file(folder);
    const preprocess::PreprocessInput input = preprocess::load_patient_input(patient);
    const double t_read = seconds(t0);
    t0 = std::chrono::steady_clock::now();
    const preprocess::PreprocessResult result = preprocess::run_preprocess(input);
    const double t_run = seconds(t0);
    t0 = std::chrono::steady_clock::now();
    preprocess::write_geometry(folder, input, result);
    const double t_write = seconds(t0);
    const double total = t_read + t_run + t_write;

    // Baseline: one kNN pass over the whole cloud.
    Eigen::Matrix3Xd all(3, 0);
    for (const auto& s : input.structures) {
      const auto n = all.cols();
      all.conservativeResize(3, n + s.points.cols());
      all.rightCols(s.points.cols()) = s.points;
    }
    t0 = std::chrono::steady_clock::now();
    const double mean_spacing = preprocess::average_spacing(all, 16);
    const double t_knn = seconds(t0);

    std::map<std::string, double> step_seconds;
    for (const auto& c : result.cleaned) {
      for (const auto& step : c.steps) step_seconds[step.name] += step.seconds;
    }
    std::printf(
        "valvesim_bench_preprocess: %s patient, %zu points (spacing %.3f mm; mean kNN "
        "distance %.3f mm), one core\n",
        type.c_str(), summary.points, spacing, mean_spacing);
    std::printf("%-34s %10s %12s\n", "step", "time [s]", "/ kNN pass");
    auto row = [&](const char* name, double t) {
      std::printf("%-34s %10.3f %12.2f\n", name, t, t / t_knn);
    };
    row("read + check (patient.yaml, PLY)", t_read);
    for (const auto& [name, t] : step_seconds) row(name.c_str(), t);
    row("valve frame and landmarks", result.frame_seconds);
    row("leaflet and root B-spline fits", result.fit_seconds);
    row("meshes (leaflet hexahedra, lumen)", result.mesh_seconds);
    row("write geometry/ (STEP, meshes, h5)", t_write);
    row("whole stage", total);
    row("baseline: one kNN pass (k = 16)", t_knn);
    std::printf("throughput: %.0f points/s; issue 6 goal: whole stage <= 60 s for 50k points: %s\n",
                static_cast<double>(summary.points) / total, total <= 60.0 ? "met" : "NOT met");
    if (!json_file.empty()) {
      nlohmann::json j = {{"points", summary.points},
                          {"spacing_mm", spacing},
                          {"read_s", t_read},
                          {"frame_s", result.frame_seconds},
                          {"fit_s", result.fit_seconds},
                          {"mesh_s", result.mesh_seconds},
                          {"write_s", t_write},
                          {"total_s", total},
                          {"baseline_knn_s", t_knn},
                          {"ratio_total_to_knn", total / t_knn},
                          {"steps_s", step_seconds}};
      io::write_text_atomic(json_file, j.dump(2) + "\n");
    }
    std::error_code ec;
    std::filesystem::remove_all(folder, ec);
  } catch (const Error& e) {
    std::fprintf(stderr, "valvesim_bench_preprocess: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
