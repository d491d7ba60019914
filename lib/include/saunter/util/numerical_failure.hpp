#pragma once
/// An outcome of the numerics that a job cannot get past (a singular factorisation, a solver that
/// gave up): not bad input and not a bug. Jobs turn it into a failure status of their result;
/// front ends report it as such (the CLI: exit 3, nothing written).
#include <stdexcept>
#include <string>

namespace saunter {

class NumericalFailure : public std::runtime_error {
 public:
  explicit NumericalFailure(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace saunter
