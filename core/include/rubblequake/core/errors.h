#pragma once
// Error types shared by every stage.
//
// InputError: the user gave a value outside its allowed range (exit status 2 on the command
// line).  It names the parameter and the allowed range so that the one-line message tells the
// user what to change.  RunError: a computation failed although its input was valid (status 1).
#include <stdexcept>
#include <string>

namespace rubblequake {

class InputError : public std::runtime_error {
 public:
  /// @param parameter  name of the offending parameter as the user sees it (e.g. "diffusivity")
  /// @param problem    what is wrong with the value given
  /// @param allowed    the allowed range or set, in words (e.g. "> 0 m^2/s")
  InputError(std::string parameter, const std::string& problem, std::string allowed);
  const std::string& parameter() const noexcept { return parameter_; }
  const std::string& allowed() const noexcept { return allowed_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string parameter_, problem_, allowed_;
};

class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws InputError unless value > 0 and finite.
void require_positive(const std::string& parameter, double value, const std::string& unit);
/// Throws InputError unless value >= 0 and finite.
void require_non_negative(const std::string& parameter, double value, const std::string& unit);
/// Throws InputError unless lo <= value <= hi.
void require_in_range(const std::string& parameter, double value, double lo, double hi,
                      const std::string& unit);

/// Formats a double compactly (up to 6 significant digits) for messages.
std::string format_number(double v);

}  // namespace rubblequake
