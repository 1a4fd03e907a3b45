// libFuzzer target: the YAML loader and the patient-file checks
// (valvesim::preprocess::read_patient_file, through valvesim::config's schema validation)
// on arbitrary bytes as PATIENT_DIR/patient.yaml. The scratch patient folder holds a small
// valid cloud and landmarks file, so inputs that name them get past the file checks. A
// valvesim::Error is the expected answer; anything else is a finding (fuzz/README.md).
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/core/error.hpp"
#include "preprocess/patient_file.hpp"

namespace {

const std::filesystem::path& scratch_folder() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("valvesim-fuzz-patient-" + std::to_string(static_cast<long long>(::getpid())));
  return path;
}

void remove_scratch_folder() {
  std::error_code ec;
  std::filesystem::remove_all(scratch_folder(), ec);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::filesystem::create_directories(scratch_folder() / "pointcloud");
  std::ofstream(scratch_folder() / "pointcloud" / "points.csv") << "x,y,z,label\n1,2,3,0\n";
  std::ofstream(scratch_folder() / "landmarks.mrk.json") << "{\"markups\": []}\n";
  std::atexit(remove_scratch_folder);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(scratch_folder() / "patient.yaml", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const valvesim::preprocess::PatientFile patient =
        valvesim::preprocess::read_patient_file(scratch_folder());
    // A file that reads has what the stage relies on.
    if (patient.id.empty() || patient.leaflets.empty() || patient.clouds.empty()) __builtin_trap();
    if (patient.mesh.thickness.size() != patient.leaflets.size()) __builtin_trap();
  } catch (const valvesim::Error&) {
    // the expected outcome for bad input
  }
  return 0;
}
