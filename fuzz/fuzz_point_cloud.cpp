// libFuzzer target: valvesim::preprocess::read_point_cloud on arbitrary bytes, written to a
// scratch file with the extension VALVESIM_FUZZ_EXTENSION (".ply", ".csv", ".stl"). A
// valvesim::Error is the expected answer to bad bytes; a crash, a sanitizer report, any
// other exception, or a cloud that reads but breaks the reader's promises (finite
// coordinates, one label per point) is a finding. Build and run: fuzz/README.md.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/core/error.hpp"
#include "preprocess/io/point_cloud_file.hpp"

#ifndef VALVESIM_FUZZ_EXTENSION
#error "compile with -DVALVESIM_FUZZ_EXTENSION=\".ply\" (or .csv, .stl)"
#endif

namespace {

const std::filesystem::path& scratch_file() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("valvesim-fuzz-" + std::to_string(static_cast<long long>(::getpid())) +
       VALVESIM_FUZZ_EXTENSION);
  return path;
}

void remove_scratch_file() {
  std::error_code ec;
  std::filesystem::remove(scratch_file(), ec);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::atexit(remove_scratch_file);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(scratch_file(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const valvesim::preprocess::LabelledPointCloud cloud =
        valvesim::preprocess::read_point_cloud(scratch_file());
    if (!cloud.points.allFinite()) __builtin_trap();
    if (!cloud.labels.empty() && cloud.labels.size() != cloud.size()) __builtin_trap();
  } catch (const valvesim::Error&) {
    // the expected outcome for bad input
  }
  return 0;
}
