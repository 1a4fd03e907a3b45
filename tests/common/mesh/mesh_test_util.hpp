#pragma once
// Helpers shared by the valvesim_mesh tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/core/error.hpp"
#include "common/mesh/volume_mesh.hpp"

namespace valvesim::mesh::test {

/// Runs f, expects a valvesim::Error and returns its message ("" and a failure otherwise).
template <class F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const valvesim::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected valvesim::Error, got std::exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected valvesim::Error, nothing was thrown";
  return {};
}

/// A fresh temporary folder per test, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("valvesim_mesh_") + info->test_suite_name() + "_" +
                       info->name() + "_" + std::to_string(::getpid());
    std::replace(name.begin(), name.end(), '/', '_');
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::set<std::tuple<int, int>> as_set(const std::vector<FaceRef>& faces) {
  std::set<std::tuple<int, int>> out;
  for (const auto& f : faces) out.insert({f.cell, f.face});
  return out;
}

}  // namespace valvesim::mesh::test
