#pragma once
// Error types shared by every layer.
//
// InputError is a user's mistake (bad key, bad value, missing file, inconsistent
// geometry): the app prints its message on one line and exits with code 2.
// SolverError is a numerical failure the user can act on (non-convergence,
// singular matrix): same treatment, message includes the residual reached.
// Internal invariants use assert().
#include <stdexcept>
#include <string>

namespace aqueous {

class InputError : public std::runtime_error {
public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

class SolverError : public std::runtime_error {
public:
  explicit SolverError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace aqueous
