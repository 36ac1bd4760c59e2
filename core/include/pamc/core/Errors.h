#pragma once
// The two ways a calibration can refuse, mapped to the CLI's exit codes (frames-and-formats.md).

#include <stdexcept>
#include <string>

namespace pamc::core {

// Unusable input: unreadable file, bad JSON, a bad pose, too few samples, PAMC without
// body_in_flange. The message names the file, the sample and the key. CLI exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The data cannot determine the answer (rotation axes all parallel, too little rotation). The
// message says what is missing and which poses to add. CLI exit code 3.
class UnobservableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pamc::core
