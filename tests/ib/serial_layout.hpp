#pragma once
// The serial layout of a DMDA with 3 ghost layers, and the cut-cell balance of a uniform
// flow (the immersed-boundary unit tests).
#include <Eigen/Core>
#include <array>

#include "solver/grid/axis.hpp"
#include "solver/grid/immersed_constraints.hpp"

namespace valvesim::test {

inline grid::StaggeredLayout serial_layout(const std::array<grid::Axis, 3>& axes) {
  grid::StaggeredLayout l;
  for (int c = 0; c < 4; ++c)
    for (int d = 0; d < 3; ++d) {
      const int n = axes[d].cells() + (d == c ? 1 : 0);
      l.owned[c].lo[d] = 0;
      l.owned[c].hi[d] = n;
      l.readable[c].lo[d] = -3;
      l.readable[c].hi[d] = n + 3;
    }
  return l;
}

/// The cut-cell mass balance of fluid cell i of a uniform grid of spacing h under the
/// uniform flow `velocity` that moves with the bodies: sum_f A flux_f (+-1) + boundary_flux,
/// with aperture x velocity on fluid faces and aperture x the body's velocity on
/// constrained ones (docs/immersed-boundaries.md, cut-cell balance). Zero for a consistent
/// balance.
inline double uniform_flow_balance(const grid::ImmersedConstraints& c,
                                   const grid::StaggeredLayout& layout,
                                   const Eigen::Vector3d& velocity, double h,
                                   const grid::GridIndex& i) {
  double balance = c.boundary_flux[static_cast<std::size_t>(layout.readable[3].linear(i))];
  for (int d = 0; d < 3; ++d)
    for (int o = 0; o < 2; ++o) {
      grid::GridIndex f = i;
      f[d] += o;
      const auto kf = static_cast<std::size_t>(layout.readable[d].linear(f));
      const double flux = c.state[d][kf] == grid::PointState::kFluid
                              ? c.aperture[d][kf] * velocity[d]
                              : c.aperture[d][kf] * c.body_velocity[d][kf];
      balance += (o ? 1 : -1) * h * h * flux;
    }
  return balance;
}

}  // namespace valvesim::test
