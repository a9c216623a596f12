#pragma once
// A parameter-file subsection declared once (docs/parameters.md, "Each entry declared once").
//
// A stage lists its entries in one template,
//
//   template <class D, class F>
//   void visit(D& d, F& f) {
//     f.enter("Source");
//     f("Width", d.source_width, prm::ranged(physical::source_width), "Standard deviation ..., m.");
//     f("Energy normalisation", prm::choice(d.normalisation, to_string, parse_normalisation),
//       P::Selection("conserving|paper-implied"), "How eps maps to energy ...");
//     f.leave();
//   }
//
// name, field, pattern and documentation in one statement, and declares, reads and stores the
// subsection by walking that list with the walkers below:
//
//   prm::Declare f(prm);  visit(defaults, f);   // declare_entry(name, text(default), pattern, doc)
//   prm::Read f(prm);     visit(values, f);     // the field from the handler's value
//   prm::Store f(prm);    visit(values, f);     // set(name, text(field))
//
// A field is a double, long, int, unsigned, std::uint64_t, std::string, bool or Vec3 ("x, y, z"),
// or one of the adapters: prm::choice(field, to_string, parse) (an enum and its names),
// prm::in_units(field, unit) (the file holds field / unit: years for a field in seconds) and
// prm::number_or_inf(field) (a double that may be "inf", which deal.II's Double pattern refuses).
// Doubles are written with the fewest digits that read back to the same value (prm::number), so
// a stored subsection reads back bit for bit.  (deal.II's ParameterHandler::add_parameter would
// bind the fields as well, but it writes a double with 6 significant digits.)
//
// This header includes deal.II: include it from a stage's .prm implementation (rq_<stage>_prm),
// never from a public header that a deal.II-free library includes.  It is header-only, so a
// stage's .prm target needs no other rubblequake library for it.
#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/vec3.h"

namespace rubblequake::prm {

namespace detail {
/// The shortest "%.<d>g" text, d >= min_digits, that reads back to exactly v ("inf", "-inf" for
/// the infinities).  min_digits = 6 is prm::number; a larger one keeps a listing that used a
/// fixed precision unchanged wherever that precision already read back.
inline std::string number_text(double v, int min_digits = 6) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  for (int digits = min_digits; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// Three comma-separated numbers; InputError(entry) unless exactly three.
inline Vec3 vec3_from_text(const std::string& entry, const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stod(item));
  if (v.size() != 3) throw InputError(entry, "needs three numbers", "x, y, z");
  return {v[0], v[1], v[2]};
}

/// A number that may be "inf"; InputError("Subsection/Entry") for anything else that is not one.
inline double number_or_inf_from_text(const std::string& path, const std::string& text) {
  if (text == "inf" || text == "+inf" || text == "infinity") return INFINITY;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw InputError(path, "'" + text + "' is not a number", "a decimal number, or inf");
  return v;
}
}  // namespace detail

/// The deal.II pattern of a physical range, so that the listing shows it as "allowed".
inline dealii::Patterns::Double ranged(const physical::Range& r) { return dealii::Patterns::Double(r.lo, r.hi); }

// ---- field adapters ------------------------------------------------------------------------

/// An enum (or any value) stored as a name: to_text(field) in the file, parse(name) back.
template <class T>
struct Choice {
  T& field;
  std::string (*to_text)(std::remove_const_t<T>);
  std::remove_const_t<T> (*parse)(const std::string&);
};
/// prm::choice(d.limits, to_string, parse_limits_choice): the overload of to_string that takes
/// the field's type is picked (a captureless lambda converts too).
template <class T>
Choice<T> choice(T& field, std::string (*to_text)(std::remove_const_t<T>),
                 std::remove_const_t<T> (*parse)(const std::string&)) {
  return {field, to_text, parse};
}

/// A double held in the file in another unit: the file's value is field / unit (years for a
/// field in seconds: prm::in_units(d.lifetime, constants::seconds_per_year)).
template <class T>
struct InUnits {
  T& field;
  double unit;
};
template <class T>
InUnits<T> in_units(T& field, double unit) {
  static_assert(std::is_same_v<std::remove_const_t<T>, double>, "in_units adapts a double");
  return {field, unit};
}

/// A double that may be "inf" (read with an InputError naming "Subsection/Entry" otherwise).
template <class T>
struct NumberOrInf {
  T& field;
};
template <class T>
NumberOrInf<T> number_or_inf(T& field) {
  static_assert(std::is_same_v<std::remove_const_t<T>, double>, "number_or_inf adapts a double");
  return {field};
}

/// A double that is "auto" or a number in [lo, hi]: the field holds -1 for auto (the library's
/// sentinel) and the value otherwise.  The file says "auto" (-1 is read as auto too, the text
/// of earlier versions); any other negative or out-of-range number is an InputError naming
/// "Subsection/Entry" and the allowed values.
template <class T>
struct AutoOr {
  T& field;
  double lo, hi;
};
template <class T>
AutoOr<T> auto_or(T& field, double lo, double hi) {
  static_assert(std::is_same_v<std::remove_const_t<T>, double>, "auto_or adapts a double");
  return {field, lo, hi};
}

// ---- the text of a field (declared default, stored value) ----------------------------------

inline std::string text(double v, int digits) { return detail::number_text(v, digits); }
inline std::string text(long v, int) { return std::to_string(v); }
inline std::string text(int v, int) { return std::to_string(v); }
inline std::string text(unsigned v, int) { return std::to_string(v); }
inline std::string text(unsigned long v, int) { return std::to_string(v); }
inline std::string text(unsigned long long v, int) { return std::to_string(v); }
inline std::string text(const std::string& v, int) { return v; }
inline std::string text(bool v, int) { return v ? "true" : "false"; }
inline std::string text(const Vec3& v, int digits) {
  return text(v[0], digits) + ", " + text(v[1], digits) + ", " + text(v[2], digits);
}
template <class T>
std::string text(const Choice<T>& c, int) {
  return c.to_text(c.field);
}
// field / unit: a field read from the file (years * unit) reads back to itself bit for bit.
// (Not every double is such a product: about 1 in 25 second counts has no year count whose
// product with the unit gives it back, and those read back to the nearest that has.)
template <class T>
std::string text(const InUnits<T>& c, int digits) {
  return text(c.field / c.unit, digits);
}
template <class T>
std::string text(const NumberOrInf<T>& c, int digits) {
  return text(static_cast<double>(c.field), digits);
}
template <class T>
std::string text(const AutoOr<T>& c, int digits) {
  return c.field < 0 ? std::string("auto") : text(static_cast<double>(c.field), digits);
}
// A string literal is not a field (it would convert to bool).
void text(const char*, int) = delete;

// ---- the walkers ---------------------------------------------------------------------------

/// What every walker shares: it opens and closes the subsections in the handler and knows the
/// path of the entry it is at ("Source/Width": the walk's own subsections, below wherever the
/// handler was when the walk began).  min_digits: see detail::number_text.
struct Walker {
  dealii::ParameterHandler& prm;
  int min_digits;
  std::vector<std::string> path;

