#include "pipeline/cohort_command.hpp"

#include <fcntl.h>
#include <fnmatch.h>
#include <spawn.h>
#include <sys/wait.h>

#include <fmt/format.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "common/config/parse.hpp"
#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "pipeline/synth_command.hpp"
#include "postprocess/report/cohort_report.hpp"

extern char** environ;

namespace valvesim {

namespace fs = std::filesystem;

namespace {

config::Schema cohort_schema() {
  config::Schema patient;
  patient.string("path", config::optional, "a patient folder (relative to the cohort file)")
      .string("glob", config::optional,
              "patient folders matching a pattern (* ? [..] in the last component)")
      .string("synth", config::optional,
              "a synthetic patient: its `valvesim synth` specification (relative to the cohort "
              "file), made into OUTPUT/patients/<name of the file> when it is not there")
      .string("group", config::required, "the patient's group, e.g. TAV or BAV");
  config::Schema run;
  run.string("fidelity", "preview", "preview, standard or fine", {"preview", "standard", "fine"})
      .real("end_time", config::optional, "s", "simulated time (default: patient.yaml's)",
            config::Range::positive())
      .integer("np", 1, "MPI ranks per patient's solve", config::IntegerRange{1, 4096});
  config::Schema s;
  s.string("name", config::required, "the cohort's name (its output folder cohort/<name>)")
      .list("patients", patient, "patients with their groups", config::required)
      .string_list("metrics", postprocess::default_cohort_metrics(),
                   "summary metrics compared (keys of report/metrics.json, docs/report.md)")
      .section("run", run, "how each patient runs (`valvesim run`)");
  return s;
}

// The last line of a log that says "error".
std::string last_error(const fs::path& log) {
  std::ifstream in(log);
  std::string line, found;
  while (std::getline(in, line)) {
    if (line.find("error") != std::string::npos) found = line;
  }
  return found.empty() ? "see " + log.string() : found;
}

pid_t spawn_logged(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error("cannot start " + args[0], {}, "check the installation");
  return pid;
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

int run_cohort_command(const std::string& file, const CohortCommandOptions& options) {
  if (file.empty()) {
    throw Error("no cohort file given", {.field = "COHORT.yaml"},
                "run `valvesim cohort COHORT.yaml` (docs/cohort.md)");
  }
  const config::Node root = config::parse_file(file, cohort_schema());
  const fs::path base = fs::absolute(file).parent_path();
  const std::string name = root.string("name");
  const fs::path output =
      options.output.empty() ? fs::path("cohort") / name : fs::path(options.output);
  std::vector<postprocess::CohortPatient> patients;
  for (const config::Node& p : root.list("patients")) {
    if (int(p.has("path")) + int(p.has("glob")) + int(p.has("synth")) != 1) {
      throw Error("a patient needs exactly one of `path`, `glob` and `synth`", p.where(),
                  "write {path: FOLDER, group: G}, {glob: \"tav-*\", group: G} or "
                  "{synth: spec.yaml, group: G}");
    }
    std::vector<fs::path> folders;
    if (p.has("synth")) {
      const fs::path spec = base / p.string("synth");
      if (!fs::exists(spec)) {
        throw Error("the specification " + spec.string() + " does not exist", p.where("synth"),
                    "check the path (relative to the cohort file)");
      }
      const fs::path folder = fs::absolute(output) / "patients" / spec.stem();
      if (!fs::exists(folder / "patient.yaml")) {
        log::info("cohort: making the synthetic patient {} from {}", folder.string(),
                  spec.string());
        run_synth(folder.string(), spec.string(), {}, false);
      }
      folders.push_back(folder);
    } else if (p.has("path")) {
      folders.push_back(fs::weakly_canonical(base / p.string("path")));
    } else {
      const fs::path pattern = base / p.string("glob");
      const fs::path dir = pattern.parent_path();
      if (fs::is_directory(dir)) {
        for (const auto& e : fs::directory_iterator(dir)) {
          if (e.is_directory() && fs::exists(e.path() / "patient.yaml") &&
              fnmatch(pattern.filename().c_str(), e.path().filename().c_str(), 0) == 0) {
            folders.push_back(fs::weakly_canonical(e.path()));
          }
        }
      }
      std::sort(folders.begin(), folders.end());
      if (folders.empty()) {
        throw Error("the pattern matches no patient folder (with patient.yaml)", p.where("glob"),
                    "check the pattern (relative to the cohort file)");
      }
    }
    for (const fs::path& f : folders) {
      if (!fs::exists(f / "patient.yaml")) {
        throw Error("has no patient.yaml: " + f.string(), p.where("path"),
                    "give a patient folder (docs/patient-folder.md)");
      }
      patients.push_back({f, p.string("group"), "ok", ""});
    }
  }
  const config::Node run = root.section("run");
  std::vector<std::string> run_args = {
      "run", "", "--fidelity",
      options.fidelity.empty() ? run.string("fidelity") : options.fidelity};
  const int np = static_cast<int>(run.integer("np"));
  if (np > 1) run_args.insert(run_args.end(), {"--np", std::to_string(np)});
  const std::optional<double> end_time =
      options.end_time
          ? options.end_time
          : (run.has("end_time") ? std::optional<double>(run.real("end_time")) : std::nullopt);
  if (end_time) run_args.insert(run_args.end(), {"--end-time", fmt::format("{:.17g}", *end_time)});
  log::info(
      "cohort '{}': {} patients in {} groups, output {}", name, patients.size(),
      [&] {
        std::set<std::string> g;
        for (const auto& p : patients) g.insert(p.group);
        return g.size();
      }(),
      output.string());

  if (options.slurm) {
    // A job array for the user to submit; the report comes from `--collect` afterwards.
    std::string script = "#!/bin/bash\n# valvesim cohort '" + name +
                         "': one array task per patient (docs/cohort.md). Submit with\n"
                         "#   sbatch " +
                         (output / "cohort.slurm").string() +
                         "\n# then build the comparison with\n#   valvesim cohort " +
                         quote(fs::absolute(file).string()) + " --collect\n";
    script += fmt::format("#SBATCH --job-name=valvesim-{}\n#SBATCH --array=0-{}\n", name,
                          patients.size() - 1);
    script += fmt::format("#SBATCH --ntasks={}\n#SBATCH --output={}/logs/%a.log\n", np,
                          fs::absolute(output).string());
    script += "patients=(\n";
    for (const auto& p : patients) script += "  " + quote(p.folder.string()) + "\n";
    script += ")\n";
    std::string args;
    for (std::size_t k = 2; k < run_args.size(); ++k) args += " " + quote(run_args[k]);
    script += "exec " + quote(options.executable) + " run \"${patients[$SLURM_ARRAY_TASK_ID]}\"" +
              args + "\n";
    fs::create_directories(output / "logs");
    io::write_text_atomic(output / "cohort.slurm", script);
    log::info(
        "cohort: wrote {} ({} array tasks); submit it with sbatch, then run `valvesim "
        "cohort {} --collect`",
        (output / "cohort.slurm").string(), patients.size(), file);
    return 0;
  }

  if (!options.collect) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const int jobs = options.jobs > 0 ? options.jobs : std::max(1, static_cast<int>(cores) / np);
    fs::create_directories(output / "logs");
    log::info("cohort: running the patients, {} at a time (logs in {})", jobs,
              (output / "logs").string());
    std::map<pid_t, std::size_t> running;
    std::size_t next = 0, finished = 0;
    auto wait_one = [&] {
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      const auto it = running.find(pid);
      if (it == running.end()) return;
      const std::size_t i = it->second;
      running.erase(it);
      ++finished;
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      const fs::path log = output / "logs" / (patients[i].folder.filename().string() + ".log");
      if (code != 0) {
        patients[i].status = "failed";
        patients[i].reason = fmt::format("exit status {}: {}", code, last_error(log));
        log::warn("cohort: [{}/{}] {} failed ({}); continuing", finished, patients.size(),
                  patients[i].folder.filename().string(), patients[i].reason);
      } else {
        log::info("cohort: [{}/{}] {} done", finished, patients.size(),
                  patients[i].folder.filename().string());
      }
    };
    while (next < patients.size() || !running.empty()) {
      while (next < patients.size() && static_cast<int>(running.size()) < jobs) {
        std::vector<std::string> args = {options.executable};
        args.insert(args.end(), run_args.begin(), run_args.end());
        args[2] = patients[next].folder.string();
        const fs::path log = output / "logs" / (patients[next].folder.filename().string() + ".log");
        running[spawn_logged(args, log)] = next;
        log::info("cohort: started {} ({})", patients[next].folder.filename().string(),
                  patients[next].group);
        ++next;
      }
      wait_one();
    }
  }
  std::vector<std::string> metrics = root.string_list("metrics");
  const int ok = postprocess::write_cohort_report(output, name, patients, metrics);
  log::info(
      "cohort: {} of {} patients with a report; wrote {} (cohort.csv, cohort.h5, "
      "cohort.html)",
      ok, patients.size(), output.string());
  return 0;
}

}  // namespace valvesim
