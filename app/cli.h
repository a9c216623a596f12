#pragma once
// The command-line framework of `rubblequake <subcommand> [options]`.
//
// Each subcommand lives in its own app/cmd_<name>.cpp and registers itself with
// RQ_REGISTER_SUBCOMMAND; app/CMakeLists.txt compiles every cmd_*.cpp into the executable, so a
// new stage adds a subcommand without editing shared files.  Conventions:
//   * SI units on the command line; --help on every subcommand; --json prints one JSON object,
//     built as an nlohmann::ordered_json (keys in the order they are set; non-finite numbers null).
//   * bad input: InputError -> one line "rubblequake: error: ..." on stderr, exit status 2;
//     run failure: RunError -> same form, exit status 1.
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "rubblequake/core/vec3.h"
#include "rubblequake/output/progress.h"

namespace rubblequake::app {

using SubcommandFn = int (*)(const std::vector<std::string>& args);

struct Subcommand {
  std::string name;
  std::string summary;
  SubcommandFn run;
};

bool register_subcommand(const Subcommand& cmd);
const std::map<std::string, Subcommand>& subcommands();

#define RQ_REGISTER_SUBCOMMAND(NAME, SUMMARY, FN) \
  static const bool rq_registered_##FN = ::rubblequake::app::register_subcommand({NAME, SUMMARY, FN})

/// A small, strict option parser: every option is declared with a help string; unknown options,
/// missing values and malformed numbers are InputErrors naming the option.
class Options {
 public:
  Options(std::string command, std::string synopsis, std::string description);

  /// An option taking a value.  default_value "" means no default (the option is optional or
  /// required by the subcommand's own logic).
  Options& value(const std::string& name, const std::string& metavar, const std::string& help,
                 const std::string& default_value = "");
  Options& flag(const std::string& name, const std::string& help);

  /// Parses args; returns false if --help was given (help already printed to out).
  bool parse(const std::vector<std::string>& args, std::ostream& out);

  bool given(const std::string& name) const;
  bool is_set(const std::string& flag_name) const;
  std::string str(const std::string& name) const;
  double number(const std::string& name) const;          ///< accepts "inf"
  /// An integer in [lo, hi]: "2.9", "inf", "1e20" or anything out of range is an InputError
  /// naming the option (never truncated or cast).
  long integer(const std::string& name, long lo, long hi) const;
  std::vector<double> list(const std::string& name) const;  ///< comma-separated numbers
  Vec3 vec3(const std::string& name) const;               ///< exactly three numbers x,y,z
  void help(std::ostream& out) const;

 private:
  struct Spec {
    std::string name, metavar, help, default_value;
    bool is_flag;
  };
  const Spec& spec(const std::string& name) const;
  std::string command_, synopsis_, description_;
  std::vector<Spec> specs_;
  std::map<std::string, std::string> values_;
};

/// Parses a number with the whole string consumed ("inf" allowed); InputError otherwise.
double parse_number(const std::string& option, const std::string& text);
/// Parses an integer in [lo, hi] (a number whose value is a whole number, e.g. "3" or "3e2");
/// InputError(option, ..., "an integer lo ... hi") otherwise.
long parse_integer(const std::string& option, const std::string& text, long lo, long hi);

using output::Progress;  ///< progress on long runs (rubblequake/output/progress.h)

}  // namespace rubblequake::app
