// The user contract in docs/ covers every field of the JSON: each field the request reader
// accepts has a table row in docs/request.md, each key the plan writer produces one in
// docs/plan.md, whose first cell is the name in backticks ("| `horizon` | integer | ...").
// The names come from the code (the request's VisitFields lists, which the reader uses for
// its known fields, and the keys of a written plan), so a field added without documentation
// fails here.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "tlqr/io/json_io.hpp"

namespace tlqr {
namespace {

using Names = std::set<std::string>;

std::string ReadDoc(const std::string& name) {
  std::ifstream in(std::string(TLQR_DOCS_DIR) + "/" + name);
  if (!in) {
    ADD_FAILURE() << "cannot read " << TLQR_DOCS_DIR << "/" << name;
    return "";
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// The names in backticks that open a Markdown table row: "| `name` | ..." gives "name".
Names RowNames(const std::string& markdown) {
  Names names;
  std::istringstream in(markdown);
  for (std::string line; std::getline(in, line);) {
    const std::string row = Trim(line);
    if (row.size() < 2 || row[0] != '|') continue;
    const auto end = row.find('|', 1);
    if (end == std::string::npos) continue;
    const std::string cell = Trim(row.substr(1, end - 1));
    if (cell.size() > 2 && cell.front() == '`' && cell.back() == '`')
      names.insert(cell.substr(1, cell.size() - 2));
  }
  return names;
}

// "" when every name has a row, else the list of those that have none.
std::string Missing(const Names& wanted, const Names& rows) {
  std::string missing;
  for (const auto& name : wanted)
    if (!rows.count(name)) missing += (missing.empty() ? "`" : ", `") + name + "`";
  return missing;
}

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

template <class T>
concept Visitable = requires(T& t) { T::VisitFields(t, [](const char*, auto&) {}); };

template <class T>
void CollectFields(const std::string& prefix, Names& out);

// The nested fields of a field of type F at `path`: through optionals, into the elements of
// arrays ("obstacles[i]"), into objects ("bounds.u_min").
template <class F>
void CollectNested(const std::string& path, Names& out) {
  if constexpr (IsOptional<F>::value) {
    CollectNested<typename F::value_type>(path, out);
  } else if constexpr (IsVector<F>::value) {
    CollectNested<typename F::value_type>(path + "[i]", out);
  } else if constexpr (Visitable<F>) {
    CollectFields<F>(path + ".", out);
  }
}

template <class T>
void CollectFields(const std::string& prefix, Names& out) {
  T value{};
  T::VisitFields(value, [&](const char* name, auto& field) {
    out.insert(prefix + name);
    CollectNested<std::decay_t<decltype(field)>>(prefix + name, out);
  });
}

Names RequestFields() {
  Names names;
  CollectFields<Request>("", names);
  return names;
}

// A plan with every optional part filled: covariance, noise, the service's ids and the
// replan fields. When Plan gains an optional part, fill it here.
Plan FullPlan() {
  Plan p;
  p.status = Status::kOk;
  p.message = "m";
  p.model = "car";
  p.nx = 1;
  p.nu = 1;
  p.horizon = 1;
  p.dt = 0.5;
  p.cost = 1.0;
  p.nominal.states = Eigen::MatrixXd::Zero(1, 2);
  p.nominal.controls = Eigen::MatrixXd::Zero(1, 1);
  p.gains.push_back(Eigen::MatrixXd::Ones(1, 1));
  p.details.solver = "riccati";
  p.details.iterations = 3;
  p.details.solve_time_ms = 0.1;
  p.details.raw_code = 0;
  p.details.raw_message = "Solve_Succeeded";
  p.details.starts_tried = 4;
  p.details.start_index = 1;
  p.covariance = std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1)};
  p.noise_sigma = 0.01;
  p.predicted_cost = 1.1;
  p.plan_id = "server-1";
  p.revision = 1;
  p.start_step = 1;
  p.replan_reason = "tracking_error";
  p.trigger_error = 0.3;
  return p;
}

// Every key of a JSON value, nested ones as "details.raw_code" (elements of arrays as "[i]").
void CollectKeys(const nlohmann::json& j, const std::string& path, Names& out) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      const std::string name = path.empty() ? key : path + "." + key;
      out.insert(name);
      CollectKeys(value, name, out);
    }
  } else if (j.is_array()) {
    for (const auto& element : j) CollectKeys(element, path + "[i]", out);
  }
}

Names PlanKeys() {
  Names names;
  CollectKeys(nlohmann::json::parse(PlanToJson(FullPlan())), "", names);
  return names;
}

