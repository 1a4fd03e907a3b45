#include "pipeline/report_command.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "postprocess/report/images.hpp"
#include "postprocess/report/valve_report.hpp"

extern char** environ;

namespace valvesim {

namespace fs = std::filesystem;

namespace {

// `name` on PATH.
bool on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream parts(path);
  std::string dir;
  while (std::getline(parts, dir, ':')) {
    if (!dir.empty() && access((fs::path(dir) / name).c_str(), X_OK) == 0) return true;
  }
  return false;
}

// Runs args with stdout and stderr into `log`; the exit status (128 + signal when killed,
// -1 when it could not start).
int run_logged(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    std::ofstream(log) << "cannot start " << args[0] << ": " << std::strerror(rc) << "\n";
    return -1;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// A private folder for the renderer's files, removed with this object.
struct TempFolder {
  fs::path path;
  TempFolder() {
    std::string pattern = (fs::temp_directory_path() / "valvesim-render-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw Error(fmt::format("cannot create a temporary folder ({})", std::strerror(errno)),
                  file_context(pattern), "check that TMPDIR is writable");
    }
    path = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// Renders each leaflet frame in a child process (VTK needs an X display: xvfb-run provides
// one when there is none) and puts its image after the velocity images of its event.
void add_leaflet_images(postprocess::ValveReport& report, const std::string& executable) {
  if (report.leaflet_frames.empty()) return;
  std::vector<std::string> prefix;
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    if (!on_path("xvfb-run")) {
      report.notes.push_back(
          "The leaflet images were skipped: VTK needs an X display and there is none (no "
          "DISPLAY, no xvfb-run). Install Xvfb (apt-get install xvfb xauth, as "
          "cmake/install-deps.sh does) or open results/solid/solid.pvd in ParaView.");
      return;
    }
    prefix = {"xvfb-run", "-a"};
  }
  std::unique_ptr<TempFolder> temp;
  try {
    temp = std::make_unique<TempFolder>();
  } catch (const Error& e) {  // the images are optional: say why they are missing
    report.notes.push_back(std::string("The leaflet images were skipped: ") + e.what());
    return;
  }
  const fs::path& work = temp->path;
  for (std::size_t k = 0; k < report.leaflet_frames.size(); ++k) {
    const postprocess::LeafletFrame& f = report.leaflet_frames[k];
    const fs::path png = work / fmt::format("leaflets-{}.png", k);
    const fs::path log = work / fmt::format("leaflets-{}.log", k);
    std::vector<std::string> args = prefix;
    for (const std::string& a :
         {executable, std::string("render-leaflets"), f.vtu.string(), png.string(),
          std::string("--max"), fmt::format("{:.17g}", f.vm_max), std::string("--size"),
          std::string("420")}) {
      args.push_back(a);
    }
    const int rc = run_logged(args, log);
    postprocess::ReportImage im;
    im.title = "leaflets seen from the aorta, coloured by von Mises stress";
    im.event = f.event;
    im.time = f.time;
    if (rc == 0 && fs::exists(png)) {
      std::ifstream in(png, std::ios::binary);
      std::stringstream bytes;
      bytes << in.rdbuf();
      im.png = bytes.str();
      im.legend = postprocess::stress_legend(f.vm_max * 1e-3);
    } else {
      im.skipped = fmt::format("not rendered ({} exited with {}: {})",
                               prefix.empty() ? executable : prefix[0], rc, last_line(log));
      log::warn("report: the leaflet image at t = {:.4g} s was not rendered: {}", f.time,
                im.skipped);
    }
    // After the last image of the same event (the velocity planes), else at the end.
    auto at = report.images.end();
    for (auto it = report.images.begin(); it != report.images.end(); ++it) {
      if (it->event == im.event) at = it + 1;
    }
    report.images.insert(at, std::move(im));
  }
}

}  // namespace

int run_report_command(const std::string& folder, const std::string& executable) {
  if (folder.empty()) {
    throw Error("no patient folder given", {.field = "PATIENT_DIR"},
                "run `valvesim report PATIENT_DIR` after `valvesim solve PATIENT_DIR`");
  }
  postprocess::ValveReport report = postprocess::compute_valve_report(folder);
  log::info("report: patient '{}' ({}), {} solid and {} fluid outputs, {} steps", report.patient_id,
            report.valve_type, report.solid_time.size(), report.fluid_time.size(),
            report.step_time.size());
  for (const auto& row : report.summary_text) log::info("report: {} = {}", row[0], row[1]);
  if (!executable.empty()) add_leaflet_images(report, executable);
  postprocess::write_valve_report(folder, report);
  return 0;
}

int run_render_leaflets_command(const std::string& vtu, const std::string& png, double vm_max,
                                int size) {
  postprocess::render_leaflets_png(vtu, png, vm_max, size);
  return 0;
}

}  // namespace valvesim
