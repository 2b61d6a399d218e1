#include "tlqr/io/json_io.hpp"

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "tlqr/types/limits.hpp"
#include "tlqr/types/validate.hpp"

namespace tlqr {
namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw JsonError(BoundMessage(path + ": " + what));
}

// A value for a message, bounded (docs/request.md "Limits"): strings quoted, arrays and
// objects by their type only, other values as written.
std::string Snippet(const json& j) {
  if (j.is_string()) return Quote(j.get_ref<const std::string&>());
  if (j.is_structured()) return std::string("an ") + j.type_name();
  return j.dump();
}

// The path of a key below `path`, the key shown bounded (Shown()).
std::string Below(const std::string& path, const std::string& key) {
  return path.empty() ? Shown(key) : path + "." + Shown(key);
}

template <class T>
concept Visitable = requires(T& t) { T::VisitFields(t, [](const char*, auto&) {}); };

template <Visitable T>
void Read(const json& j, T& v, const std::string& path);
template <class T>
void Read(const json& j, std::optional<T>& v, const std::string& path);

void Read(const json& j, double& v, const std::string& path) {
  if (!j.is_number()) Fail(path, "must be a number, got " + std::string(j.type_name()));
  v = j.get<double>();
}

void Read(const json& j, int& v, const std::string& path) {
  if (j.is_number_integer() || j.is_number_unsigned()) {
    const auto w = j.get<long long>();
    if (w < std::numeric_limits<int>::min() || w > std::numeric_limits<int>::max())
      Fail(path, "is out of range");
    v = static_cast<int>(w);
    return;
  }
  if (j.is_number_float()) {
    const double d = j.get<double>();
    if (std::floor(d) == d && std::abs(d) < 2e9) {
      v = static_cast<int>(d);
      return;
    }
  }
  Fail(path, "must be a whole number, got " + Snippet(j));
}

void Read(const json& j, bool& v, const std::string& path) {
  if (!j.is_boolean()) Fail(path, "must be true or false, got " + Snippet(j));
  v = j.get<bool>();
}

void Read(const json& j, std::string& v, const std::string& path) {
  if (!j.is_string()) Fail(path, "must be a string, got " + std::string(j.type_name()));
  v = j.get<std::string>();
}

template <class T>
void Read(const json& j, std::vector<T>& v, const std::string& path) {
  if (!j.is_array()) Fail(path, "must be an array, got " + std::string(j.type_name()));
  v.clear();
  v.resize(j.size());
  for (size_t i = 0; i < j.size(); ++i) Read(j[i], v[i], path + "[" + std::to_string(i) + "]");
}

void Read(const json& j, std::map<std::string, double>& v, const std::string& path) {
  if (!j.is_object()) Fail(path, "must be an object of numbers");
  v.clear();
  for (const auto& [key, value] : j.items()) Read(value, v[key], Below(path, key));
}

template <class T>
void Read(const json& j, std::optional<T>& v, const std::string& path) {
  if (j.is_null()) {
    v.reset();
    return;
  }
  T value{};
  Read(j, value, path);
  v = std::move(value);
}

template <Visitable T>
void Read(const json& j, T& v, const std::string& path) {
  if (!j.is_object()) Fail(path, "must be an object, got " + std::string(j.type_name()));
  std::set<std::string> known;
  T::VisitFields(v, [&](const char* name, auto& field) {
    known.insert(name);
    auto it = j.find(name);
    if (it != j.end()) Read(*it, field, path.empty() ? name : path + "." + name);
  });
  for (const auto& [key, unused] : j.items()) {
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      Fail(Below(path, key), "unknown field; known fields are " + list);
    }
  }
}

template <class T>
json Write(const T& v) {
  if constexpr (Visitable<T>) {
    json j = json::object();
    T::VisitFields(v, [&](const char* name, const auto& field) {
      if constexpr (requires { field.has_value(); }) {
        if (field) j[name] = Write(*field);
      } else {
        j[name] = Write(field);
      }
    });
    return j;
  } else if constexpr (requires { typename T::mapped_type; }) {
    return json(v);
  } else if constexpr (requires { typename T::value_type; } && !std::is_same_v<T, std::string>) {
    json a = json::array();
    for (const auto& e : v) a.push_back(Write(e));
    return a;
  } else {
    return json(v);
  }
}

json Parse(std::string_view text) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw JsonError(BoundMessage(std::string("malformed JSON: ") + e.what()));
  }
}

// nlohmann's parser keeps the last of two equal keys in an object; a request must not have
// any (which one counts would be the parser's choice). Parsing with a callback that keeps a
// stack of the containers being read finds the first duplicate and its path.
class DuplicateKeys {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        Element();
        stack_.push_back({event == json::parse_event_t::object_start, {}, {}, 0});
        break;
      case json::parse_event_t::key: {
        Frame& top = stack_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second && first_.empty()) first_ = Path();
        break;
      }
      case json::parse_event_t::value:
        Element();
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack_.pop_back();
        break;
    }
    return true;
  }
  /// The path of the first key given twice ("model_params.wheelbase"), or "".
  const std::string& first() const { return first_; }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;  ///< object: the key being read
    size_t next = 0;  ///< array: the index of the next element
  };
  void Element() {
    if (!stack_.empty() && !stack_.back().object) ++stack_.back().next;
  }
  std::string Path() const {
    std::string path;
    for (const Frame& f : stack_) {
      if (f.object) {
        path = Below(path, f.key);
      } else {
        path += "[" + std::to_string(f.next - 1) + "]";
      }
    }
    return path;
  }
  std::vector<Frame> stack_;
  std::string first_;
};

