// Fluid-structure case files (fsi::FsiCase, docs/fsi-case-format.md): the bundled example
// runs from its case file and writes the coupling statistics; a run restarted from its
// coupled checkpoint continues bitwise as the uninterrupted run; bad input names the field.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "common/config/parse.hpp"
#include "common/core/case_parameters.hpp"
#include "common/core/error.hpp"
#include "solver/fluid/case/fluid_case.hpp"
#include "solver/fsi/case/fsi_case.hpp"
#include "solver/solid/case/solid_case.hpp"

namespace valvesim::fsi {
namespace {

namespace fs = std::filesystem;

const fs::path kExample = fs::path(VALVESIM_EXAMPLES) / "flexible-plate-duct.yaml";

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("valvesim_fsi_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The example on a coarse grid (8 x 8 x 16 cells), in `folder`.
std::unique_ptr<FsiCase> example(const fs::path& folder, std::map<std::string, std::string> set) {
  set.emplace("n", "8");
  set.emplace("nz", "16");
  const std::string text = read_case_text(kExample.string(), set);
  const config::Node root = config::parse_string(text, fsi_case_file_schema(), kExample.string());
  FsiRunOptions o;
  o.output_folder = folder;
  o.comm = fluid::Communicator::kSelf;
  return std::make_unique<FsiCase>(root, kExample, o);
}

std::size_t lines(const fs::path& f) {
  std::ifstream in(f);
  std::size_t n = 0;
  std::string l;
  while (std::getline(in, l)) ++n;
  return n;
}

std::string last_line(const fs::path& f) {
  std::ifstream in(f);
  std::string l, last;
  while (std::getline(in, l))
    if (!l.empty()) last = l;
  return last;
}

TEST(FsiCase, ExampleRunsAndWritesTheCouplingStatistics) {
  const fs::path dir = temp_dir("example");
  auto c = example(dir, {{"end_time", "0.3"}, {"interval", "0.15"}});
  c->run();
  const auto& st = c->steps();
  ASSERT_EQ(st.size(), 6u);
  long total = 0;
  int max_sub = 0;
  for (const auto& s : st) {
    EXPECT_TRUE(s.converged);
    EXPECT_EQ(s.residuals.size(), static_cast<std::size_t>(s.subiterations));
    EXPECT_LE(s.residuals.back(), 1e-4);  // coupling.tolerance of the example
    total += s.subiterations;
    max_sub = std::max(max_sub, s.subiterations);
  }
  const auto sum = c->summary();
  ASSERT_EQ(sum.size(), 1u);
  EXPECT_EQ(sum[0].steps, 6);
  EXPECT_DOUBLE_EQ(sum[0].mean_subiterations, total / 6.0);
  EXPECT_EQ(sum[0].max_subiterations, max_sub);
  std::printf("6 steps: %ld solves, max %d per step; force on the plate %.5f N\n", total, max_sub,
              st.back().force[2]);
  // The plate moves downstream (+z) and the fluid pushes it that way.
  EXPECT_GT(st.back().force[2], 0.0);
  EXPECT_GT(c->interface_displacement().maxCoeff(), 0.0);
  // Files: one row per step, one per subiteration, the summary, fields of fluid and solid.
  EXPECT_EQ(lines(dir / "coupling.csv"), 7u);
  EXPECT_EQ(lines(dir / "coupling_history.csv"), static_cast<std::size_t>(total + 1));
  for (const char* f : {"coupling.h5", "checkpoint.h5", "checkpoint.coupling.h5", "fluid.xdmf",
                        "body_plate.pvd", "solid/solid.pvd", "solid/probes.csv", "bodies.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // Fields at t = 0, 0.15, 0.3 for the solid as for the fluid.
  EXPECT_TRUE(fs::exists(dir / "solid" / "solid_000002.vtu"));
  EXPECT_FALSE(fs::exists(dir / "solid" / "solid_000003.vtu"));
  fs::remove_all(dir);
}

TEST(FsiCase, RestartFromTheCoupledCheckpointIsBitwise) {
  const fs::path a = temp_dir("restart_a"), b = temp_dir("restart_b");
  // Uninterrupted: 8 steps.
  auto whole = example(a, {{"end_time", "0.4"}, {"interval", "0"}});
  whole->run();
  // Interrupted after 4 steps, then continued from its checkpoint to the same end.
  {
    auto first = example(b, {{"end_time", "0.2"}, {"interval", "0"}});
    first->run();
  }
  auto second = example(
      b, {{"end_time", "0.4"}, {"interval", "0"}, {"restart", (b / "checkpoint.h5").string()}});
  second->run();
  const Eigen::VectorXd& d1 = whole->interface_displacement();
  const Eigen::VectorXd& d2 = second->interface_displacement();
  ASSERT_EQ(d1.size(), d2.size());
  EXPECT_EQ((d1 - d2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(d1.norm(), 0.0);
  ASSERT_EQ(whole->steps().size(), 8u);
  ASSERT_EQ(second->steps().size(), 8u);  // the statistics before the restart come back
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(whole->steps()[i].subiterations, second->steps()[i].subiterations) << i;
    EXPECT_EQ(whole->steps()[i].residuals, second->steps()[i].residuals) << i;
    EXPECT_EQ(whole->steps()[i].force, second->steps()[i].force) << i;
  }
  EXPECT_EQ(lines(b / "coupling.csv"), 9u);
  // The solid's state: the last probe rows agree to the last digit.
  EXPECT_EQ(last_line(a / "solid" / "probes.csv"), last_line(b / "solid" / "probes.csv"));
  EXPECT_EQ(whole->solid().state().u, second->solid().state().u);
  EXPECT_EQ(whole->solid().state().v, second->solid().state().v);
  EXPECT_EQ(whole->solid().state().a, second->solid().state().a);
  fs::remove_all(a);
  fs::remove_all(b);
}

// With adaptive steps (each at most max_growth = 1.2 times the one before), the step that
// lands on the checkpoint time is shortened; the restarted run must grow from that step as
// the uninterrupted one does, not start afresh (it took a longer next step and went its own
// way: the bundled TAV's preview, restarted at 20 ms, took 3.96e-4 s instead of 3.16e-4 s).
TEST(FsiCase, RestartAfterAShortenedStepGrowsTheTimeStepAsBefore) {
  const fs::path a = temp_dir("restart_dt_a"), b = temp_dir("restart_dt_b");
  auto adaptive = [](const fs::path& folder, std::map<std::string, std::string> set) {
    set.emplace("n", "8");
    set.emplace("nz", "16");
    set.emplace("interval", "0");
    set.emplace("checkpoint_interval", "0.1");
    std::string text = read_case_text(kExample.string(), set);
    const std::string fixed = "time_step: 0.05}";
    const auto at = text.find(fixed);
    if (at == std::string::npos) throw std::runtime_error("the example has no " + fixed);
    text.replace(at, fixed.size(), "cfl: 0.5, max_time_step: 0.04}");
    const config::Node root = config::parse_string(text, fsi_case_file_schema(), kExample.string());
    FsiRunOptions o;
    o.output_folder = folder;
    o.comm = fluid::Communicator::kSelf;
    return std::make_unique<FsiCase>(root, kExample, o);
  };
  auto whole = adaptive(a, {{"end_time", "0.2"}});
  whole->run();
  {
    auto first = adaptive(b, {{"end_time", "0.1"}});
    first->run();
  }
  auto second = adaptive(b, {{"end_time", "0.2"}, {"restart", (b / "checkpoint.h5").string()}});
  second->run();
  ASSERT_EQ(whole->steps().size(), second->steps().size());
  for (std::size_t i = 0; i < whole->steps().size(); ++i) {
    EXPECT_EQ(whole->steps()[i].time, second->steps()[i].time) << i;
    EXPECT_EQ(whole->steps()[i].force, second->steps()[i].force) << i;
  }
  const Eigen::VectorXd& d1 = whole->interface_displacement();
  const Eigen::VectorXd& d2 = second->interface_displacement();
  ASSERT_EQ(d1.size(), d2.size());
  EXPECT_EQ((d1 - d2).cwiseAbs().maxCoeff(), 0.0);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(FsiCase, RestartIntoAnotherFolderStartsNewSeries) {
  // A restart that writes elsewhere than the run it continues: the solid's and the body's
  // .pvd series start there (they were resumed from files that do not exist before).
  const fs::path a = temp_dir("restart_from"), c = temp_dir("restart_into");
  example(a, {{"end_time", "0.1"}, {"interval", "0.05"}})->run();
  auto next = example(
      c, {{"end_time", "0.2"}, {"interval", "0.05"}, {"restart", (a / "checkpoint.h5").string()}});
  next->run();
  EXPECT_EQ(next->steps().size(), 4u);
  for (const char* f : {"solid/solid.pvd", "body_plate.pvd", "fluid.xdmf", "coupling.csv"})
    EXPECT_TRUE(fs::exists(c / f)) << f;
  EXPECT_EQ(lines(c / "coupling.csv"), 5u);  // the steps before the restart come along
  fs::remove_all(a);
  fs::remove_all(c);
}

TEST(FsiCase, StatisticsPhasesSplitTheSummary) {
  // The example with one phase boundary at t = 0.1.
  const std::string text =
      read_case_text(kExample.string(), {{"n", "8"}, {"nz", "16"}, {"end_time", "0.25"}});
  std::string with = text;
  const std::string key = "  tolerance: 1e-4\n";
  with.replace(with.find(key), key.size(), key + "  statistics_phases: [0.1]\n");
  const config::Node root = config::parse_string(with, fsi_case_file_schema(), kExample.string());
  FsiRunOptions o;
  o.write_files = false;
  o.comm = fluid::Communicator::kSelf;
  FsiCase p(root, kExample, o);
  p.run();
  const auto sum = p.summary();
  ASSERT_EQ(sum.size(), 3u);
  EXPECT_EQ(sum[0].steps, 5);
  EXPECT_EQ(sum[1].steps, 2);  // steps from t = 0 and 0.05
  EXPECT_EQ(sum[2].steps, 3);  // from 0.1, 0.15, 0.2
  EXPECT_DOUBLE_EQ(sum[1].t1, 0.1);
  EXPECT_NEAR(sum[0].mean_subiterations * 5,
              sum[1].mean_subiterations * 2 + sum[2].mean_subiterations * 3, 1e-12);
}

// The example with the solid's Newton limited to 2 iterations: the full step's solid solve
// fails, the halved steps' succeed.
std::unique_ptr<FsiCase> strained_example(const std::string& end_time, int max_cutbacks) {
  std::string text =
      read_case_text(kExample.string(), {{"n", "8"}, {"nz", "16"}, {"end_time", end_time}});
  const std::string a = "analysis: {type: coupled}", t = "  tolerance: 1e-4\n";
  text.replace(text.find(a), a.size(), "analysis: {type: coupled, newton: {max_iterations: 2}}");
  text.replace(text.find(t), t.size(),
               t + "  max_cutbacks: " + std::to_string(max_cutbacks) + "\n");
  const config::Node root = config::parse_string(text, fsi_case_file_schema(), kExample.string());
  FsiRunOptions o;
  o.write_files = false;
  o.comm = fluid::Communicator::kSelf;
  return std::make_unique<FsiCase>(root, kExample, o);
}

// The example with coupling keys added after its tolerance (e.g. the interface added mass).
std::unique_ptr<FsiCase> example_with(const std::string& end_time, const std::string& keys) {
  std::string text =
      read_case_text(kExample.string(), {{"n", "8"}, {"nz", "16"}, {"end_time", end_time}});
  const std::string t = "  tolerance: 1e-4\n";
  text.replace(text.find(t), t.size(), t + keys);
  const config::Node root = config::parse_string(text, fsi_case_file_schema(), kExample.string());
  FsiRunOptions o;
  o.write_files = false;
  o.comm = fluid::Communicator::kSelf;
  return std::make_unique<FsiCase>(root, kExample, o);
}

// The interface added mass (coupling.added_mass_length) changes the subiterations, not the
// answer: its springs are slack at the converged subiteration, so after 5 steps the plate is
// where it is without them, to the coupling tolerance (1e-4 of the displacement per step).
TEST(FsiCase, InterfaceAddedMassKeepsTheConvergedMotion) {
  auto plain = example_with("0.25", "");
  plain->run();
  auto added = example_with("0.25", "  added_mass_length: 0.5\n");
  added->run();
  const Eigen::VectorXd& a = plain->interface_displacement();
  const Eigen::VectorXd& b = added->interface_displacement();
  ASSERT_GT(a.norm(), 0.0);
  int plain_sub = 0, added_sub = 0;
  for (const auto& s : plain->steps()) plain_sub += s.subiterations;
  for (const auto& s : added->steps()) {
    EXPECT_TRUE(s.converged);
    added_sub += s.subiterations;
  }
  const double difference = (a - b).norm() / a.norm();
  std::printf(
      "after 5 steps: |d| %.6e m without, %.6e m with the added mass (relative "
      "difference %.2e); subiterations %d and %d\n",
      a.norm(), b.norm(), difference, plain_sub, added_sub);
  EXPECT_LT(difference, 5 * 1e-4);  // five steps, each converged to 1e-4
  EXPECT_GT(difference, 0.0);       // the springs did act on the subiterations
}

TEST(FsiCase, AFailedCoupledStepIsHalved) {
  auto c = strained_example("0.05", 4);
  c->run();
  const auto& st = c->steps();
  ASSERT_GT(st.size(), 1u);  // the one step of 0.05 s became several
  double covered = 0;
  for (const auto& s : st) {
    EXPECT_TRUE(s.converged);
    EXPECT_LE(s.dt, 0.025 + 1e-15);
    EXPECT_LE(s.solid_iterations, 2);
    covered += s.dt;
  }
  std::printf("one step of 0.05 s taken as %zu steps (smallest %.4g s)\n", st.size(),
              std::min_element(st.begin(), st.end(), [](const auto& a, const auto& b) {
                return a.dt < b.dt;
              })->dt);
  EXPECT_NEAR(covered, 0.05, 1e-14);
  EXPECT_NEAR(c->fluid().solver().time(), 0.05, 1e-14);
  EXPECT_GT(c->interface_displacement().norm(), 0.0);
}

TEST(FsiCase, AStepThatFailsAfterTheCutbacksIsAnErrorNamingTheSetting) {
  auto c = strained_example("0.05", 0);
  try {
    c->run();
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("Newton did not converge in 2 iterations"), std::string::npos) << w;
    EXPECT_NE(w.find("coupling.max_cutbacks"), std::string::npos) << w;
  }
}

// Replaces the first occurrence of `from` in a case text (a fatal failure when absent).
void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

// The flexible-bottom cavity's membrane (a closed solid body) flicked by a large initial
// velocity, one step of 0.01 s: the accelerator's first proposal folds the surface so that
// it no longer separates fluid from body. That is a failed step (halved up to
// max_cutbacks), not a stop with the level set's own message.
TEST(FsiCase, AFoldedProposalIsAFailedStepNamingTheCutbacks) {
  const fs::path file =
      fs::path(VALVESIM_EXAMPLES).parent_path() / "verify" / "fsi" / "flexible-bottom-cavity.yaml";
  std::string text = read_case_text(file.string(), {});
  replace_once(text, "predictor: displacement}",
               "predictor: displacement, initial_velocity: [\"0\", \"0\", \"20*sin(40*x)\"]}");
  const auto t0 = text.find("  time: {end_time:");
  ASSERT_NE(t0, std::string::npos);
  text.replace(t0, text.find('\n', t0) - t0, "  time: {end_time: 0.01, time_step: 0.01}");
  replace_once(text, "  tolerance: 1e-4\n", "  tolerance: 1e-4\n  max_cutbacks: 0\n");
  if (HasFatalFailure()) return;
  const config::Node root = config::parse_string(text, fsi_case_file_schema(), file.string());
  FsiRunOptions o;
  o.write_files = false;
  o.comm = fluid::Communicator::kSelf;
  FsiCase c(root, file, o);
  try {
    c.run();
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("is not a valid immersed surface"), std::string::npos) << w;
    EXPECT_NE(w.find("does not separate fluid from body"), std::string::npos) << w;
    EXPECT_NE(w.find("coupling.max_cutbacks"), std::string::npos) << w;
  }
}

// Bad input: the message names the field and the fix.
void expect_error(const std::string& from, const std::string& to, const std::string& problem) {
  std::string text = read_case_text(kExample.string(), {{"n", "8"}, {"nz", "16"}});
  replace_once(text, from, to);
  if (::testing::Test::HasFatalFailure()) return;
  FsiRunOptions o;
  o.write_files = false;
  o.comm = fluid::Communicator::kSelf;
  try {
    const config::Node root = config::parse_string(text, fsi_case_file_schema(), kExample.string());
    FsiCase c(root, kExample, o);
    FAIL() << "no error for " << to;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    EXPECT_FALSE(e.fix().empty());
  }
}

TEST(FsiCase, BadInputIsAnErrorNamingTheField) {
  expect_error("  body: plate", "  body: plat", "there is no body named 'plat'");
  expect_error("analysis: {type: coupled}",
               "analysis: {type: dynamic, time_step: 0.1, end_time: 1}",
               "needs analysis type coupled");
  expect_error("cells: all}", "cells: leaflet}", "cell set 'leaflet' does not exist");
  expect_error("interface: {type: mid-surface, cells: all}", "interface: {type: faces, faces: x}",
               "face set 'x' does not exist");
  expect_error("      kind: thin\n", "      kind: lumen\n",
               "a mid-surface interface cannot be a vessel lumen");
  expect_error("method: iqn-ils", "method: newton", "newton");
  expect_error("      surface: {type: solid}",
               "      surface: {type: plate, origin: [0, 0, 1], edge_u: [1, 0, 0], edge_v: [0, 1, "
               "0]}",
               "has a surface of its own");
}

TEST(FsiCase, ACoupledSolidAloneIsAnError) {
  const std::string text = read_case_text(kExample.string(), {});
  const config::Node root = config::parse_string(text, fsi_case_file_schema(), kExample.string());
  solid::SolidRunOptions o;
  o.write_files = false;
  solid::SolidCase s(root.section("solid"), kExample, o);
  try {
    s.run();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("runs only in a fluid-structure case"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace valvesim::fsi
