#pragma once
// Thrown by element and material kernels when a trial state is not admissible
// (inverted element, J <= 0, exponent overflow in the Fung law). Nonlinear
// solvers catch it and cut the load or time step back; it never reaches users
// unless cut-backs are exhausted, and then as a valvesim::Error with a fix.
#include <stdexcept>
#include <string>

namespace valvesim::solid {

class NonPhysicalState : public std::runtime_error {
 public:
  explicit NonPhysicalState(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace valvesim::solid