// Parse() for requests: a key given twice in any object is an error naming it.
json ParseUnique(std::string_view text) {
  DuplicateKeys duplicates;
  json j;
  try {
    j = json::parse(text, std::ref(duplicates));
  } catch (const json::exception& e) {
    throw JsonError(BoundMessage(std::string("malformed JSON: ") + e.what()));
  }
  if (!duplicates.first().empty()) Fail(duplicates.first(), "is given twice; give each key once");
  return j;
}

// --- The plan: written and read from Plan::VisitFields (docs/plan.md). ---

using ordered_json = nlohmann::ordered_json;

template <class... A>
Presence PresenceOf(const A&... attrs) {
  Presence p = Presence::kUnlessFailed;
  ([&] {
    if constexpr (std::is_same_v<A, Presence>) p = attrs;
  }(), ...);
  return p;
}

bool IsDefault(Status) { return false; }
bool IsDefault(int v) { return v == 0; }
bool IsDefault(double v) { return v == 0; }
bool IsDefault(const std::string& v) { return v.empty(); }
bool IsDefault(const Eigen::MatrixXd& v) { return v.size() == 0; }
bool IsDefault(const MatrixSequence& v) { return v.empty(); }

template <class M>
ordered_json Nested(const M& m) {  // rows of numbers
  ordered_json rows = ordered_json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    ordered_json row = ordered_json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

template <class M>
ordered_json Flat(const M& m) {  // one row-major row
  ordered_json flat = ordered_json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) flat.push_back(m(i, j));
  return flat;
}

template <class T, class... A>
  requires(std::is_arithmetic_v<T> || std::is_same_v<T, std::string>)
ordered_json Value(const T& v, const A&...) {
  return v;
}
ordered_json Value(Status v, Presence) { return std::string(ToString(v)); }
ordered_json Value(const Eigen::MatrixXd& m, const StepColumns&) { return Nested(m.transpose()); }
template <class Sequence>
ordered_json Value(const Sequence& matrices, const StepMatrices& shape) {
  ordered_json out = ordered_json::array();
  for (const auto& m : matrices) out.push_back(shape.flat ? Flat(m) : Nested(m));
  return out;
}

// The member of `j` that a dotted name ("details.raw_code") names, created on first use.
ordered_json& Slot(ordered_json& j, std::string_view name) {
  const auto dot = name.find('.');
  if (dot == std::string_view::npos) return j[std::string(name)];
  return Slot(j[std::string(name.substr(0, dot))], name.substr(dot + 1));
}

class PlanWriter {
 public:
  explicit PlanWriter(bool ok) : ok_(ok) {}

  template <class T, class... A>
  void operator()(const char* name, const std::optional<T>& field, const A&... attrs) {
    if (field) Slot(out_, name) = Value(*field, attrs...);
  }
  template <class T, class... A>
  void operator()(const char* name, const T& field, const A&... attrs) {
    const Presence when = PresenceOf(attrs...);
    const bool write = when == Presence::kAlways || !IsDefault(field) ||
                       (when == Presence::kUnlessFailed && ok_);
    if (write) Slot(out_, name) = Value(field, attrs...);
  }
  ordered_json& out() { return out_; }

 private:
  bool ok_;
  ordered_json out_ = ordered_json::object();
};

// A reader's size checks; the shape comes from the plan's nx, nu and horizon.
void CheckDims(const std::string& name, std::initializer_list<int> dims) {
  for (int d : dims)
    if (d < 0) Fail(name, "the plan's nx, nu and horizon must not be negative");
}
void CheckCount(const std::string& name, std::size_t have, long long want, const char* what) {
  if (static_cast<long long>(have) != want)
    Fail(name, "has " + std::to_string(have) + " " + what + ", expected " + std::to_string(want));
}

std::string At(const std::string& name, std::size_t i) { return name + "[" + std::to_string(i) + "]"; }

class PlanReader {
 public:
  PlanReader(const json& j, const Plan& plan) : j_(j), plan_(plan) {}

  template <class T, class... A>
  void operator()(const char* name, T& field, const A&... attrs) {
    Read(Find(name), field, name, attrs...);
  }

 private:
  // The value a dotted name ("details.raw_code") names; nullptr when missing or null.
  const json* Find(std::string_view name) const {
    const json* at = &j_;
    for (std::size_t from = 0;;) {
      const auto dot = name.find('.', from);
      const auto it = at->find(std::string(name.substr(from, dot - from)));
      if (it == at->end() || it->is_null()) return nullptr;
      if (dot == std::string_view::npos) return &*it;
      if (!it->is_object()) Fail(std::string(name.substr(0, dot)), "must be an object");
      at = &*it;
      from = dot + 1;
    }
  }

