#pragma once
// One field list per config struct. A config struct lists its fields once, in a `visit` function
// that calls a FieldVisitor per field with its key, its accepted range and its doc line; the YAML
// decoder and emitter (core/), the constructor checks (fields/field_check.h) and the docs table
// (fields/field_docs.h) are visitors over that one list, so a field is never listed twice.
// Header-only and free of LibTorch and yaml-cpp: models, replay and envs all sit above it.
#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace mdqn::fields {

/// Accepted integers, closed [lo, hi]. problem() is "" or the "expected ..." phrase.
struct IntRange {
  int64_t lo = std::numeric_limits<int64_t>::min();
  int64_t hi = std::numeric_limits<int64_t>::max();
  std::string problem(int64_t v) const {
    if (v >= lo && v <= hi) return "";
    if (hi == std::numeric_limits<int64_t>::max()) return "an integer >= " + std::to_string(lo);
    return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  std::string text() const {
    if (lo == std::numeric_limits<int64_t>::min() && hi == std::numeric_limits<int64_t>::max()) return "any";
    if (hi == std::numeric_limits<int64_t>::max()) return ">= " + std::to_string(lo);
    return std::to_string(lo) + ".." + std::to_string(hi);
  }
};
inline IntRange at_least(int64_t lo) { return {lo, std::numeric_limits<int64_t>::max()}; }
inline IntRange int_range(int64_t lo, int64_t hi) { return {lo, hi}; }

/// Accepted reals: [lo, hi], with either end open when `open_lo` / `open_hi` (positive() is
/// (0, inf]). NaN is never accepted.
struct RealRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool open_lo = false;
  bool open_hi = false;
  std::string problem(double v) const {
    const bool ok = (open_lo ? v > lo : v >= lo) && (open_hi ? v < hi : v <= hi);
    if (ok) return "";
    if (hi == std::numeric_limits<double>::infinity()) return std::string("a number ") + (open_lo ? "> " : ">= ") + fmt(lo);
    return "a number in " + interval();
  }
  std::string text() const {
    if (hi == std::numeric_limits<double>::infinity()) {
      if (lo == -std::numeric_limits<double>::infinity()) return "any";
      return std::string(open_lo ? "> " : ">= ") + fmt(lo);
    }
    return interval();
  }
  std::string interval() const {
    return std::string(open_lo ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (open_hi ? ")" : "]");
  }
  static std::string fmt(double x) {
    std::ostringstream os;
    os << x;
    return os.str();
  }
};
inline RealRange positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
inline RealRange non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
inline RealRange in_range(double lo, double hi) { return {lo, hi, false}; }
/// (lo, hi), both ends open.
inline RealRange open_range(double lo, double hi) { return {lo, hi, true, true}; }
/// (lo, hi], the lower end open.
inline RealRange above_up_to(double lo, double hi) { return {lo, hi, true, false}; }

/// Accepted free text: `problem` returns "" or the "expected ..." phrase for a value, and
/// `accepted` says the same for the docs table.
struct TextRule {
  std::string accepted;
  std::function<std::string(const std::string&)> problem;
};

/// Walks the fields of a config struct. Every method receives the field by reference: decoders
/// write it, the others only read it.
class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void field(const char* key, bool& v, const char* doc) = 0;
  virtual void field(const char* key, int64_t& v, IntRange range, const char* doc) = 0;
  virtual void field(const char* key, double& v, RealRange range, const char* doc) = 0;
  /// An `int` field (envs keep upstream's int types), walked as an int64_t in `range`, which
  /// must lie within int.
  void field(const char* key, int& v, IntRange range, const char* doc) {
    int64_t wide = v;
    field(key, wide, range, doc);
    v = static_cast<int>(wide);
  }
  /// A free string, checked by `rule`.
  virtual void text(const char* key, std::string& v, const TextRule& rule, const char* doc) = 0;
  /// A string restricted to `choices`.
  virtual void choice(const char* key, std::string& v, const std::vector<std::string>& choices, const char* doc) = 0;
  /// A list of integers, each in `each`.
  virtual void list(const char* key, std::vector<int64_t>& v, IntRange each, const char* doc) = 0;
  /// A list of reals, each in `each`.
  virtual void list(const char* key, std::vector<double>& v, RealRange each, const char* doc) = 0;
  /// A nested mapping whose fields `body` visits.
  virtual void section(const char* key, const std::function<void(FieldVisitor&)>& body, const char* doc) = 0;
  /// A rule across fields of this mapping, checked after they are read: `problem` is "" when it
  /// holds, else the "expected ..., got ..." message reported at `key`.
  virtual void rule(const char* key, const std::string& problem) = 0;
};

}  // namespace mdqn::fields
