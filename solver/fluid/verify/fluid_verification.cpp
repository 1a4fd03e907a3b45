#include "solver/fluid/verify/fluid_verification.hpp"

#include <fmt/format.h>
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>

#include "common/config/parse.hpp"
#include "common/core/case_parameters.hpp"
#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "solver/fluid/case/fluid_case.hpp"
#include "solver/fluid/verify/case_runner.hpp"

namespace valvesim::fluid {
namespace {

using Records = std::vector<VerificationRecord>;
using Params = std::map<std::string, std::string>;
using Runner = CaseRunner;
constexpr double kPi = std::numbers::pi;
constexpr const char* kTaylorGreen = "Taylor-Green exact solution (benchmarks.md 2.1)";
constexpr const char* kEthier = "Ethier & Steinman 1994, IJNMF 19:369 (benchmarks.md 2.2)";
constexpr const char* kGhia = "Ghia, Ghia & Shin 1982, JCP 48:387, Table I/II (benchmarks.md 2.3)";

// --- Taylor-Green ----------------------------------------------------------------------
VectorField taylor_green_exact(double nu) {
  return [nu](const Eigen::Vector3d& x, double t) {
    const double f = std::exp(-2 * nu * t);
    return Eigen::Vector3d(std::sin(x[0]) * std::cos(x[1]) * f,
                           -std::cos(x[0]) * std::sin(x[1]) * f, 0);
  };
}

Params taylor_green_params(int n, double end_time) {
  const double h = 2 * kPi / n;
  return {{"n", std::to_string(n)},
          {"lz", num(2 * h)},
          {"dt", num(0.4 * h)},
          {"end_time", num(end_time)}};
}

Records taylor_green_order(const Runner& r) {
  const std::vector<int> levels =
      r.full() ? std::vector<int>{32, 64, 128} : std::vector<int>{16, 32, 64};
  Records out;
  std::vector<double> err;
  for (int n : levels) {
    auto c = r.run("taylor-green", taylor_green_params(n, 1.0), fmt::format("taylor-green-{}", n));
    const auto e = c->solver().velocity_error(taylor_green_exact(0.05));
    err.push_back(e.l2 / e.l2_exact);
    out.push_back(info("taylor-green-order",
                       fmt::format("relative L2 velocity error, {}^2, t = 1", n), err.back(), 0,
                       kTaylorGreen));
  }
  for (std::size_t i = 1; i < levels.size(); ++i) {
    out.push_back(
        at_least("taylor-green-order",
                 fmt::format("observed order {} -> {} (h and dt halved)", levels[i - 1], levels[i]),
                 std::log2(err[i - 1] / err[i]), 1.9, kTaylorGreen));
  }
  return out;
}

// --- Ethier-Steinman ---------------------------------------------------------------------
VectorField ethier_exact() {
  const double a = kPi / 4, d = kPi / 2, nu = 1;
  return [=](const Eigen::Vector3d& p, double t) {
    const double x = p[0], y = p[1], z = p[2];
    const double f = -a * std::exp(-nu * d * d * t);
    return Eigen::Vector3d(
        f * (std::exp(a * x) * std::sin(a * y + d * z) + std::exp(a * z) * std::cos(a * x + d * y)),
        f * (std::exp(a * y) * std::sin(a * z + d * x) + std::exp(a * x) * std::cos(a * y + d * z)),
        f * (std::exp(a * z) * std::sin(a * x + d * y) +
             std::exp(a * y) * std::cos(a * z + d * x)));
  };
}

struct EthierResult {
  double error = 0;
  double divergence = 0;
};

EthierResult ethier_run(const Runner& r, int n, bool stretched, const std::string& label) {
  Params p;
  const double h = 2.0 / n;
  if (stretched) {
    // Core spacing h/2 in [-0.5, 0.5], growth 1.2^(16/n): the mapping stays nearly fixed.
    p = {{"n", "0"}, {"h", num(0.5 * h)}, {"r", num(std::pow(1.2, 16.0 / n))}};
  } else {
    p = {{"n", std::to_string(n)}};
  }
  p["dt"] = num(0.1 * h);
  p["end_time"] = num(0.1);
  auto c = r.run("ethier-steinman", p, label);
  const auto e = c->solver().velocity_error(ethier_exact());
  return {e.l2 / e.l2_exact, c->last_step().max_divergence};
}

Records ethier_steinman(const Runner& r) {
  Records out;
  const std::vector<int> levels =
      r.full() ? std::vector<int>{16, 32, 64} : std::vector<int>{8, 16, 32};
  for (bool stretched : {false, true}) {
    const char* kind = stretched ? "stretched" : "uniform";
    std::vector<double> err;
    for (int n : levels) {
      const auto res = ethier_run(r, n, stretched, fmt::format("ethier-steinman-{}-{}", kind, n));
      err.push_back(res.error);
      out.push_back(info("ethier-steinman",
                         fmt::format("relative L2 velocity error, {} grid, n = {}", kind, n),
                         res.error, 0, kEthier));
    }
    const double order = std::log2(err[err.size() - 2] / err.back());
    out.push_back(at_least("ethier-steinman",
                           fmt::format("observed order, {} grid, {} -> {}", kind,
                                       levels[levels.size() - 2], levels.back()),
                           order, stretched ? 1.5 : 1.8, kEthier));
  }
  return out;
}

Records divergence(const Runner& r) {
  const int n = r.full() ? 32 : 16;
  const auto res = ethier_run(r, n, true, "divergence");
  return {make_record(
      "divergence", fmt::format("max |div u| h / U after the projection, stretched grid n = {}", n),
      res.divergence, 0, 1e-8, "discrete projection (issue 3)", 1.0)};
}

// --- Poiseuille start-up ------------------------------------------------------------------
double poiseuille_exact(double y, double t) {
  const double G = 8, nu = 1, H = 1;
  double u = G * y * (H - y) / (2 * nu);
  for (int k = 1; k < 400; k += 2) {
    u -= 4 * G * H * H / (nu * kPi * kPi * kPi * k * k * k) * std::sin(k * kPi * y / H) *
         std::exp(-k * k * kPi * kPi * nu * t / (H * H));
  }
  return u;
}

Records poiseuille(const Runner& r) {
  Records out;
  const std::vector<double> hs = {0.002, 0.001, 0.0005};
  std::vector<double> errs;
  const int levels = r.full() ? 3 : 2;
  for (int l = 0; l < levels; ++l) {
    const double h = hs[l];
    const Params p = {{"h", num(h)},
                      {"r", num(std::pow(1.2, h / 0.002))},
                      {"hmax", num(10 * h)},
                      {"dt", num(0.001 * h / 0.002)},
                      {"end_time", "0.1"}};
    auto c = r.run("poiseuille-stretched", p, fmt::format("poiseuille-{}", l));
    const auto& axis = c->solver().model().axes[1];
    std::vector<Eigen::Vector3d> pts;
    for (int j = 0; j < axis.cells(); ++j) pts.emplace_back(0.05, axis.center(j), 0.05);
    const auto v = c->solver().sample(pts);
    double emax = 0, umax = 0;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      const double ex = poiseuille_exact(pts[j][1], c->solver().time());
      emax = std::max(emax, std::abs(v[j][0] - ex));
      umax = std::max(umax, std::abs(ex));
    }
    errs.push_back(emax / umax);
    const std::string q = fmt::format(
        "max profile error / u_max, {} cells (ratio {:.3f}, wall "
        "cell {:.1e})",
        axis.cells(), axis.max_ratio(), axis.min_width());
    if (l == 0) {
      out.push_back(make_record("poiseuille-stretched", q, errs.back(), 0, 1e-3,
                                "start-up channel flow, series solution", 1.0));
    } else {
      out.push_back(info("poiseuille-stretched", q, errs.back(), 0, "start-up channel flow"));
      VerificationRecord dec =
          at_least("poiseuille-stretched",
                   fmt::format("error ratio level {} / level {} (> 1: "
                               "decreasing)",
                               l - 1, l),
                   errs[l - 1] / errs[l], 1.0 + 1e-9, "start-up channel flow, series solution");
      out.push_back(dec);
    }
  }
  return out;
}

// --- Ghia cavity ---------------------------------------------------------------------------
const std::vector<double> kGhiaY = {1,     .9766, .9688, .9609, .9531, .8516, .7344, .6172, .5,
                                    .4531, .2813, .1719, .1016, .0703, .0625, .0547, 0};
const std::vector<double> kGhiaX = {1,     .9688, .9609, .9531, .9453, .9063, .8594, .8047, .5,
                                    .2344, .2266, .1563, .0938, .0781, .0703, .0625, 0};
const std::vector<double> kGhiaU100 = {1,       .84123,  .78871,  .73722,  .68717,  .23151,
                                       .00332,  -.13641, -.20581, -.21090, -.15662, -.10150,
                                       -.06434, -.04775, -.04192, -.03717, 0};
const std::vector<double> kGhiaV100 = {0,       -.05906, -.07391, -.08864, -.10313, -.16914,
                                       -.22445, -.24533, .05454,  .17527,  .17507,  .16077,
                                       .12317,  .10890,  .10091,  .09233,  0};
const std::vector<double> kGhiaU1000 = {1,       .65928,  .57492,  .51117,  .46604,  .33304,
                                        .18719,  .05702,  -.06080, -.10648, -.27805, -.38289,
                                        -.29730, -.22220, -.20196, -.18109, 0};
const std::vector<double> kGhiaV1000 = {0,       -.21388, -.27669, -.33714, -.39188, -.51550,
                                        -.42665, -.31966, .02526,  .32235,  .33075,  .37095,
                                        .32627,  .30353,  .29012,  .27485,  0};

Records ghia(const Runner& r, int re, int n_ci, int n_full, double tol, double steady,
             const std::vector<double>& uref, const std::vector<double>& vref) {
  const std::string name = fmt::format("ghia-re{}", re);
  const int n = r.full() ? n_full : n_ci;
  const Params p = {{"n", std::to_string(n)},
                    {"lz", num(2.0 / n)},
                    {"nu", num(1.0 / re)},
                    {"steady", num(steady)}};
  auto c = r.run("lid-driven-cavity", p, name);
  const double zc = 1.0 / n;
  std::vector<Eigen::Vector3d> pu, pv;
  for (double y : kGhiaY) pu.emplace_back(0.5, y, zc);
  for (double x : kGhiaX) pv.emplace_back(x, 0.5, zc);
  const auto su = c->solver().sample(pu), sv = c->solver().sample(pv);
  double du = 0, dv = 0;
  for (std::size_t i = 0; i < pu.size(); ++i) du = std::max(du, std::abs(su[i][0] - uref[i]));
  for (std::size_t i = 0; i < pv.size(); ++i) dv = std::max(dv, std::abs(sv[i][1] - vref[i]));
  Records out;
  out.push_back(info(name,
                     fmt::format("simulated time at the end [s] (steady state reached: {})",
                                 c->reached_steady_state() ? "yes" : "no"),
                     c->solver().time(), 0, "-"));
  out.push_back(make_record(name, fmt::format("max |u - u_Ghia| along x = 0.5, {}^2", n), du, 0,
                            tol, kGhia, 1.0));
  out.push_back(make_record(name, fmt::format("max |v - v_Ghia| along y = 0.5, {}^2", n), dv, 0,
                            tol, kGhia, 1.0));
  return out;
}

// --- parallel and restart -------------------------------------------------------------------
Records mpi_ranks(const Runner& r) {
  const Params p = taylor_green_params(32, 0.25);
  auto world = r.make("taylor-green", p, "mpi-ranks-world");
  if (world->solver().ranks() < 2) {
    return {info("mpi-ranks", "needs >= 2 ranks (run under mpirun -np 2); ranks", 1, 2, "-")};
  }
  world->run();
  // The same case on this rank alone, compared through sampled values at every cell.
  std::vector<Eigen::Vector3d> pts;
  const auto& ax = world->solver().model().axes;
  for (int j = 0; j < ax[1].cells(); ++j)
    for (int i = 0; i < ax[0].cells(); ++i) pts.emplace_back(ax[0].center(i), ax[1].center(j), 0.1);
  const auto a = world->solver().sample(pts);
  double diff = 0, scale = 0;
  if (world->solver().rank() == 0) {
    auto self = r.make("taylor-green", p, "mpi-ranks-self", Communicator::kSelf);
    self->run();
    const auto b = self->solver().sample(pts);
    for (std::size_t q = 0; q < pts.size(); ++q) {
      diff = std::max(diff, (a[q].head<3>() - b[q].head<3>()).cwiseAbs().maxCoeff());
      scale = std::max(scale, a[q].head<3>().cwiseAbs().maxCoeff());
    }
  }
  // Rank 0 decides; every rank reports the same record.
  double buf[2] = {diff, scale};
  world->solver().broadcast_from_root(buf, 2);
  return {make_record("mpi-ranks",
                      fmt::format("max |u(2 ranks) - u(1 rank)| / max |u|, Taylor-Green 32^2, {} "
                                  "ranks",
                                  world->solver().ranks()),
                      buf[0] / buf[1], 0, 1e-9, "parallel consistency (issue 3)", 1.0)};
}

Records restart(const Runner& r) {
  const int n = 16;
  const double h = 2 * kPi / n, dt = 0.4 * h;
  Params p = taylor_green_params(n, 20 * dt);
  auto whole = r.run("taylor-green", p, "restart-whole");
  Params first = taylor_green_params(n, 10 * dt);
  auto a = r.make("taylor-green", first, "restart-first", Communicator::kWorld, true);
  a->run();
  const auto ckpt = (a->output_folder() / "checkpoint.h5").string();
  Params second = taylor_green_params(n, 20 * dt);
  second["restart"] = ckpt;
  auto b = r.make("taylor-green", second, "restart-second", Communicator::kWorld, true);
  b->run();
  const Eigen::Vector2d d = whole->solver().max_difference(b->solver());
  return {make_record("restart",
                      fmt::format("max |u(restarted) - u(uninterrupted)| after 10 + 10 steps "
                                  "[m/s] (steps {} vs {})",
                                  b->solver().step_count(), whole->solver().step_count()),
                      d[0], 0, 1e-14, "bitwise restart on the same rank count (issue 3)", 1.0),
          make_record("restart", "max |p(restarted) - p(uninterrupted)| [Pa]", d[1], 0, 1e-14,
                      "bitwise restart on the same rank count (issue 3)", 1.0)};
}

const std::vector<std::pair<std::string, std::function<Records(const Runner&)>>>& registry() {
  static const std::vector<std::pair<std::string, std::function<Records(const Runner&)>>> cases = {
      {"taylor-green-order", taylor_green_order},
      {"ethier-steinman", ethier_steinman},
      {"poiseuille-stretched", poiseuille},
      {"ghia-re100",
       [](const Runner& r) { return ghia(r, 100, 64, 128, 0.01, 1e-5, kGhiaU100, kGhiaV100); }},
      {"ghia-re1000",
       [](const Runner& r) { return ghia(r, 1000, 128, 128, 0.02, 1e-4, kGhiaU1000, kGhiaV1000); }},
      {"divergence", divergence},
      {"mpi-ranks", mpi_ranks},
      {"restart", restart},
  };
  return cases;
}

}  // namespace

std::vector<std::string> fluid_verification_cases() {
  std::vector<std::string> names;
  for (const auto& [name, fn] : registry()) names.push_back(name);
  return names;
}

std::vector<VerificationRecord> run_fluid_verification(const VerifyOptions& options) {
  const Runner runner(options, "fluid");
  std::vector<VerificationCase> cases;
  for (const auto& [name, run] : registry())
    cases.emplace_back(name, [&runner, run = run] { return run(runner); });
  return run_verification_cases("fluid", cases, options);
}

}  // namespace valvesim::fluid