  template <class T, class... A>
  void Read(const json* value, T& field, const std::string& name, const A&...) {
    if (value) tlqr::Read(*value, field, name);
  }
  template <class T, class... A>
  void Read(const json* value, std::optional<T>& field, const std::string& name, const A&... attrs) {
    if (!value) return field.reset();
    Read(value, field.emplace(), name, attrs...);
  }
  void Read(const json* value, Status& field, const std::string& name, Presence) {
    std::string list;
    for (int i = 0; i <= static_cast<int>(Status::kInternalError); ++i)
      list += (i ? ", " : "") + std::string(ToString(static_cast<Status>(i)));
    if (!value) Fail(name, "is required; one of " + list);
    std::string text;
    tlqr::Read(*value, text, name);
    const auto status = StatusFromString(text);
    if (!status) Fail(name, "unknown status '" + text + "'; one of " + list);
    field = *status;
  }
  // An empty (or missing) array of a failure means "none": a failure may carry no
  // trajectory. Any other array must have the shape.
  void Read(const json* value, Eigen::MatrixXd& field, const std::string& name, const StepColumns& shape) {
    NumberRows rows;
    if (value) tlqr::Read(*value, rows, name);
    if (rows.empty() && !plan_.ok()) return;
    CheckDims(name, {shape.rows, shape.count});
    CheckCount(name, rows.size(), shape.count, "rows");
    for (std::size_t t = 0; t < rows.size(); ++t) CheckCount(At(name, t), rows[t].size(), shape.rows, "numbers");
    field.resize(shape.rows, shape.count);
    for (std::size_t t = 0; t < rows.size(); ++t)
      for (int i = 0; i < shape.rows; ++i) field(i, static_cast<Eigen::Index>(t)) = rows[t][i];
  }
  template <class Sequence>
    requires(std::is_same_v<Sequence, MatrixSequence> || std::is_same_v<Sequence, std::vector<Eigen::MatrixXd>>)
  void Read(const json* value, Sequence& field, const std::string& name, const StepMatrices& shape) {
    std::vector<NumberRows> blocks;  // each: `rows` rows of `cols` numbers, or one flat row
    if (value && shape.flat) {
      NumberRows flats;
      tlqr::Read(*value, flats, name);
      for (auto& f : flats) blocks.push_back(NumberRows{std::move(f)});
    } else if (value) {
      tlqr::Read(*value, blocks, name);
    }
    if (blocks.empty() && !plan_.ok()) return;
    CheckDims(name, {shape.count, shape.rows, shape.cols});
    CheckCount(name, blocks.size(), shape.count, shape.flat ? "rows" : "matrices");
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      const std::string at = At(name, k);
      if (shape.flat) {
        CheckCount(at, blocks[k][0].size(), static_cast<long long>(shape.rows) * shape.cols, "numbers");
      } else {
        CheckCount(at, blocks[k].size(), shape.rows, "rows");
        for (int i = 0; i < shape.rows; ++i) CheckCount(At(at, i), blocks[k][i].size(), shape.cols, "numbers");
      }
    }
    field = Sequence();
    MatrixSequence::RowMajor m(shape.rows, shape.cols);
    for (const auto& block : blocks) {
      for (int i = 0; i < shape.rows; ++i)
        for (int c = 0; c < shape.cols; ++c)
          m(i, c) = shape.flat ? block[0][static_cast<std::size_t>(i) * shape.cols + c] : block[i][c];
      field.push_back(m);
    }
  }

  const json& j_;
  const Plan& plan_;
};

}  // namespace

Request ParseRequest(std::string_view text) { return RequestFromJson(ParseUnique(text)); }

Request RequestFromJson(const json& j) {
  if (!j.is_object()) throw JsonError("request: must be a JSON object");
  for (const char* field : Request::kRequired)
    if (!j.contains(field) && !(std::string_view(field) == "model" && j.contains("model_definition")))
      Fail(field, "is required");
  Request r;
  Read(j, r, "");
  // The length limits of the strings (limits.hpp), with the validator's messages.
  if (const StatusMessage names = CheckNames(r); !names.ok()) throw JsonError(names.message);
  return r;
}

std::string RequestToJson(const Request& request) { return Write(request).dump(); }

std::string PlanToJson(const Plan& p, int indent) {
  PlanWriter writer(p.ok());
  Plan::VisitFields(p, writer);
  return writer.out().dump(indent);
}

Plan ParsePlan(std::string_view text) {
  const json j = Parse(text);
  if (!j.is_object()) throw JsonError("plan: must be a JSON object");
  Plan p;
  Plan::VisitFields(p, PlanReader(j, p));
  using Dimension = std::pair<const char*, int>;
  for (const auto& [name, value] : {Dimension{"nx", p.nx}, Dimension{"nu", p.nu}, Dimension{"horizon", p.horizon}})
    if (value < 0) Fail(name, "must not be negative, got " + std::to_string(value));
  return p;
}

}  // namespace tlqr
