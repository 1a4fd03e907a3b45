#include "pipeline/run_command.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <fmt/format.h>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/core/progress.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/checksum.hpp"
#include "pipeline/preprocess_command.hpp"
#include "pipeline/report_command.hpp"
#include "pipeline/solve_command.hpp"
#include "preprocess/patient_file.hpp"
#include "solver/valve/valve_case.hpp"
#include "valvesim/version.hpp"

extern char** environ;

namespace valvesim {

namespace fs = std::filesystem;

namespace {

const std::array<const char*, 3> kStages = {"preprocess", "solve", "report"};

// The checksum of a stage's inputs: its files' names and checksums, its settings and the
// software version. Missing files enter as "missing".
std::string inputs_checksum(const fs::path& folder, const std::vector<fs::path>& files,
                            const std::string& settings) {
  std::string text = std::string("valvesim ") + kVersion + "\n" + settings + "\n";
  for (const fs::path& f : files) {
    const fs::path p = folder / f;
    text += f.string() + " " +
            (fs::exists(p) ? fmt::format("{:016x}", io::file_checksum(p)) : "missing") + "\n";
  }
  return fmt::format("{:016x}", io::text_checksum(text));
}

std::vector<fs::path> stage_inputs(const std::string& stage, const preprocess::PatientFile& p) {
  if (stage == "preprocess") {
    std::vector<fs::path> files = {"patient.yaml"};
    for (const auto& c : p.clouds) files.push_back(fs::relative(c.file, p.folder));
    if (p.landmarks) files.push_back(fs::relative(*p.landmarks, p.folder));
    return files;
  }
  if (stage == "solve") {
    return {"patient.yaml", "geometry/frame.yaml", "geometry/lumen.vtp", "geometry/leaflets.vtu"};
  }
  return {"results/solve.complete", "results/coupling.csv", "results/fluid.xdmf",
          "results/solid/solid.pvd", "solve/case.yaml"};
}

fs::path stage_output(const std::string& stage) {
  if (stage == "preprocess") return "geometry/frame.yaml";
  if (stage == "solve") return "results/solve.complete";
  return "report/metrics.json";
}

struct Record {
  fs::path file;
  std::map<std::string, std::string> values;  // "<stage>" (finished) / "<stage>-started"