  explicit Walker(dealii::ParameterHandler& handler, int digits = 6) : prm(handler), min_digits(digits) {}

  void enter(const std::string& s) {
    prm.enter_subsection(s);
    path.push_back(s);
  }
  void leave() {
    prm.leave_subsection();
    path.pop_back();
  }
  /// "Sub/Sub/name" of an entry of the current subsection.
  std::string entry_path(const std::string& name) const {
    std::string p;
    for (const auto& s : path) p += s + "/";
    return p + name;
  }
};

/// Declares each entry with the field's value as its default.
struct Declare : Walker {
  using Walker::Walker;
  template <class T>
  void operator()(const std::string& name, const T& field, const dealii::Patterns::PatternBase& pattern,
                  const std::string& doc) {
    prm.declare_entry(name, text(field, min_digits), pattern, doc);
  }
};

/// Sets each entry (already declared) to the field's value.
struct Store : Walker {
  using Walker::Walker;
  template <class T>
  void operator()(const std::string& name, const T& field, const dealii::Patterns::PatternBase&, const std::string&) {
    prm.set(name, text(field, min_digits));
  }
};

/// Reads each entry into its field (after prm.parse_input; the patterns have checked the text).
struct Read : Walker {
  using Walker::Walker;
  using Pattern = dealii::Patterns::PatternBase;
  void operator()(const std::string& name, double& f, const Pattern&, const std::string&) { f = prm.get_double(name); }
  void operator()(const std::string& name, long& f, const Pattern&, const std::string&) { f = prm.get_integer(name); }
  void operator()(const std::string& name, int& f, const Pattern&, const std::string&) {
    f = static_cast<int>(prm.get_integer(name));
  }
  void operator()(const std::string& name, unsigned& f, const Pattern&, const std::string&) {
    f = static_cast<unsigned>(prm.get_integer(name));
  }
  void operator()(const std::string& name, unsigned long& f, const Pattern&, const std::string&) {
    f = static_cast<unsigned long>(prm.get_integer(name));
  }
  void operator()(const std::string& name, unsigned long long& f, const Pattern&, const std::string&) {
    f = static_cast<unsigned long long>(prm.get_integer(name));
  }
  void operator()(const std::string& name, std::string& f, const Pattern&, const std::string&) { f = prm.get(name); }
  void operator()(const std::string& name, bool& f, const Pattern&, const std::string&) { f = prm.get_bool(name); }
  void operator()(const std::string& name, Vec3& f, const Pattern&, const std::string&) {
    f = detail::vec3_from_text(name, prm.get(name));
  }
  template <class T>
  void operator()(const std::string& name, const Choice<T>& c, const Pattern&, const std::string&) {
    c.field = c.parse(prm.get(name));
  }
  template <class T>
  void operator()(const std::string& name, const InUnits<T>& c, const Pattern&, const std::string&) {
    c.field = prm.get_double(name) * c.unit;
  }
  template <class T>
  void operator()(const std::string& name, const NumberOrInf<T>& c, const Pattern&, const std::string&) {
    c.field = detail::number_or_inf_from_text(entry_path(name), prm.get(name));
  }
  template <class T>
  void operator()(const std::string& name, const AutoOr<T>& c, const Pattern&, const std::string&) {
    const std::string t = prm.get(name);
    const std::string allowed = "auto, or a number in [" + detail::number_text(c.lo) + ", " + detail::number_text(c.hi) + "]";
    if (t == "auto") {
      c.field = -1.0;
      return;
    }
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !std::isfinite(v)) throw InputError(entry_path(name), "'" + t + "'", allowed);
    if (v == -1.0) {  // auto, as earlier versions wrote it
      c.field = -1.0;
      return;
    }
    if (v < c.lo || v > c.hi) throw InputError(entry_path(name), "got " + t, allowed);
    c.field = v;
  }
};

}  // namespace rubblequake::prm
