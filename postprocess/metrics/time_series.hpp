#pragma once
// valvesim::postprocess — events in sampled time series (issue 7): the opening time of a
// valve is the first time its geometric orifice area reaches 90 % (and 50 %) of its maximum.
#include <optional>
#include <vector>

namespace valvesim::postprocess {

/// The first time y(t) reaches `level` from below, linear between samples; nullopt when it
/// never does. A series that starts at or above the level crosses it at t.front(). Throws
/// std::invalid_argument when t and y differ in length or t is not increasing.
std::optional<double> first_crossing(const std::vector<double>& t, const std::vector<double>& y,
                                     double level);

/// The first time y reaches `fraction` of its maximum (e.g. 0.9 for the opening time).
std::optional<double> time_to_fraction_of_max(const std::vector<double>& t,
                                              const std::vector<double>& y, double fraction);

}  // namespace valvesim::postprocess