  void load() {
    if (!fs::exists(file)) return;
    try {
      const YAML::Node n = YAML::LoadFile(file.string());
      for (const auto& kv : n) values[kv.first.as<std::string>()] = kv.second.as<std::string>();
    } catch (const YAML::Exception&) {
      log::warn("run: {} is damaged; every stage runs again", file.string());
      values.clear();
    }
  }
  void save() const {
    std::string text =
        "# valvesim run: checksums of each stage's inputs when it last started / finished\n";
    for (const auto& [k, v] : values) text += k + ": \"" + v + "\"\n";
    fs::create_directories(file.parent_path());
    io::write_text_atomic(file, text);
  }
};

int spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    throw Error("cannot start " + args[0], {.field = "--np"},
                "install Open MPI's mpirun (cmake/install-deps.sh) or run with --np 1");
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

int run_pipeline_command(const std::string& folder_arg, const RunCommandOptions& options) {
  if (folder_arg.empty()) {
    throw Error("no patient folder given", {.field = "PATIENT_DIR"},
                "run `valvesim run PATIENT_DIR` (a folder with patient.yaml; docs/run.md)");
  }
  const fs::path folder(folder_arg);
  const preprocess::PatientFile patient = preprocess::read_patient_file(folder);
  std::size_t first = 0;
  if (!options.from.empty()) {
    while (first < kStages.size() && options.from != kStages[first]) ++first;
  }
  std::string solve_settings = "fidelity " + options.fidelity;
  if (options.end_time) solve_settings += fmt::format(" end_time {:.17g}", *options.end_time);

  Record record{folder / ".valvesim" / "stages.yaml", {}};
  record.load();
  log::info("run: patient '{}' ({}) in {}{}", patient.id, patient.valve_type, folder.string(),
            options.dry_run ? " (dry run)" : "");
  bool earlier_runs = false;  // a dry run: a stage before this one would run
  for (std::size_t i = 0; i < kStages.size(); ++i) {
    const std::string stage = kStages[i];
    const std::string settings = stage == "solve" ? solve_settings : "";
    const std::string inputs = inputs_checksum(folder, stage_inputs(stage, patient), settings);
    const bool done = record.values[stage] == inputs && fs::exists(folder / stage_output(stage));
    const std::string banner = fmt::format("run: [{}/3] {}", i + 1, stage);
    if (i < first) {
      log::info("{}: skipped (--from {})", banner, options.from);
      continue;
    }
    const bool forced = !options.from.empty() && i == first;
    if (done && !forced && !(options.dry_run && earlier_runs)) {
      log::info("{}: up to date (inputs unchanged since it finished), skipped", banner);
      continue;
    }
    earlier_runs = true;
    const bool resume = stage == "solve" && !forced && record.values["solve-started"] == inputs &&
                        fs::exists(folder / "results" / "checkpoint.h5");
    if (options.dry_run) {
      std::string cost;
      if (stage == "solve" && fs::exists(folder / "geometry" / "frame.yaml")) {
        // Estimate: cells x steps x ~8 subiterations x 1.3e-5 s per cell and subiteration
        // on one rank (the bundled TAV's preview measured 6.5e-6 s on 2 ranks, docs/run.md).
        SolveCommandOptions so;
        so.fidelity = options.fidelity;
        so.end_time = options.end_time;
        const valve::ValveCaseSettings s = valvesim::solve_settings(patient.solve, so);
        const valve::ValveCase c =
            valve::make_valve_case(valve::read_valve_geometry(folder / "geometry"), s);
        const double steps = std::ceil(s.end_time / s.fidelity.max_time_step);
        const double seconds =
            static_cast<double>(c.summary.total_cells()) * steps * 8 * 1.3e-5 / options.ranks;
        cost = fmt::format(" ({} cells, >= {:.0f} steps: about {:.0f} min on {} rank{})",
                           c.summary.total_cells(), steps, seconds / 60, options.ranks,
                           options.ranks > 1 ? "s" : "");
      } else if (stage == "solve") {
        cost = " (its size is known once preprocess has run)";
      } else if (stage == "preprocess") {
        cost = " (about 5-30 s)";
      }
      log::info("{}: would {}{}", banner, resume ? "resume from results/checkpoint.h5" : "run",
                cost);
      continue;
    }
    log::info("{}: {}", banner, resume ? "resuming from results/checkpoint.h5" : "running");
    int status = 0;
    log::set_progress_stage(banner);
    if (stage == "preprocess") {
      status = run_preprocess_command(folder.string());
    } else if (stage == "solve") {
      record.values["solve-started"] = inputs;
      record.save();
      if (options.ranks > 1) {
        std::vector<std::string> args = {"mpirun",           "-np",   std::to_string(options.ranks),
                                         options.executable, "solve", folder.string()};
        if (log::progress_enabled()) {
          // mpirun hands rank 0 a pipe, not this terminal: the status line is asked for.
          args.insert(args.begin() + 3,
                      {"-x", "VALVESIM_PROGRESS=1", "-x", "VALVESIM_PROGRESS_STAGE=" + banner});
        }
        if (!options.fidelity.empty()) args.insert(args.end(), {"--fidelity", options.fidelity});
        if (options.end_time) {
          args.insert(args.end(), {"--end-time", fmt::format("{:.17g}", *options.end_time)});
        }
        if (resume) args.push_back("--resume");
        status = spawn(args);
      } else {
        SolveCommandOptions so;
        so.fidelity = options.fidelity;
        so.end_time = options.end_time;
        so.resume = resume;
        status = run_solve_command(folder.string(), so);
      }
    } else {
      status = run_report_command(folder.string(), options.executable);
    }
    if (status != 0) {
      log::error("{} failed (exit status {}); rerun the same command to continue", banner, status);
      return status;
    }
    // The record holds the inputs as they were when the stage started.
    record.values[stage] = inputs;
    record.save();
    // A rerun stage makes the later ones out of date through their inputs' checksums.
  }
  if (!options.dry_run) {
    log::info("run: done; the report is {}", (folder / "report" / "report.html").string());
  }
  return 0;
}

}  // namespace valvesim
