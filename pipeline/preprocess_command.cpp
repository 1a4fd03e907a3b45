#include "pipeline/preprocess_command.hpp"

#include <filesystem>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "preprocess/patient_file.hpp"
#include "preprocess/preprocess_stage.hpp"

namespace valvesim {

int run_preprocess_command(const std::string& folder) {
  if (folder.empty()) {
    throw Error("no patient folder given", {.field = "PATIENT_DIR"},
                "run `valvesim preprocess PATIENT_DIR` (a folder with patient.yaml; "
                "docs/patient-folder.md)");
  }
  const preprocess::PatientFile patient = preprocess::read_patient_file(folder);
  // The log names the patient by the ID of patient.yaml only (never by metadata of the
  // input files).
  log::info("preprocess: patient '{}' ({}, {} leaflets) in {}", patient.id, patient.valve_type,
            patient.leaflets.size(), folder);
  // Before the work: the stage's output must be writable as a folder.
  io::StagedFolder::check_target(std::filesystem::path(folder) / "geometry");
  const preprocess::PreprocessInput input = preprocess::load_patient_input(patient);
  const preprocess::PreprocessResult result = preprocess::run_preprocess(input);
  preprocess::write_geometry(folder, input, result);
  return 0;
}

}  // namespace valvesim