TEST(DocsCoverage, TheFieldListsAreComplete) {
  // The enumeration itself, against the fields the interface promises (not from the code).
  const Names request = RequestFields();
  for (const char* name : {"model", "start", "goal", "horizon", "dt", "bounds.u_min", "bounds.x_max",
                           "weights.Qf", "weights.Wu", "obstacles", "obstacles[i].center",
                           "obstacles[i].radius", "warm_start.states", "warm_start.controls",
                           "noise_eps", "starts", "solver", "initial_guess"})
    EXPECT_TRUE(request.count(name)) << name;
  const Names plan = PlanKeys();
  for (const char* name : {"status", "message", "states", "controls", "gains", "cost", "solver",
                           "covariance", "noise_sigma", "predicted_cost", "plan_id", "revision",
                           "replan_reason", "trigger_error", "details.raw_code"})
    EXPECT_TRUE(plan.count(name)) << name;
}

TEST(DocsCoverage, EveryRequestFieldHasARowInRequestMd) {
  const Names rows = RowNames(ReadDoc("request.md"));
  ASSERT_FALSE(rows.empty()) << "docs/request.md has no table rows";
  const std::string missing = Missing(RequestFields(), rows);
  EXPECT_EQ(missing, "") << "docs/request.md has no table row for " << missing
                         << "; add a row whose first cell is the name in backticks";
}

TEST(DocsCoverage, EveryNamedRequestValueHasARowInRequestMd) {
  Names values;
  for (const char* v : kSolverNames) values.insert(v);
  for (const char* v : kInitialGuessNames) values.insert(v);
  for (const char* v : kReplanMetricNames) values.insert(v);
  for (const char* v : kIntegratorNames) values.insert(v);
  const std::string missing = Missing(values, RowNames(ReadDoc("request.md")));
  EXPECT_EQ(missing, "") << "docs/request.md has no table row for the value " << missing;
}

TEST(DocsCoverage, EveryPlanKeyHasARowInPlanMd) {
  const Names rows = RowNames(ReadDoc("plan.md"));
  ASSERT_FALSE(rows.empty()) << "docs/plan.md has no table rows";
  const std::string missing = Missing(PlanKeys(), rows);
  EXPECT_EQ(missing, "") << "docs/plan.md has no table row for " << missing
                         << "; add a row whose first cell is the name in backticks";
}

TEST(DocsCoverage, EveryStatusHasARowInPlanMd) {
  Names statuses;
  // kInternalError is the last enumerator; each value must survive the round trip.
  for (int i = 0; i <= static_cast<int>(Status::kInternalError); ++i) {
    const auto name = std::string(ToString(static_cast<Status>(i)));
    ASSERT_TRUE(StatusFromString(name) == static_cast<Status>(i)) << name;
    statuses.insert(name);
  }
  const std::string missing = Missing(statuses, RowNames(ReadDoc("plan.md")));
  EXPECT_EQ(missing, "") << "docs/plan.md has no table row for the status " << missing;
}

// The ```json blocks of a page.
std::vector<std::string> JsonBlocks(const std::string& markdown) {
  std::vector<std::string> blocks;
  std::istringstream in(markdown);
  std::string block;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (!inside && Trim(line) == "```json") {
      inside = true;
      block.clear();
    } else if (inside && Trim(line) == "```") {
      inside = false;
      blocks.push_back(block);
    } else if (inside) {
      block += line + "\n";
    }
  }
  return blocks;
}

TEST(DocsCoverage, TheExamplesAreReadAsTheyAreWritten) {
  const auto requests = JsonBlocks(ReadDoc("request.md"));
  EXPECT_GE(requests.size(), 2u) << "docs/request.md: the minimal and the full example";
  for (const auto& json : requests) EXPECT_NO_THROW(ParseRequest(json)) << json;
  const auto plans = JsonBlocks(ReadDoc("plan.md"));
  ASSERT_EQ(plans.size(), 2u) << "docs/plan.md: the example's request and plan";
  EXPECT_NO_THROW(ParseRequest(plans[0])) << plans[0];
  EXPECT_NO_THROW(ParsePlan(plans[1])) << plans[1];
}

TEST(DocsCoverage, RowNamesReadsOnlyTheFirstCellInBackticks) {
  const Names rows = RowNames("| `a` | x |\n  | `b.c` | `d` |\n| e | `f` |\n`g` | h |\n| --- | --- |\n");
  EXPECT_EQ(rows, (Names{"a", "b.c"}));
}

}  // namespace
}  // namespace tlqr
