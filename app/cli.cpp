#include "cli.h"

#include <unistd.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

#include "rubblequake/core/errors.h"

namespace rubblequake::app {

namespace {
std::map<std::string, Subcommand>& registry() {
  static std::map<std::string, Subcommand> r;
  return r;
}
}  // namespace

bool register_subcommand(const Subcommand& cmd) {
  registry()[cmd.name] = cmd;
  return true;
}

const std::map<std::string, Subcommand>& subcommands() { return registry(); }

double parse_number(const std::string& option, const std::string& text) {
  if (text == "inf" || text == "+inf" || text == "infinity") return std::numeric_limits<double>::infinity();
  try {
    size_t pos = 0;
    const double v = std::stod(text, &pos);
    if (pos != text.size()) throw std::invalid_argument("trailing");
    if (!std::isfinite(v)) throw std::invalid_argument("nonfinite");
    return v;
  } catch (const std::exception&) {
    throw InputError(option, "'" + text + "' is not a number", "a decimal number such as 2000 or 1.5e-3");
  }
}

long parse_integer(const std::string& option, const std::string& text, long lo, long hi) {
  const std::string allowed = "an integer " + std::to_string(lo) + " ... " + std::to_string(hi);
  double v = 0.0;
  try {
    v = parse_number(option, text);
  } catch (const InputError&) {
    throw InputError(option, "'" + text + "' is not a number", allowed);
  }
  if (!(std::isfinite(v) && v == std::floor(v)))
    throw InputError(option, "'" + text + "' is not an integer", allowed);
  if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi)))
    throw InputError(option, "got " + text, allowed);
  return static_cast<long>(v);
}

Options::Options(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), description_(std::move(description)) {
  flag("help", "print this help and exit");
}

Options& Options::value(const std::string& name, const std::string& metavar, const std::string& help,
                        const std::string& default_value) {
  specs_.push_back({name, metavar, help, default_value, false});
  return *this;
}

Options& Options::flag(const std::string& name, const std::string& help) {
  specs_.push_back({name, "", help, "", true});
  return *this;
}

const Options::Spec& Options::spec(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return s;
  std::string known;
  for (const auto& s : specs_) known += (known.empty() ? "--" : ", --") + s.name;
  throw InputError("--" + name, "unknown option for '" + command_ + "'", known);
}

bool Options::parse(const std::vector<std::string>& args, std::ostream& out) {
  for (size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    if (a.rfind("--", 0) != 0)
      throw InputError(a, "unexpected argument to '" + command_ + "'", "options of the form --name value; see --help");
    a = a.substr(2);
    std::string val;
    bool has_inline = false;
    if (auto eq = a.find('='); eq != std::string::npos) {
      val = a.substr(eq + 1);
      a = a.substr(0, eq);
      has_inline = true;
    }
    const Spec& s = spec(a);
    if (s.is_flag) {
      if (has_inline) throw InputError("--" + a, "takes no value", "the flag alone");
      values_[a] = "1";
      if (a == "help") {
        help(out);
        return false;
      }
      continue;
    }
    if (!has_inline) {
      if (i + 1 >= args.size()) throw InputError("--" + a, "needs a value", s.metavar);
      val = args[++i];
    }
    values_[a] = val;
  }
  return true;
}

bool Options::given(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

bool Options::is_set(const std::string& name) const { return given(name); }

std::string Options::str(const std::string& name) const {
  const Spec& s = spec(name);
  auto it = values_.find(name);
  return it != values_.end() ? it->second : s.default_value;
}

double Options::number(const std::string& name) const {
  const std::string v = str(name);
  if (v.empty()) throw InputError("--" + name, "is required", spec(name).metavar);
  return parse_number("--" + name, v);
}

long Options::integer(const std::string& name, long lo, long hi) const {
  const std::string v = str(name);
  if (v.empty()) throw InputError("--" + name, "is required", spec(name).metavar);
  return parse_integer("--" + name, v, lo, hi);
}

std::vector<double> Options::list(const std::string& name) const {
  std::vector<double> out;
  std::stringstream ss(str(name));
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parse_number("--" + name, item));
  return out;
}

Vec3 Options::vec3(const std::string& name) const {
  const std::string v = str(name);
  if (v.empty()) throw InputError("--" + name, "is required", "x,y,z in m");
  const auto l = list(name);
  if (l.size() != 3)
    throw InputError("--" + name, "'" + v + "' has " + std::to_string(l.size()) + " components", "exactly three numbers x,y,z");
  return {l[0], l[1], l[2]};
}

void Options::help(std::ostream& out) const {
  out << "usage: rubblequake " << synopsis_ << "\n\n" << description_ << "\n\noptions:\n";
  for (const auto& s : specs_) {
    std::string left = "  --" + s.name + (s.metavar.empty() ? "" : " " + s.metavar);
    if (left.size() < 30) left.resize(30, ' ');
    else left += "\n" + std::string(30, ' ');
    out << left << s.help;
    if (!s.default_value.empty()) out << " [default: " << s.default_value << "]";
    out << "\n";
  }
}

}  // namespace rubblequake::app
