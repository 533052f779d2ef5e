#pragma once

#include <stdexcept>
#include <string>

namespace guidedrl {

// Bad input from the user (config, flag, data file). Reported as one line; the process exits 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A simulation or training that produced NaN/Inf or an exploding response.
class DivergenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace guidedrl
