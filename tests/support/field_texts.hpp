#pragma once
// Values with a field list (VisitFields) as (name, text) pairs, one per field in list order,
// to compare two values field by field whatever the field is: a field that a mapping drops
// or swaps shows up by name. Numbers are written exactly (shortest round-trip form).
//
// DistinctPlan() sets every field of a plan to a value of its own; EveryFieldIsSet() checks
// that a value leaves no field at its default, so a field added to a list but not to the
// test value fails the tests that use it.

#include <Eigen/Core>
#include <charconv>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

#include "tlqr/types/plan.hpp"

namespace tlqr::testing {

using FieldTexts = std::vector<std::pair<std::string, std::string>>;

template <class T>
concept HasFieldList = requires(T& t) { T::VisitFields(t, [](const char*, auto&, const auto&...) {}); };

// Declared first: the overloads call each other.
inline std::string Text(const std::string& v);
template <class T>
  requires std::is_arithmetic_v<T>
std::string Text(T v);
template <class E>
  requires std::is_enum_v<E>
std::string Text(E v);
template <class Derived>
std::string Text(const Eigen::DenseBase<Derived>& m);
inline std::string Text(const MatrixSequence& s);
template <class T>
std::string Text(const std::optional<T>& v);
template <class T>
std::string Text(const std::vector<T>& v);
template <class K, class V>
std::string Text(const std::map<K, V>& v);
template <HasFieldList T>
std::string Text(const T& v);

template <HasFieldList T>
FieldTexts Fields(const T& value) {
  FieldTexts out;
  T::VisitFields(value, [&out](const char* name, const auto& field, const auto&...) {
    out.emplace_back(name, Text(field));
  });
  return out;
}

inline std::string Text(const std::string& v) { return "'" + v + "'"; }

template <class T>
  requires std::is_arithmetic_v<T>
std::string Text(T v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else {
    char buf[64];
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    return std::string(buf, end);
  }
}

template <class E>
  requires std::is_enum_v<E>
std::string Text(E v) {
  return std::string(typeid(E).name()) + " " + std::to_string(static_cast<long long>(v));
}

template <class Derived>
std::string Text(const Eigen::DenseBase<Derived>& m) {
  std::string out = std::to_string(m.rows()) + "x" + std::to_string(m.cols()) + ":";
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out += " " + Text(double{m(i, j)});
  return out;
}

inline std::string Text(const MatrixSequence& s) {
  std::string out = std::to_string(s.size()) + " of";
  for (const auto& m : s) out += " [" + Text(m) + "]";
  return out;
}

template <class T>
std::string Text(const std::optional<T>& v) {
  return v ? "some " + Text(*v) : "none";
}

template <class T>
std::string Text(const std::vector<T>& v) {
  std::string out = "[";
  for (const auto& x : v) out += (out.size() > 1 ? ", " : "") + Text(x);
  return out + "]";
}

template <class K, class V>
std::string Text(const std::map<K, V>& v) {
  std::string out = "{";
  for (const auto& [k, x] : v) out += (out.size() > 1 ? ", " : "") + Text(k) + ": " + Text(x);
  return out + "}";
}

template <HasFieldList T>
std::string Text(const T& v) {
  std::string out = "{";
  for (const auto& [name, text] : Fields(v)) out += (out.size() > 1 ? ", " : "") + name + "=" + text;
  return out + "}";
}

/// "" when `a` and `b` have the same text in every field, else one line per field that
/// differs.
template <HasFieldList T>
std::string DifferentFields(const T& a, const T& b) {
  const FieldTexts x = Fields(a), y = Fields(b);
  if (x.size() != y.size()) return "not the same field list";
  std::string out;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i].second != y[i].second)
      out += x[i].first + ": " + x[i].second.substr(0, 200) + " != " + y[i].second.substr(0, 200) + "\n";
  return out;
}

/// "" when no field of `v` is at the value of a default-constructed T and no two fields
/// have the same text; else what is not.
template <HasFieldList T>
std::string EveryFieldIsSet(const T& v) {
  const FieldTexts set = Fields(v), unset = Fields(T{});
  std::string out;
  std::map<std::string, std::string> seen;  // text -> first field with it
  for (std::size_t i = 0; i < set.size(); ++i) {
    if (set[i].second == unset[i].second) out += set[i].first + " is at its default\n";
    const auto [it, fresh] = seen.emplace(set[i].second, set[i].first);
    if (!fresh) out += set[i].first + " has the same value as " + it->second + "\n";
  }
  return out;
}

/// Numbers start, start+1, ... as a rows x cols matrix (column-major fill).
inline Eigen::MatrixXd Counting(int rows, int cols, double start) {
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = start + i + j * rows + 0.5;
  return m;
}

/// An ok plan (nx 3, nu 2, K 4) whose every field has a value of its own: no field at its
/// default, no two fields alike, every matrix entry different. When Plan gains a field,
/// set it here (EveryFieldIsSet fails until then).
inline Plan DistinctPlan() {
  Plan p;
  p.status = Status::kOk;
  p.message = "message-1";
  p.model = "model-2";
  p.nx = 3;
  p.nu = 2;
  p.horizon = 4;
  p.dt = 0.25;
  p.cost = 6.5;
  p.nominal.states = Counting(3, 5, 100);
  p.nominal.controls = Counting(2, 4, 200);
  for (int t = 0; t < 4; ++t) p.gains.push_back(Counting(2, 3, 300 + 10 * t));
  p.details.iterations = 7;
  p.details.solve_time_ms = 8.5;
  p.details.solver = "solver-9";
  p.details.raw_code = -10;
  p.details.raw_message = "raw-message-11";
  p.details.starts_tried = 12;
  p.details.start_index = 13;
  p.details.search_ms = 13.25;
  p.details.stop_reason = "stop-reason-13";
  p.covariance = std::vector<Eigen::MatrixXd>();
  for (int t = 0; t < 5; ++t) p.covariance->push_back(Counting(3, 3, 400 + 10 * t));
  p.noise_sigma = 0.015;
  p.predicted_cost = 16.5;
  p.plan_id = "plan-17";
  p.revision = 18;
  p.start_step = 19;
  p.replan_reason = "reason-20";
  p.trigger_error = 21.5;
  return p;
}

}  // namespace tlqr::testing
