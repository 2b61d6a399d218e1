// Models defined in the request (docs/models.md "Models defined in the request"): the paper
// car written as expressions plans exactly like the built-in car; exact derivatives against
// central differences; the compiled model is cached; every malformed definition is refused
// with a message naming the expression and the position.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/expr/expression_model.hpp"
#include "tlqr/io/json_io.hpp"
#include "tlqr/planner/planner.hpp"

namespace tlqr {
namespace {

// The paper car (docs/models.md, car) as a continuous model: x' = f(x, u).
ModelDefinition CarDefinition() {
  ModelDefinition d;
  d.states = {"px", "py", "theta"};
  d.controls = {"v", "phi"};
  d.parameters = {{"L", 0.5}};
  d.dynamics = {"v*cos(theta)", "v*sin(theta)", "v*tan(phi)/L"};
  d.time = "continuous";
  d.dt = 0.7;
  d.u_min = {-0.6, -1.5};
  d.u_max = {0.6, 1.5};
  d.angles = {"theta"};
  return d;
}

Request DefinedPaperRequest() {
  Request r = testing::PaperRequest();
  r.model.clear();
  r.model_definition = CarDefinition();
  return r;
}

void ExpectSamePlan(const Plan& a, const Plan& b) {
  ASSERT_EQ(a.status, Status::kOk) << a.message;
  ASSERT_EQ(b.status, Status::kOk) << b.message;
  EXPECT_EQ(a.details.iterations, b.details.iterations);
  EXPECT_NEAR(a.cost, b.cost, 1e-9);
  ASSERT_EQ(a.nominal.states.cols(), b.nominal.states.cols());
  EXPECT_LE((a.nominal.states - b.nominal.states).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE((a.nominal.controls - b.nominal.controls).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(a.gains.size(), b.gains.size());
  for (std::size_t t = 0; t < a.gains.size(); ++t)
    EXPECT_LE((a.gains[t] - b.gains[t]).cwiseAbs().maxCoeff(), 1e-9) << "gain " << t;
}

class DefinedCarPlan : public ::testing::TestWithParam<std::tuple<const char*, const char*>> {};

TEST_P(DefinedCarPlan, EqualsTheBuiltInCarOnThePaperScenario) {
  const auto [solver, integrator] = GetParam();
  Request builtin = testing::PaperRequest();
  builtin.solver = solver;
  builtin.initial_guess = "zero";
  builtin.starts = 1;
  builtin.integrator = integrator;
  Request defined = DefinedPaperRequest();
  defined.solver = solver;
  defined.initial_guess = "zero";
  defined.starts = 1;
  defined.integrator = integrator;
  Planner planner;
  const Plan a = planner.Solve(builtin);
  const Plan b = planner.Solve(defined);
  ExpectSamePlan(a, b);
  EXPECT_EQ(b.model, "model_definition");
}

INSTANTIATE_TEST_SUITE_P(BothBackendsBothIntegrators, DefinedCarPlan,
                         ::testing::Combine(::testing::Values("riccati", "ipopt"),
                                            ::testing::Values("euler", "rk4")));

TEST(DefinedModel, ADiscreteDefinitionOfTheEulerCarEqualsTheBuiltInCar) {
  ModelDefinition d = CarDefinition();
  d.time = "discrete";
  d.dynamics = {"px + dt*v*cos(theta)", "py + dt*v*sin(theta)", "theta + dt*v*tan(phi)/L"};
  Request defined = DefinedPaperRequest();
  defined.model_definition = d;
  Request builtin = testing::PaperRequest();
  for (Request* r : {&defined, &builtin}) {
    r->solver = "riccati";
    r->initial_guess = "zero";
    r->starts = 1;
  }
  Planner planner;
  ExpectSamePlan(planner.Solve(builtin), planner.Solve(defined));
}

// Step, A, B and the weighted second derivatives of `m` against central differences of
// the step (and of the Jacobians), at random points.
void ExpectDerivativesMatchDifferences(const Model& m, double dt, std::uint32_t seed,
                                       double scale = 1.0) {
  const int nx = m.nx(), nu = m.nu(), n = nx + nu;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-scale, scale);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd z(n), lambda(nx);
    for (int i = 0; i < n; ++i) z(i) = uni(rng);
    for (int i = 0; i < nx; ++i) lambda(i) = uni(rng);
    Eigen::MatrixXd A(nx, nx), B(nx, nu), H(n, n), A2(nx, nx), B2(nx, nu);
    m.DerivativesRaw(dt, z.data(), z.data() + nx, lambda.data(), A.data(), B.data(), H.data());
    m.JacobiansRaw(dt, z.data(), z.data() + nx, A2.data(), B2.data());
    EXPECT_LE((A - A2).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((B - B2).cwiseAbs().maxCoeff(), 1e-12);
    Eigen::MatrixXd J(nx, n);
    J << A, B;
    const double h = 1e-6;
    Eigen::MatrixXd Hfd(n, n);
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd zp = z, zm = z;
      zp(j) += h;
      zm(j) -= h;
      Eigen::VectorXd fp(nx), fm(nx);
      m.StepRaw(dt, zp.data(), zp.data() + nx, fp.data());
      m.StepRaw(dt, zm.data(), zm.data() + nx, fm.data());
      const Eigen::VectorXd col = (fp - fm) / (2 * h);
      EXPECT_LE((col - J.col(j)).cwiseAbs().maxCoeff(), 1e-6 * (1 + J.col(j).cwiseAbs().maxCoeff()))
          << "trial " << trial << " column " << j;
      Eigen::MatrixXd Ap(nx, nx), Bp(nx, nu), Am(nx, nx), Bm(nx, nu);
      m.JacobiansRaw(dt, zp.data(), zp.data() + nx, Ap.data(), Bp.data());
      m.JacobiansRaw(dt, zm.data(), zm.data() + nx, Am.data(), Bm.data());
      Eigen::MatrixXd Jp(nx, n), Jm(nx, n);
      Jp << Ap, Bp;
      Jm << Am, Bm;
      Hfd.col(j) = ((Jp - Jm) / (2 * h)).transpose() * lambda;
    }
    EXPECT_LE((H - Hfd).cwiseAbs().maxCoeff(), 1e-5 * (1 + H.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\nH\n" << H << "\nfd\n" << Hfd;
    EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(DefinedModel, CarDerivativesMatchCentralDifferencesWithBothIntegrators) {
  ExpectDerivativesMatchDifferences(*MakeExpressionModel(CarDefinition(), Integrator::kEuler), 0.7, 1);
  ExpectDerivativesMatchDifferences(*MakeExpressionModel(CarDefinition(), Integrator::kRk4), 0.7, 2);
}

// Every operator and function of the grammar, in a discrete and a continuous model.
ModelDefinition EveryFunction(const std::string& time) {
  ModelDefinition d;
  d.states = {"a", "b", "c"};
  d.controls = {"u1", "u2"};
  d.parameters = {{"k", 1.3}, {"m", 0.4}};
  d.dynamics = {"a + dt*(k*u1^2 - sin(b)*cos(c) + tan(0.3*u2))",
                "exp(0.2*b) * log(2 + a^2) + sqrt(3 + c^2) - atan2(u1 + 0.1, 2 + b^2)",
                "min(a, b)^2 / (1 + m*abs(c)) + max(u1*c, u2) - a/(2+u2^2)^-1"};
  d.time = time;
  d.dt = 0.3;
  d.u_min = {-1, -1};
  d.u_max = {1, 1};
  return d;
}

TEST(DefinedModel, EveryFunctionHasDerivativesMatchingCentralDifferences) {
  ExpectDerivativesMatchDifferences(*MakeExpressionModel(EveryFunction("discrete"), Integrator::kEuler), 0.3, 3);
  ExpectDerivativesMatchDifferences(*MakeExpressionModel(EveryFunction("continuous"), Integrator::kEuler), 0.3, 4);
  ExpectDerivativesMatchDifferences(*MakeExpressionModel(EveryFunction("continuous"), Integrator::kRk4), 0.3, 5);
}

TEST(DefinedModel, TheStepEvaluatesTheExpressionsAsWritten) {
  const auto m = MakeExpressionModel(EveryFunction("discrete"), Integrator::kEuler);
  const double x[3] = {0.3, -0.7, 1.1}, u[2] = {0.25, -0.5}, dt = 0.3, k = 1.3, mm = 0.4;
  double next[3];
  m->StepRaw(dt, x, u, next);
  const double a = x[0], b = x[1], c = x[2], u1 = u[0], u2 = u[1];
  EXPECT_NEAR(next[0], a + dt * (k * u1 * u1 - std::sin(b) * std::cos(c) + std::tan(0.3 * u2)), 1e-14);
  EXPECT_NEAR(next[1], std::exp(0.2 * b) * std::log(2 + a * a) + std::sqrt(3 + c * c) -
                           std::atan2(u1 + 0.1, 2 + b * b), 1e-14);
  EXPECT_NEAR(next[2], std::pow(std::min(a, b), 2) / (1 + mm * std::abs(c)) + std::max(u1 * c, u2) -
                           a * (2 + u2 * u2), 1e-14);
}

TEST(DefinedModel, RepeatedDefinitionsComeFromTheCache) {
  ModelDefinition d = CarDefinition();
  d.parameters["L"] = 0.4321;  // a definition no other test compiles
  const long before = ExpressionModelCompilations();
  const auto first = MakeExpressionModel(d, Integrator::kEuler);
  EXPECT_EQ(ExpressionModelCompilations(), before + 1);
  const auto again = MakeExpressionModel(d, Integrator::kEuler);
  EXPECT_EQ(ExpressionModelCompilations(), before + 1);
  EXPECT_EQ(first.get(), again.get());
  d.parameters["L"] = 0.4322;  // another value: another model
  EXPECT_NE(MakeExpressionModel(d, Integrator::kEuler).get(), first.get());
  EXPECT_EQ(ExpressionModelCompilations(), before + 2);
}

TEST(DefinedModel, TheJsonRequestCarriesTheDefinitionAndSolves) {
  const Request r = ParseRequest(R"json({
    "model_definition": {
      "states": ["px", "py", "theta"], "controls": ["v", "phi"],
      "parameters": {"L": 0.5}, "time": "continuous", "dt": 0.7,
      "dynamics": ["v*cos(theta)", "v*sin(theta)", "v*tan(phi)/L"],
      "u_min": [-0.6, -1.5], "u_max": [0.6, 1.5], "angles": ["theta"]},
    "start": [-1.5, 0.5, 0], "goal": [-0.5, 1, 0], "horizon": 20,
    "solver": "riccati", "initial_guess": "zero", "starts": 1})json");
  ASSERT_TRUE(r.model_definition);
  EXPECT_EQ(r.model_definition->dynamics[2], "v*tan(phi)/L");
  const Request back = ParseRequest(RequestToJson(r));
  ASSERT_TRUE(back.model_definition);
  EXPECT_EQ(back.model_definition->angles, r.model_definition->angles);
  Request builtin = testing::PaperRequest();
  builtin.solver = "riccati";
  builtin.initial_guess = "zero";
  builtin.starts = 1;
  Planner planner;
  ExpectSamePlan(planner.Solve(builtin), planner.Solve(r));
}

// ---- Malformed definitions: each rule, its message. ----
std::string ErrorOf(const Request& r) {
  const StatusMessage s = ValidateRequest(r);
  EXPECT_EQ(s.status, Status::kInvalidRequest) << s.message;
  return s.message;
}

std::string ErrorOfDynamics(int i, const std::string& text) {
  Request r = DefinedPaperRequest();
  r.model_definition->dynamics[i] = text;
  return ErrorOf(r);
}

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

TEST(DefinedModelErrors, UnknownSymbolNamesTheExpressionAndThePosition) {
  const std::string e = ErrorOfDynamics(2, "v*tan(phi)/wheelbase");
  EXPECT_HAS(e, "model_definition.dynamics[2] (theta) 'v*tan(phi)/wheelbase'");
  EXPECT_HAS(e, "unknown symbol 'wheelbase' at position 12");
}

TEST(DefinedModelErrors, UnknownFunction) {
  EXPECT_HAS(ErrorOfDynamics(0, "v*cosh(theta)"), "unknown function 'cosh' at position 3");
  EXPECT_HAS(ErrorOfDynamics(0, "v*zeta(theta)"), "unknown function 'zeta' at position 3");
}

TEST(DefinedModelErrors, WrongArity) {
  EXPECT_HAS(ErrorOfDynamics(1, "v*atan2(theta)"), "'atan2' takes 2 arguments, got 1 at position 3");
  EXPECT_HAS(ErrorOfDynamics(1, "v*sin(theta, v)"), "'sin' takes 1 argument, got 2 at position 3");
  EXPECT_HAS(ErrorOfDynamics(1, "v*sin()"), "'sin' takes 1 argument, got 0 at position 3");
  EXPECT_HAS(ErrorOfDynamics(1, "v*sin"), "function 'sin' without arguments at position 3");
}

TEST(DefinedModelErrors, Syntax) {
  EXPECT_HAS(ErrorOfDynamics(0, "v*cos(theta"), "'(' of 'cos' is not closed at position 6");
  EXPECT_HAS(ErrorOfDynamics(0, "v*cos(theta))"), "unmatched ')' at position 13");
  EXPECT_HAS(ErrorOfDynamics(0, "v*"), "the expression ends early at position 3");
  EXPECT_HAS(ErrorOfDynamics(0, "v cos(theta)"), "unexpected 'c' at position 3");
  EXPECT_HAS(ErrorOfDynamics(0, "2v"), "a name right after a number at position 2");
  EXPECT_HAS(ErrorOfDynamics(0, "v;rm"), "unexpected ';' at position 2");
  EXPECT_HAS(ErrorOfDynamics(0, ""), "the expression is empty at position 1");
  EXPECT_HAS(ErrorOfDynamics(0, "L(v)"), "'L' is not a function at position 1");
  EXPECT_HAS(ErrorOfDynamics(0, "1e+"), "incomplete exponent at position 1");
  EXPECT_HAS(ErrorOfDynamics(0, "v^2^3"), "a second '^' in a row at position 4");
  EXPECT_HAS(ErrorOfDynamics(0, "v*1e-30000000000000"),
             "a number with an exponent of more than 3 digits at position 3; write a number "
             "between 1e-300 and 1e300 in magnitude, or 0");
  EXPECT_HAS(ErrorOfDynamics(0, "v*00001e-0400"), "a number with an exponent of more than 3 digits");
  EXPECT_HAS(ErrorOfDynamics(0, "v*1e-320"), "a number too small at position 3; write 0 or a number of at least 1e-300");
  EXPECT_HAS(ErrorOfDynamics(0, "v*1e301"), "a number too large at position 3");
}

TEST(DefinedModelErrors, NotFiniteAtTheStart) {
  Request r = DefinedPaperRequest();
  r.model_definition->dynamics[1] = "v*sin(theta) + log(theta)";  // theta = 0 at the start
  const std::string e = ErrorOf(r);
  EXPECT_HAS(e, "model_definition.dynamics[1] (py) 'v*sin(theta) + log(theta)'");
  EXPECT_HAS(e, "is not finite at the start");
}

TEST(DefinedModelErrors, ValuesAnExpressionCannotHave) {
  EXPECT_HAS(ErrorOfDynamics(0, "v/(theta - theta)"),
             "model_definition.dynamics[0] (px) 'v/(theta - theta)': a division by zero at "
             "position 2; write a denominator that is not 0");
  EXPECT_HAS(ErrorOfDynamics(1, "v*0^(-1)"), "0 raised to a power that is not a positive number at position 4");
  EXPECT_HAS(ErrorOfDynamics(1, "v*log(0)"), "log(0) at position 3");
  EXPECT_HAS(ErrorOfDynamics(2, "(9^9)^(9^9)"), "a power whose value has more than 1000 digits at position 6");
  // Zero only in an rk4 stage: px + dt/2 * (-2 px / dt) is 0 in the second stage.
  Request r = DefinedPaperRequest();
  r.integrator = "rk4";
  r.model_definition->dynamics[0] = "-2*px/dt";
  r.model_definition->dynamics[1] = "v/px";
  EXPECT_HAS(ErrorOf(r), "model_definition.dynamics[1] (py) 'v/px': a division by zero in an rk4 "
                         "stage at position 2; write a denominator that is not 0");
  r.integrator = "euler";
  EXPECT_EQ(ValidateRequest(r).status, Status::kOk) << ValidateRequest(r).message;
}

TEST(DefinedModelErrors, DimensionMismatches) {
  Request r = DefinedPaperRequest();
  r.model_definition->dynamics.pop_back();
  EXPECT_HAS(ErrorOf(r), "model_definition.dynamics: has 2 expressions for 3 states");
  r = DefinedPaperRequest();
  r.model_definition->u_min = {-1};
  EXPECT_HAS(ErrorOf(r), "model_definition.u_min: has 1 numbers; give 2 (one per control)");
  r = DefinedPaperRequest();
  r.model_definition->x_max = Numbers{1, 2};
  EXPECT_HAS(ErrorOf(r), "model_definition.x_max: has 2 numbers; give 3 (one per state)");
  r = DefinedPaperRequest();
  r.start = {0, 0};
  EXPECT_HAS(ErrorOf(r), "start");
}

TEST(DefinedModelErrors, Names) {
  Request r = DefinedPaperRequest();
  r.model_definition->controls = {"v", "px"};
  EXPECT_HAS(ErrorOf(r), "model_definition.controls[1]: 'px' is used twice");
  r = DefinedPaperRequest();
  r.model_definition->parameters = {{"dt", 1.0}};
  EXPECT_HAS(ErrorOf(r), "model_definition.parameters[0]: 'dt' is reserved");
  r = DefinedPaperRequest();
  r.model_definition->states[0] = "sin";
  EXPECT_HAS(ErrorOf(r), "model_definition.states[0]: 'sin' is reserved");
  r = DefinedPaperRequest();
  r.model_definition->states[0] = "p x";
  EXPECT_HAS(ErrorOf(r), "model_definition.states[0]: 'p x' is not a name");
  r = DefinedPaperRequest();
  r.model_definition->angles = {"phi"};
  EXPECT_HAS(ErrorOf(r), "model_definition.angles[0]: 'phi' is not a state");
}

TEST(DefinedModelErrors, TimeIntegratorAndExclusiveFields) {
  Request r = DefinedPaperRequest();
  r.model_definition->time = "";
  EXPECT_HAS(ErrorOf(r), "model_definition.time: must be \"discrete\"");
  r = DefinedPaperRequest();
  r.model_definition->time = "discrete";
  r.integrator = "rk4";
  EXPECT_HAS(ErrorOf(r), "model_definition.time: a discrete model has its own step");
  r = DefinedPaperRequest();
  r.model = "car";
  EXPECT_HAS(ErrorOf(r), "model: give either model or model_definition");
  r = DefinedPaperRequest();
  r.model_params = {{"wheelbase", 1}};
  EXPECT_HAS(ErrorOf(r), "model_params: a defined model takes its values");
  r = DefinedPaperRequest();
  r.dt.reset();
  r.model_definition->dt.reset();
  EXPECT_HAS(ErrorOf(r), "dt: a defined model has no default period");
}

TEST(DefinedModelErrors, TooLarge) {
  Request r = DefinedPaperRequest();
  r.model_definition->dynamics[0] = "v" + std::string(kMaxExpressionLength, ' ');
  EXPECT_HAS(ErrorOf(r), "model_definition.dynamics[0]: has 2001 characters; give at most 2000");
  std::string many = "v";
  for (int i = 0; i < kMaxExpressionNodes; ++i) many += "+v";
  EXPECT_HAS(ErrorOfDynamics(0, many), "more than 400 numbers, names and operators at position");
  std::string deep = std::string(100, '(') + "v" + std::string(100, ')');
  EXPECT_HAS(ErrorOfDynamics(0, deep), "nested deeper than 64 levels at position 66");
  // The rk4 stages nest each expression four deep: seven factors that each use two states
  // make a step of far more than 25 000 terms, three factors about 2 600 (docs/models.md
  // "Limits"; the every-function model's is about 22 000).
  auto factors = [](int n) {
    std::string e = "sin(px)";
    for (int i = 1; i < n; ++i) e += "*sin(px + " + std::to_string(i) + "*py)";
    return e;
  };
  r = DefinedPaperRequest();
  r.integrator = "rk4";
  r.model_definition->dynamics = {factors(7), factors(7), factors(7)};
  EXPECT_HAS(ErrorOf(r), "model_definition.dynamics: the rk4 step of these expressions has more than 25000 terms");
  r.integrator = "euler";
  EXPECT_EQ(ValidateRequest(r).status, Status::kOk) << ValidateRequest(r).message;
  r.integrator = "rk4";
  r.model_definition->dynamics = {factors(3), factors(3), factors(3)};
  EXPECT_EQ(ValidateRequest(r).status, Status::kOk) << ValidateRequest(r).message;
  r = DefinedPaperRequest();
  r.model_definition->states.clear();
  for (int i = 0; i <= kMaxDefinedStates; ++i) r.model_definition->states.push_back("s" + std::to_string(i));
  EXPECT_HAS(ErrorOf(r), "model_definition.states: has 17 names; give at most 16");
  r = DefinedPaperRequest();
  for (int i = 0; i <= kMaxDefinedParameters; ++i) r.model_definition->parameters["p" + std::to_string(i)] = 1;
  EXPECT_HAS(ErrorOf(r), "model_definition.parameters: has 34 names; give at most 32");
}

}  // namespace
}  // namespace tlqr
