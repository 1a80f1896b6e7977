#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace sdem {

/// The exit codes of `sdem` (and the `runs` table's exit_status): 0 ok, 1 a runtime failure
/// (RunFailure, a failed realisation), 2 bad input (InputError), 3 interrupted by SIGTERM/SIGINT
/// with checkpoints written (Interrupted): run again to resume.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInterrupted = 3;

/// Input the user has to fix: a bad field, a bad line, an impossible parameter. The command line
/// maps it to exit code 2. The message names the field or line and says what is allowed.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run that failed although its input was valid (non-finite state, excessive overlap, a stage
/// that does not converge). The command line maps it to exit code 1.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run stopped on request (a signal) at a point it can be resumed from: neither a result nor a
/// failure. The command line maps it to exit code 3 (docs/RELIABILITY.md).
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The exit code of the exception being handled (call it inside a catch block): InputError 2,
/// Interrupted 3, anything else 1.
inline int exit_code_of_current_exception() noexcept {
  try {
    throw;
  } catch (const InputError&) {
    return kExitBadInput;
  } catch (const Interrupted&) {
    return kExitInterrupted;
  } catch (...) {
    return kExitFailure;
  }
}

/// A number as error messages show it (6 significant digits, as `std::ostream` does by default).
inline std::string to_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace sdem
