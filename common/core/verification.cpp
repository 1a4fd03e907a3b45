#include "common/core/verification.hpp"

#include <cmath>

namespace valvesim {

VerificationRecord make_record(std::string name, std::string quantity, double value,
                               double reference, double tolerance, std::string source,
                               double scale) {
  VerificationRecord r;
  r.name = std::move(name);
  r.quantity = std::move(quantity);
  r.value = value;
  r.reference = reference;
  r.tolerance = tolerance;
  r.source = std::move(source);
  const double s = scale > 0 ? scale : std::abs(reference);
  r.rel_error = s > 0 ? std::abs(value - reference) / s : std::abs(value - reference);
  r.pass = std::isfinite(value) && r.rel_error <= tolerance;
  return r;
}

}  // namespace valvesim
