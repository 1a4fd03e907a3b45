#pragma once
// `valvesim report PATIENT_DIR`: the report stage (docs/report.md), and
// `valvesim render-leaflets`, the child process that renders one leaflet image.
#include <string>

namespace valvesim {

/// `executable`: this program, started again (under xvfb-run without a display) to render
/// the leaflet images; empty: no leaflet images.
int run_report_command(const std::string& patient_folder, const std::string& executable);

int run_render_leaflets_command(const std::string& vtu, const std::string& png, double vm_max,
                                int size);

}  // namespace valvesim
