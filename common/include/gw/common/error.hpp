#pragma once
// One exception type for user-facing failures (bad input, unwritable output, solver failure).
// Executables catch it at the top, print what() to stderr and exit non-zero.
#include <stdexcept>
#include <string>

namespace gw {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input: names the file, key and value in the message.
class InputError : public Error {
 public:
  using Error::Error;
};

}  // namespace gw
