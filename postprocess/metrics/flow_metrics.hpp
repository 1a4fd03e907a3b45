#pragma once
// valvesim::postprocess — scalar valve metrics from flow quantities (issue 7), each with its
// definition; SI units unless a name says otherwise.
//  - Effective orifice area, ISO 5840 in-vitro (Gorlin-type) form (reference/valve-data.md 4):
//        EOA [cm^2] = q_RMS [ml/s] / (51.6 sqrt(dp [mmHg] / rho [g/cm^3])),
//    q_RMS the root mean square of the forward flow rate over the forward-flow interval, dp
//    the mean transvalvular pressure drop over it.
//  - Effective orifice area, continuity form: EOA = Q / V_jet (flow rate over the jet's
//    velocity; which velocity, e.g. the peak or the jet's area average, is the caller's and
//    must be stated with the figure).
//  - Reynolds number Re = rho V D / mu, with the velocity and length stated by the caller
//    (e.g. the bulk velocity through the orifice and its equivalent diameter).
#include <vector>

namespace valvesim::postprocess {

/// ISO 5840 EOA in cm^2 from q_RMS [ml/s], mean pressure drop [mmHg] and density [g/cm^3].
/// Throws std::invalid_argument when dp or rho is not positive.
double eoa_iso_cm2(double q_rms_ml_per_s, double dp_mmHg, double rho_g_per_cm3);

/// Continuity EOA [m^2] = Q [m^3/s] / V [m/s]. Throws std::invalid_argument when V <= 0.
double eoa_continuity(double flow_rate, double jet_velocity);

/// Reynolds number rho V D / mu.
double reynolds_number(double density, double velocity, double length, double viscosity);

/// Diameter of the circle with the given area: sqrt(4 A / pi).
double equivalent_diameter(double area);

/// Root mean square of the positive (forward) part of q(t) over the times where q > 0,
/// trapezoidal in t (samples need not be uniform). Zero when q is never positive.
double forward_flow_rms(const std::vector<double>& t, const std::vector<double>& q);

}  // namespace valvesim::postprocess
