// valvesim — the command line. Each subcommand is a real stage; later stages add
// their own (preprocess, solve, report, run, cohort, synth).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "common/core/allocator.hpp"
#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/core/progress.hpp"
#include "pipeline/case_command.hpp"
#include "pipeline/cohort_command.hpp"
#include "pipeline/preprocess_command.hpp"
#include "pipeline/process.hpp"
#include "pipeline/report_command.hpp"
#include "pipeline/run_command.hpp"
#include "pipeline/solve_command.hpp"
#include "pipeline/synth_command.hpp"
#include "pipeline/verify_command.hpp"
#include "valvesim/version.hpp"

#ifndef VALVESIM_DATA_DIR
#define VALVESIM_DATA_DIR "data"
#endif

namespace {

std::string default_data_dir() {
  if (const char* env = std::getenv("VALVESIM_DATA_DIR")) return env;
  return VALVESIM_DATA_DIR;
}

// This program's path, for the commands that start it again (mpirun, cohort jobs).
std::string self_executable(const char* argv0) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : self.string();
}

std::map<std::string, std::string> parse_sets(const std::vector<std::string>& sets) {
  std::map<std::string, std::string> out;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw valvesim::Error("expects name=value", {.field = "--set", .value = s},
                            "write e.g. --set nx=32");
    }
    out[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  valvesim::configure_allocator_for_solvers();
  CLI::App app{"valvesim — patient-specific heart-valve fluid-structure interaction"};
  app.set_version_flag("--version", std::string("valvesim ") + valvesim::kVersion);
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();

  auto* verify = app.add_subcommand(
      "verify", "run a verification suite and compare with published references");
  std::string suite, json_file, only, data_dir = default_data_dir(), verify_out;
  bool full = false;
  std::string suites_help;
  for (const auto& s : valvesim::verification_suites()) {
    suites_help += "\n  " + s.name + ":";
    for (const auto& c : s.cases) suites_help += " " + c;
  }
  verify->add_option("SUITE", suite, "suite name; suites and their cases:" + suites_help)
      ->required();
  verify->add_flag("--full", full, "run the full benchmark sizes (slow) instead of the CI sizes");
  verify->add_option("--json", json_file, "also write the results as JSON to this file");
  verify->add_option("--case", only, "run only this case of the suite");
  verify->add_option("--data", data_dir, "folder holding verify/<suite>/*.yaml")
      ->capture_default_str();
  verify->add_option("--output", verify_out, "write each case's result files under this folder");

  auto* kase = app.add_subcommand("case", "run a solver case from a YAML case file");
  std::string case_file, case_out;
  std::vector<std::string> sets;
  bool print_defaults = false;
  auto* case_file_opt = kase->add_option("FILE", case_file, "case file (.yaml)");
  auto* case_defaults_opt =
      kase->add_flag("--print-defaults", print_defaults,
                     "print every case-file key with its default, unit and help");
  auto* case_set_opt = kase->add_option(
      "--set", sets, "override a ${name:default} parameter of the case file (name=value)");
  auto* case_out_opt =
      kase->add_option("--output", case_out, "output folder (overrides output.folder)");
  case_defaults_opt->excludes(case_file_opt)->excludes(case_set_opt)->excludes(case_out_opt);

  auto* synth = app.add_subcommand(
      "synth", "write a synthetic patient (point cloud + ground truth) for a TAV, BAV or BHV");
  std::string synth_folder, synth_spec, synth_type;
  long synth_seed = -1;
  bool synth_force = false, synth_defaults = false;
  auto* synth_folder_opt = synth->add_option("FOLDER", synth_folder, "patient folder to create");
  auto* synth_spec_opt = synth->add_option(
      "--spec", synth_spec, "specification file (.yaml); `--print-defaults` lists its keys");
  auto* synth_type_opt =
      synth->add_option("--type", synth_type, "valve type, overriding the specification")
          ->check(CLI::IsMember({"tav", "bav", "bhv"}));
  auto* synth_seed_opt =
      synth->add_option("--seed", synth_seed, "random seed, overriding the specification")
          ->check(CLI::NonNegativeNumber);
  auto* synth_force_opt = synth->add_flag(
      "--force", synth_force, "replace an existing folder (once the new one is complete)");
  synth
      ->add_flag("--print-defaults", synth_defaults,
                 "print every specification key with its default, unit and help")
      ->excludes(synth_folder_opt)
      ->excludes(synth_spec_opt)
      ->excludes(synth_type_opt)
      ->excludes(synth_seed_opt)
      ->excludes(synth_force_opt);

  auto* pre = app.add_subcommand(
      "preprocess", "clean a patient's point clouds and find its valve frame and landmarks");
  std::string patient_folder;
  pre->add_option("PATIENT_DIR", patient_folder, "patient folder (with patient.yaml)");

  auto* solve = app.add_subcommand(
      "solve", "build the coupled valve-opening case from geometry/ and run it into results/");
  std::string solve_folder, solve_fidelity;
  double solve_end_time = -1;
  bool solve_dry_run = false;
  solve->add_option("PATIENT_DIR", solve_folder, "patient folder (with patient.yaml, geometry/)");
  solve
      ->add_option("--fidelity", solve_fidelity,
                   "preview, standard or fine (overrides patient.yaml solve.fidelity)")
      ->check(CLI::IsMember({"preview", "standard", "fine"}));
  solve
      ->add_option("--end-time", solve_end_time,
                   "simulated time in seconds (overrides patient.yaml solve.end_time)")
      ->check(CLI::PositiveNumber);
  solve->add_flag("--dry-run", solve_dry_run,
                  "write solve/case.yaml and print the case's size without running it");
  bool solve_resume = false;
  solve->add_flag("--resume", solve_resume,
                  "continue from results/checkpoint.h5 when solve/case.yaml is unchanged");

  auto* report = app.add_subcommand(
      "report", "compute the valve metrics of results/ and write report/ (HTML, JSON, HDF5)");
  std::string report_folder;
  report->add_option("PATIENT_DIR", report_folder, "patient folder (after `valvesim solve`)");

  // The report's child process for one leaflet image (VTK rendering needs an X display).
  auto* render = app.add_subcommand("render-leaflets", "");
  render->group("");  // internal: not listed in --help
  std::string render_vtu, render_png;
  double render_max = 1;
  int render_size = 420;
  render->add_option("VTU", render_vtu, "solid result (.vtu)")->required();
  render->add_option("PNG", render_png, "image to write")->required();
  render->add_option("--max", render_max, "top of the von Mises scale [Pa]")
      ->check(CLI::PositiveNumber);
  render->add_option("--size", render_size, "pixels")->check(CLI::Range(16, 8192));

  auto* run = app.add_subcommand(
      "run",
      "the whole pipeline for one patient: preprocess, solve, report (unchanged stages "
      "are skipped, an interrupted solve resumes)");
  std::string run_folder, run_from, run_fidelity;
  int run_np = 1;
  double run_end_time = -1;
  bool run_dry = false;
  run->add_option("PATIENT_DIR", run_folder, "patient folder (with patient.yaml)");
  run->add_option("--from", run_from, "rerun from this stage on")
      ->check(CLI::IsMember({"preprocess", "solve", "report"}));
  run->add_option("--np", run_np, "MPI ranks of the solve (launched with mpirun)")
      ->check(CLI::Range(1, 4096));
  run->add_option("--fidelity", run_fidelity, "preview, standard or fine")
      ->check(CLI::IsMember({"preview", "standard", "fine"}));
  run->add_option("--end-time", run_end_time, "simulated time in seconds")
      ->check(CLI::PositiveNumber);
  run->add_flag("--dry-run", run_dry, "print what would run and its estimated cost");

  auto* cohort = app.add_subcommand(
      "cohort", "run a cohort of patients and compare their groups (e.g. BAV and TAV)");
  std::string cohort_file, cohort_fidelity, cohort_out;
  int cohort_jobs = 0;
  double cohort_end_time = -1;
  bool cohort_slurm = false, cohort_collect = false;
  cohort->add_option("COHORT", cohort_file, "cohort file (.yaml; docs/cohort.md)");
  cohort->add_option("--jobs", cohort_jobs, "patients at once (default: cores / ranks)")
      ->check(CLI::Range(1, 1024));
  auto* slurm_flag = cohort->add_flag(
      "--slurm", cohort_slurm, "write a Slurm job array script (cohort.slurm) instead of running");
  cohort
      ->add_flag("--collect", cohort_collect,
                 "only build the comparison from the patients' reports (after a Slurm run)")
      ->excludes(slurm_flag);
  cohort->add_option("--fidelity", cohort_fidelity, "preview, standard or fine")
      ->check(CLI::IsMember({"preview", "standard", "fine"}));
  cohort->add_option("--end-time", cohort_end_time, "simulated time in seconds")
      ->check(CLI::PositiveNumber);
  cohort->add_option("--output", cohort_out, "output folder (default cohort/<name>)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with 0; every command-line error exits with 2, the
    // code of every other user error.
    return app.exit(e) == 0 ? 0 : 2;
  }
  // A write past the file-size limit (ulimit -f) fails with EFBIG and is reported like a
  // full disk, instead of killing the process half-way through a file.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    valvesim::log::init_from_environment();
    valvesim::log::set_level(log_level);
    // Under mpirun only rank 0 reports progress; the others print warnings and errors.
    if (!valvesim::is_root_process() && log_level != "debug" && log_level != "trace")
      valvesim::log::set_level("warn");
    if (verify->parsed()) {
      valvesim::VerifyOptions options;
      options.full = full;
      options.only = only;
      options.data_dir = (std::filesystem::path(data_dir) / "verify").string();
      options.output_dir = verify_out;
      return valvesim::run_verify(suite, options, json_file);
    }
    if (kase->parsed()) {
      if (print_defaults) {
        std::cout << valvesim::case_file_defaults();
        return 0;
      }
      if (case_file.empty()) {
        throw valvesim::Error(
            "no case file given", {.field = "FILE"},
            "run `valvesim case FILE.yaml`, or `valvesim case --print-defaults` for the format");
      }
      valvesim::log::set_progress_stage("case");
      return valvesim::run_case(case_file, parse_sets(sets), case_out);
    }
    if (pre->parsed()) return valvesim::run_preprocess_command(patient_folder);
    if (report->parsed())
      return valvesim::run_report_command(report_folder, self_executable(argv[0]));
    if (render->parsed())
      return valvesim::run_render_leaflets_command(render_vtu, render_png, render_max, render_size);
    if (cohort->parsed()) {
      valvesim::CohortCommandOptions options;
      options.jobs = cohort_jobs;
      options.slurm = cohort_slurm;
      options.collect = cohort_collect;
      options.fidelity = cohort_fidelity;
      if (cohort_end_time > 0) options.end_time = cohort_end_time;
      options.output = cohort_out;
      options.executable = self_executable(argv[0]);
      return valvesim::run_cohort_command(cohort_file, options);
    }
    if (run->parsed()) {
      valvesim::RunCommandOptions options;
      options.from = run_from;
      options.ranks = run_np;
      options.fidelity = run_fidelity;
      if (run_end_time > 0) options.end_time = run_end_time;
      options.dry_run = run_dry;
      options.executable = self_executable(argv[0]);
      return valvesim::run_pipeline_command(run_folder, options);
    }
    if (solve->parsed()) {
      valvesim::SolveCommandOptions options;
      options.fidelity = solve_fidelity;
      if (solve_end_time > 0) options.end_time = solve_end_time;
      options.dry_run = solve_dry_run;
      options.resume = solve_resume;
      // `run --np N` names its stage ("run: [2/3] solve") for the mpirun it starts.
      const char* stage = std::getenv("VALVESIM_PROGRESS_STAGE");
      valvesim::log::set_progress_stage(stage != nullptr ? stage : "solve");
      return valvesim::run_solve_command(solve_folder, options);
    }
    if (synth->parsed()) {
      if (synth_defaults) {
        std::cout << valvesim::synth_spec_defaults();
        return 0;
      }
      std::map<std::string, std::string> overrides;
      if (!synth_type.empty()) overrides["type"] = synth_type;
      if (synth_seed >= 0) overrides["seed"] = std::to_string(synth_seed);
      return valvesim::run_synth(synth_folder, synth_spec, overrides, synth_force);
    }
  } catch (const valvesim::Error& e) {
    valvesim::log::progress_done();  // the message on a line of its own
    std::fprintf(stderr, "valvesim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    valvesim::log::progress_done();
    std::fprintf(stderr, "valvesim: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
