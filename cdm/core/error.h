#pragma once
// Exception types for bad input. Every message names what was wrong.

#include <stdexcept>
#include <string>

namespace cdm {

// Base of every error CDM raises for bad input or a failed run.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A config key, value, type or range problem.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A malformed input file or command-line value.
class InputError : public Error {
 public:
  using Error::Error;
};

}  // namespace cdm
