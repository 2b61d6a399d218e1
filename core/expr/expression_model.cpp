// Models defined in the request, docs/models.md "Models defined in the request".
#include "tlqr/expr/expression_model.hpp"

#include <ginac/ginac.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "tlqr/expr/expression_build.hpp"
#include "tlqr/expr/expression_check.hpp"
#include "tlqr/types/limits.hpp"

namespace tlqr {
namespace {

std::atomic<long> g_compilations{0};

// A malformed definition; anything else GiNaC throws is turned into one (Compile).
struct DefinitionError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

[[noreturn]] void Fail(const std::string& field, const std::string& what) {
  throw DefinitionError("model_definition." + field + ": " + what);
}

// The first line of a GiNaC message, short.
std::string Reason(const std::exception& e) {
  std::string s = e.what();
  s = s.substr(0, s.find('\n'));
  if (s.rfind("GiNaC: ", 0) == 0) s = s.substr(7);
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

// ---- The evaluation tape: one operation per distinct subexpression, in order. ----
enum class Op : unsigned char {
  kConst, kInput, kAdd, kSub, kMul, kDiv, kNeg, kSquare, kPowInt, kPow, kSin, kCos, kTan,
  kExp, kLog, kSqrt, kAtan2, kAbs, kStep
};
struct Instr {
  Op op;
  int a = 0, b = 0;
  double c = 0;
};

struct Tape {
  std::vector<Instr> code;
  std::vector<int> outputs;  // register of each output

  void Eval(const double* in, double* out) const {
    thread_local std::vector<double> regs;
    if (regs.size() < code.size()) regs.resize(code.size());
    double* r = regs.data();
    const std::size_t n = code.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Instr& k = code[i];
      switch (k.op) {
        case Op::kConst: r[i] = k.c; break;
        case Op::kInput: r[i] = in[k.a]; break;
        case Op::kAdd: r[i] = r[k.a] + r[k.b]; break;
        case Op::kSub: r[i] = r[k.a] - r[k.b]; break;
        case Op::kMul: r[i] = r[k.a] * r[k.b]; break;
        case Op::kDiv: r[i] = r[k.a] / r[k.b]; break;
        case Op::kNeg: r[i] = -r[k.a]; break;
        case Op::kSquare: r[i] = r[k.a] * r[k.a]; break;
        case Op::kPowInt: {
          double base = r[k.a], acc = 1.0;
          for (int e = k.b; e > 0; e >>= 1, base *= base)
            if (e & 1) acc *= base;
          r[i] = acc;
          break;
        }
        case Op::kPow: r[i] = std::pow(r[k.a], k.c); break;
        case Op::kSin: r[i] = std::sin(r[k.a]); break;
        case Op::kCos: r[i] = std::cos(r[k.a]); break;
        case Op::kTan: r[i] = std::tan(r[k.a]); break;
        case Op::kExp: r[i] = std::exp(r[k.a]); break;
        case Op::kLog: r[i] = std::log(r[k.a]); break;
        case Op::kSqrt: r[i] = std::sqrt(r[k.a]); break;
        case Op::kAtan2: r[i] = std::atan2(r[k.a], r[k.b]); break;
        case Op::kAbs: r[i] = std::abs(r[k.a]); break;
        case Op::kStep: r[i] = r[k.a] > 0 ? 1.0 : (r[k.a] < 0 ? 0.0 : 0.5); break;
      }
    }
    for (std::size_t j = 0; j < outputs.size(); ++j) out[j] = r[outputs[j]];
  }
};

// Compiles GiNaC expressions into a Tape, sharing equal subexpressions.
class TapeBuilder {
 public:
  explicit TapeBuilder(const std::vector<GiNaC::ex>& inputs) {
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      tape_.code.push_back({Op::kInput, static_cast<int>(i)});
      memo_[inputs[i]] = static_cast<int>(i);
    }
  }
  void Output(const GiNaC::ex& e) { tape_.outputs.push_back(Emit(e)); }
  Tape Take() { return std::move(tape_); }
  std::size_t size() const { return tape_.code.size(); }

 private:
  int Push(Instr k) {
    if (tape_.code.size() >= static_cast<std::size_t>(kMaxCompiledNodes))
      Fail("dynamics", "the step and its derivatives need more than " +
                           std::to_string(kMaxCompiledNodes) +
                           " operations; write smaller expressions (docs/models.md \"Limits\")");
    tape_.code.push_back(k);
    return static_cast<int>(tape_.code.size() - 1);
  }
  int Const(double c) {
    auto it = consts_.find(c);
    if (it != consts_.end()) return it->second;
    return consts_[c] = Push({Op::kConst, 0, 0, c});
  }
  int Emit(const GiNaC::ex& e) {
    auto it = memo_.find(e);
    if (it != memo_.end()) return it->second;
    const int r = Build(e);
    memo_[e] = r;
    return r;
  }
  int Build(const GiNaC::ex& e) {
    using namespace GiNaC;
    if (is_a<numeric>(e)) {
      const numeric& n = ex_to<numeric>(e);
      if (!n.is_real()) Fail("dynamics", "an expression is not real");
      return Const(n.to_double());
    }
    if (is_a<add>(e)) {
      int acc = Emit(e.op(0));
      for (std::size_t i = 1; i < e.nops(); ++i) acc = Push({Op::kAdd, acc, Emit(e.op(i))});
      return acc;
    }
    if (is_a<mul>(e)) {
      // Factors with a negative exponent go to one denominator.
      int num = -1, den = -1;
      double coeff = 1.0;
      for (std::size_t i = 0; i < e.nops(); ++i) {
        const ex f = e.op(i);
        if (is_a<numeric>(f) && ex_to<numeric>(f).is_real()) {
          coeff *= ex_to<numeric>(f).to_double();
          continue;
        }
        if (is_a<power>(f) && is_a<numeric>(f.op(1)) && ex_to<numeric>(f.op(1)).is_negative()) {
          const int d = Emit(pow(f.op(0), -f.op(1)));
          den = den < 0 ? d : Push({Op::kMul, den, d});
          continue;
        }
        const int m = Emit(f);
        num = num < 0 ? m : Push({Op::kMul, num, m});
      }
      if (num < 0) num = Const(1.0);
      if (coeff == -1.0)
        num = Push({Op::kNeg, num});
      else if (coeff != 1.0)
        num = Push({Op::kMul, Const(coeff), num});
      return den < 0 ? num : Push({Op::kDiv, num, den});
    }
    if (is_a<power>(e)) {
      const ex base = e.op(0), expo = e.op(1);
      if (is_a<numeric>(expo) && ex_to<numeric>(expo).is_real()) {
        const numeric& n = ex_to<numeric>(expo);
        if (n.is_integer() && n.is_positive() && n < 1000) {
          const int k = n.to_int();
          if (k == 2) return Push({Op::kSquare, Emit(base)});
          return Push({Op::kPowInt, Emit(base), k});
        }
        if (n.is_integer() && n.is_negative() && n > -1000)
          return Push({Op::kDiv, Const(1.0), Emit(pow(base, -expo))});
        if (n == numeric(1, 2)) return Push({Op::kSqrt, Emit(base)});
        if (n == numeric(-1, 2)) return Push({Op::kDiv, Const(1.0), Push({Op::kSqrt, Emit(base)})});
        return Push({Op::kPow, Emit(base), 0, n.to_double()});
      }
      // x^y with y not a number: exp(y log x).
      return Push({Op::kExp, Push({Op::kMul, Emit(expo), Push({Op::kLog, Emit(base)})})});
    }
    if (is_a<function>(e)) {
      const std::string name = ex_to<function>(e).get_name();
      static const std::pair<const char*, Op> kUnary[] = {
          {"sin", Op::kSin}, {"cos", Op::kCos}, {"tan", Op::kTan}, {"exp", Op::kExp},
          {"log", Op::kLog}, {"abs", Op::kAbs}, {"step", Op::kStep}};
      for (const auto& [fname, op] : kUnary)
        if (name == fname) return Push({op, Emit(e.op(0))});
      if (name == "atan2") return Push({Op::kAtan2, Emit(e.op(0)), Emit(e.op(1))});
      // Derivatives of abs bring conjugate, real_part and imag_part; every value is real.
      if (name == "conjugate" || name == "real_part") return Emit(e.op(0));
      if (name == "imag_part") return Const(0.0);
      if (name == "csgn") {  // sign of a real number: 2 step(x) - 1
        return Push({Op::kSub, Push({Op::kMul, Const(2.0), Push({Op::kStep, Emit(e.op(0))})}),
                     Const(1.0)});
      }
      Fail("dynamics", "a derivative needs the function '" + name +
                           "', which the evaluation does not have; write the expression "
                           "differently");
    }
    Fail("dynamics", "an expression cannot be evaluated; write it with the operators and "
                     "functions of docs/models.md");
  }

  Tape tape_;
  struct Hash {
    std::size_t operator()(const GiNaC::ex& e) const { return e.gethash(); }
  };
  std::unordered_map<GiNaC::ex, int, Hash, GiNaC::ex_is_equal> memo_;
  std::unordered_map<double, int> consts_;
};


struct HessianTerm {
  int output;  // in the derivatives tape
  int i, j, k;  // d^2 step_i / dz_j dz_k, j <= k
};

class ExpressionModel final : public Model {
 public:
  ExpressionModel(ModelInfo info, Integrator integrator, std::vector<double> params, Tape step,
                  Tape jac, Tape deriv, std::vector<HessianTerm> hess)
      : info_(std::move(info)), integrator_(integrator), params_(std::move(params)),
        step_(std::move(step)), jac_(std::move(jac)), deriv_(std::move(deriv)),
        hess_(std::move(hess)) {}

  const ModelInfo& info() const override { return info_; }
  Integrator integrator() const override { return integrator_; }

  void StepRaw(double dt, const double* x, const double* u, double* next) const override {
    double in[kMaxInputs];
    Inputs(dt, x, u, in);
    step_.Eval(in, next);
  }
  void JacobiansRaw(double dt, const double* x, const double* u, double* A,
                    double* B) const override {
    double in[kMaxInputs];
    Inputs(dt, x, u, in);
    thread_local std::vector<double> out;
    out.resize(jac_.outputs.size());
    jac_.Eval(in, out.data());
    Split(out.data(), A, B);
  }
  void WeightedHessianRaw(double dt, const double* x, const double* u, const double* lambda,
                          double* H) const override {
    thread_local std::vector<double> a, b;
    a.resize(info_.nx * info_.nx);
    b.resize(info_.nx * info_.nu);
    DerivativesRaw(dt, x, u, lambda, a.data(), b.data(), H);
  }
  void DerivativesRaw(double dt, const double* x, const double* u, const double* lambda,
                      double* A, double* B, double* H) const override {
    double in[kMaxInputs];
    Inputs(dt, x, u, in);
    thread_local std::vector<double> out;
    out.resize(deriv_.outputs.size());
    deriv_.Eval(in, out.data());
    Split(out.data(), A, B);
    const int n = info_.nx + info_.nu;
    for (int i = 0; i < n * n; ++i) H[i] = 0.0;
    for (const HessianTerm& t : hess_) {
      const double w = lambda[t.i] * out[t.output];
      H[t.j + n * t.k] += w;
      if (t.j != t.k) H[t.k + n * t.j] += w;
    }
  }

  void Step(double dt, const VecRef& x, const VecRef& u,
            Eigen::Ref<Eigen::VectorXd> next) const override {
    const Eigen::VectorXd xc = x, uc = u;
    Eigen::VectorXd n(info_.nx);
    StepRaw(dt, xc.data(), uc.data(), n.data());
    next = n;
  }
  void Jacobians(double dt, const VecRef& x, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B) const override {
    const Eigen::VectorXd xc = x, uc = u;
    Eigen::MatrixXd a(info_.nx, info_.nx), b(info_.nx, info_.nu);
    JacobiansRaw(dt, xc.data(), uc.data(), a.data(), b.data());
    A = a;
    B = b;
  }
  void WeightedHessian(double dt, const VecRef& x, const VecRef& u, const VecRef& lambda,
                       Eigen::Ref<Eigen::MatrixXd> H) const override {
    const Eigen::VectorXd xc = x, uc = u, lc = lambda;
    const int n = info_.nx + info_.nu;
    Eigen::MatrixXd h(n, n);
    WeightedHessianRaw(dt, xc.data(), uc.data(), lc.data(), h.data());
    H = h;
  }

  static constexpr int kMaxInputs = kMaxDefinedStates + kMaxDefinedControls + kMaxDefinedParameters + 1;

 private:
  void Inputs(double dt, const double* x, const double* u, double* in) const {
    int k = 0;
    for (int i = 0; i < info_.nx; ++i) in[k++] = x[i];
    for (int i = 0; i < info_.nu; ++i) in[k++] = u[i];
    for (double p : params_) in[k++] = p;
    in[k] = dt;
  }
  // out = J column-major over z = (x, u): column j holds d step / dz_j.
  void Split(const double* out, double* A, double* B) const {
    const int nx = info_.nx, nu = info_.nu;
    for (int i = 0; i < nx * nx; ++i) A[i] = out[i];
    for (int i = 0; i < nx * nu; ++i) B[i] = out[nx * nx + i];
  }

  ModelInfo info_;
  Integrator integrator_;
  std::vector<double> params_;
  Tape step_, jac_, deriv_;
  std::vector<HessianTerm> hess_;
};

// `s` in single quotes for a message: at most 60 characters, control and non-ASCII bytes as '?'.
std::string Quoted(const std::string& text) {
  std::string s = text.size() > 60 ? text.substr(0, 57) + "..." : text;
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  return "'" + s + "'";
}

void CheckNames(const std::string& field, const std::vector<std::string>& names, int max,
                std::set<std::string>& all) {
  if (static_cast<int>(names.size()) > max)
    Fail(field, "has " + std::to_string(names.size()) + " names; give at most " +
                    std::to_string(max) + " (docs/models.md \"Limits\")");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    const std::string where = field + "[" + std::to_string(i) + "]";
    bool ok = !n.empty() && n.size() <= kMaxNameLength &&
              (std::isalpha(static_cast<unsigned char>(n[0])) || n[0] == '_');
    for (char c : n) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!ok)
      Fail(where, Quoted(n) + " is not a name; use letters, digits and '_' (a letter first), "
                  "at most " + std::to_string(kMaxNameLength) + " characters");
    if (n == "dt" || internal::FunctionArity(n))
      Fail(where, Quoted(n) + " is reserved (dt or a function); choose another name");
    if (!all.insert(n).second) Fail(where, Quoted(n) + " is used twice; give each name once");
  }
}

void CheckBound(const std::string& field, const Numbers& v, std::size_t n, const char* what) {
  if (v.size() != n)
    Fail(field, "has " + std::to_string(v.size()) + " numbers; give " + std::to_string(n) +
                    " (one per " + what + ")");
}

std::string Key(const ModelDefinition& d, Integrator integrator) {
  std::string k;
  auto add = [&k](const std::string& s) {
    k += std::to_string(s.size());
    k += ':';
    k += s;
  };
  auto num = [&k](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g;", v);
    k += buf;
  };
  auto nums = [&](const Numbers& v) {
    k += std::to_string(v.size()) + "[";
    for (double x : v) num(x);
  };
  for (const auto& s : d.states) add(s);
  k += '|';
  for (const auto& s : d.controls) add(s);
  k += '|';
  for (const auto& [n, v] : d.parameters) add(n), num(v);
  k += '|';
  for (const auto& s : d.dynamics) add(s);
  k += '|';
  add(d.time);
  num(d.dt.value_or(-1));
  nums(d.u_min);
  nums(d.u_max);
  nums(d.x_min.value_or(Numbers{}));
  k += d.x_min ? 'y' : 'n';
  nums(d.x_max.value_or(Numbers{}));
  k += d.x_max ? 'y' : 'n';
  for (const auto& s : d.angles) add(s);
  k += IntegratorName(integrator);
  return k;
}

std::shared_ptr<const Model> CompileChecked(const ModelDefinition& d, Integrator integrator);

// The size of e's tree as GiNaC walks it (a shared subexpression counted each time it
// appears), at most `cap`; in time linear in the distinct subexpressions. The memo holds
// each node it saw: some op() make a new object each time, whose address must not be
// reused by another while the walk goes on.
using SizeMemo = std::unordered_map<const GiNaC::basic*, std::pair<GiNaC::ex, std::size_t>>;
std::size_t TreeSize(const GiNaC::ex& e, std::size_t cap, SizeMemo& memo) {
  const GiNaC::basic* node = &GiNaC::ex_to<GiNaC::basic>(e);
  if (auto it = memo.find(node); it != memo.end()) return it->second.second;
  std::size_t n = 1;
  for (std::size_t i = 0; i < e.nops() && n < cap; ++i) n += TreeSize(e.op(i), cap, memo);
  n = std::min(n, cap);
  memo.emplace(node, std::make_pair(e, n));
  return n;
}

std::shared_ptr<const Model> Compile(const ModelDefinition& d, Integrator integrator) {
  try {
    return CompileChecked(d, integrator);
  } catch (const DefinitionError&) {
    throw;
  } catch (const std::exception& e) {  // from GiNaC while stepping or differentiating
    Fail("dynamics", "could not be differentiated (" + Reason(e) +
                         "); write expressions defined everywhere they are used");
  }
}

std::shared_ptr<const Model> CompileChecked(const ModelDefinition& d, Integrator integrator) {
  std::set<std::string> symbols;
  CheckNames("states", d.states, kMaxDefinedStates, symbols);
  CheckNames("controls", d.controls, kMaxDefinedControls, symbols);
  if (d.states.empty()) Fail("states", "is empty; name at least one state");
  if (d.controls.empty()) Fail("controls", "is empty; name at least one control");
  std::vector<std::string> pnames;
  for (const auto& [n, v] : d.parameters) pnames.push_back(n);
  CheckNames("parameters", pnames, kMaxDefinedParameters, symbols);
  for (const auto& [n, v] : d.parameters)
    if (!std::isfinite(v)) Fail("parameters." + n, "must be a finite number");
  symbols.insert("dt");
  const std::size_t nx = d.states.size(), nu = d.controls.size();
  if (d.dynamics.size() != nx)
    Fail("dynamics", "has " + std::to_string(d.dynamics.size()) + " expressions for " +
                         std::to_string(nx) + " states; give one per state, in the order of states");
  if (d.time != "discrete" && d.time != "continuous")
    Fail("time", "must be \"discrete\" (the dynamics give the next state) or \"continuous\" "
                 "(they give its rate), got " + Quoted(d.time));
  if (d.time == "discrete" && integrator != Integrator::kEuler)
    Fail("time", "a discrete model has its own step; leave integrator out or use "
                 "\"continuous\" time");
  if (d.dt && !(*d.dt > 0 && std::isfinite(*d.dt))) Fail("dt", "must be a positive number");
  CheckBound("u_min", d.u_min, nu, "control");
  CheckBound("u_max", d.u_max, nu, "control");
  if (d.x_min) CheckBound("x_min", *d.x_min, nx, "state");
  if (d.x_max) CheckBound("x_max", *d.x_max, nx, "state");
  for (std::size_t i = 0; i < nu; ++i)
    if (!(d.u_min[i] <= d.u_max[i]))
      Fail("u_min", "entry " + std::to_string(i) + " is above u_max; give u_min <= u_max");
  std::vector<int> angle_states;
  for (std::size_t a = 0; a < d.angles.size(); ++a) {
    int index = -1;
    for (std::size_t i = 0; i < nx; ++i)
      if (d.states[i] == d.angles[a]) index = static_cast<int>(i);
    if (index < 0)
      Fail("angles[" + std::to_string(a) + "]", Quoted(d.angles[a]) + " is not a state; name one of states");
    angle_states.push_back(index);
  }

  // Symbols: z = (x, u), then the parameters, then dt (the tape's inputs in that order).
  internal::Bindings names;
  std::vector<GiNaC::ex> inputs;
  auto sym = [&](const std::string& n) {
    GiNaC::realsymbol s(n);
    names[n] = s;
    inputs.push_back(s);
  };
  for (const auto& n : d.states) sym(n);
  for (const auto& n : d.controls) sym(n);
  for (const auto& n : pnames) sym(n);
  sym("dt");
  // Expression i with the states bound to `names`; `stage` says where, for an rk4 stage.
  auto build = [&](std::size_t i, const internal::Bindings& with, const std::string& stage) {
    try {
      return internal::BuildExpression(d.dynamics[i], with);
    } catch (const internal::UndefinedValue& e) {
      Fail("dynamics[" + std::to_string(i) + "] (" + d.states[i] + ") " + Quoted(d.dynamics[i]),
           e.what_part + stage + " at position " + std::to_string(e.position) + "; " + e.fix);
    } catch (const std::exception& e) {  // from GiNaC's own simplification
      Fail("dynamics[" + std::to_string(i) + "] (" + d.states[i] + ") " + Quoted(d.dynamics[i]),
           "is not defined" + stage + " (" + Reason(e) +
               "); write an expression defined everywhere it is used");
    }
  };

  std::vector<GiNaC::ex> f(nx);
  for (std::size_t i = 0; i < nx; ++i) {
    const std::string field = "dynamics[" + std::to_string(i) + "]";
    const std::string& text = d.dynamics[i];
    if (text.size() > kMaxExpressionLength)
      Fail(field, "has " + std::to_string(text.size()) + " characters; give at most " +
                      std::to_string(kMaxExpressionLength) + " (docs/models.md \"Limits\")");
    int nodes = 0;
    const std::string error = internal::CheckExpression(text, symbols, kMaxExpressionNodes, nodes);
    if (!error.empty()) Fail(field + " (" + d.states[i] + ") " + Quoted(text), error);
    f[i] = build(i, names, "");
  }

  // The step as expressions of (x, u, parameters, dt).
  const GiNaC::ex dt = inputs[nx + nu + pnames.size()];
  std::vector<GiNaC::ex> step(nx);
  if (d.time == "discrete") {
    step = f;
  } else if (integrator == Integrator::kEuler) {
    for (std::size_t i = 0; i < nx; ++i) step[i] = inputs[i] + dt * f[i];
  } else {
    // The rate at x + h k: the expressions built again with the states bound there.
    auto rate_at = [&](const std::vector<GiNaC::ex>& k, const GiNaC::ex& h) {
      internal::Bindings shifted = names;
      for (std::size_t i = 0; i < nx; ++i) shifted[d.states[i]] = inputs[i] + h * k[i];
      std::vector<GiNaC::ex> r(nx);
      for (std::size_t i = 0; i < nx; ++i) r[i] = build(i, shifted, " in an rk4 stage");
      return r;
    };
    const auto k1 = f;
    const auto k2 = rate_at(k1, dt / 2);
    const auto k3 = rate_at(k2, dt / 2);
    const auto k4 = rate_at(k3, dt);
    for (std::size_t i = 0; i < nx; ++i)
      step[i] = inputs[i] + dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }

  // The rk4 stages nest the expressions four deep: their size grows with the number of
  // times each state appears, and differentiating costs about 0.1 ms per term of the step.
  if (integrator == Integrator::kRk4 && d.time == "continuous") {
    SizeMemo memo;
    std::size_t terms = 0;
    for (const auto& e : step) terms += TreeSize(e, kMaxRk4StepTerms + 1, memo);
    if (terms > static_cast<std::size_t>(kMaxRk4StepTerms))
      Fail("dynamics", "the rk4 step of these expressions has more than " +
                           std::to_string(kMaxRk4StepTerms) +
                           " terms; write shorter expressions, or use \"integrator\": \"euler\" "
                           "(docs/models.md \"Limits\")");
  }

  const std::size_t nz = nx + nu;
  std::vector<GiNaC::ex> jac(nx * nz);  // column-major: (i, j) at i + nx * j
  for (std::size_t j = 0; j < nz; ++j)
    for (std::size_t i = 0; i < nx; ++i)
      jac[i + nx * j] = step[i].diff(GiNaC::ex_to<GiNaC::symbol>(inputs[j]));

  TapeBuilder step_tape(inputs), jac_tape(inputs), deriv_tape(inputs);
  for (const auto& s : step) step_tape.Output(s);
  for (const auto& e : jac) jac_tape.Output(e), deriv_tape.Output(e);
  std::vector<HessianTerm> hess;
  for (std::size_t i = 0; i < nx; ++i)
    for (std::size_t j = 0; j < nz; ++j)
      for (std::size_t k = j; k < nz; ++k) {
        const GiNaC::ex h = jac[i + nx * j].diff(GiNaC::ex_to<GiNaC::symbol>(inputs[k]));
        if (h.is_zero()) continue;
        hess.push_back({static_cast<int>(nx * nz + hess.size()), static_cast<int>(i),
                        static_cast<int>(j), static_cast<int>(k)});
        deriv_tape.Output(h);
      }

  ModelInfo info;
  info.name = "model_definition";
  info.nx = static_cast<int>(nx);
  info.nu = static_cast<int>(nu);
  info.default_dt = d.dt.value_or(0.0);
  info.u_min = Eigen::Map<const Eigen::VectorXd>(d.u_min.data(), nu);
  info.u_max = Eigen::Map<const Eigen::VectorXd>(d.u_max.data(), nu);
  if (d.x_min || d.x_max) {
    info.x_min = d.x_min ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(d.x_min->data(), nx))
                         : Eigen::VectorXd::Constant(nx, -INFINITY);
    info.x_max = d.x_max ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(d.x_max->data(), nx))
                         : Eigen::VectorXd::Constant(nx, INFINITY);
  }
  info.state_names = d.states;
  info.control_names = d.controls;
  info.planar_position = nx >= 2 && d.states[0] == "px" && d.states[1] == "py";
  info.angle_states = angle_states;
  std::vector<double> params;
  for (const auto& [n, v] : d.parameters) params.push_back(v);
  ++g_compilations;
  return std::make_shared<ExpressionModel>(std::move(info), integrator, std::move(params),
                                           step_tape.Take(), jac_tape.Take(), deriv_tape.Take(),
                                           std::move(hess));
}

struct Cache {
  static constexpr std::size_t kCapacity = 64;  // definitions kept; the oldest leaves first
  std::mutex mutex;
  std::unordered_map<std::string, std::shared_ptr<const Model>> models;
  std::deque<std::string> order;
};

Cache& TheCache() {
  static Cache cache;
  return cache;
}

}  // namespace

std::shared_ptr<const Model> MakeExpressionModel(const ModelDefinition& definition,
                                                 Integrator integrator) {
  const std::string key = Key(definition, integrator);
  Cache& cache = TheCache();
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    auto it = cache.models.find(key);
    if (it != cache.models.end()) return it->second;
  }
  // GiNaC's symbol table and expression cache are not thread safe: one compile at a time.
  static std::mutex compile_mutex;
  std::lock_guard<std::mutex> compile_lock(compile_mutex);
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    auto it = cache.models.find(key);
    if (it != cache.models.end()) return it->second;
  }
  std::shared_ptr<const Model> model = Compile(definition, integrator);
  std::lock_guard<std::mutex> lock(cache.mutex);
  if (cache.order.size() >= Cache::kCapacity) {
    cache.models.erase(cache.order.front());
    cache.order.pop_front();
  }
  cache.models.emplace(key, model);
  cache.order.push_back(key);
  return model;
}

std::string NonFiniteAt(const Model& model, const ModelDefinition& definition, double dt,
                        const double* x, const double* u) {
  const int nx = model.nx(), nu = model.nu(), n = nx + nu;
  std::vector<double> next(nx), A(nx * nx), B(nx * nu), H(n * n), lambda(nx, 1.0);
  model.StepRaw(dt, x, u, next.data());
  model.DerivativesRaw(dt, x, u, lambda.data(), A.data(), B.data(), H.data());
  auto bad = [](double v) { return !std::isfinite(v); };
  for (int i = 0; i < nx; ++i) {
    const char* what = nullptr;
    if (bad(next[i])) what = "its value";
    for (int j = 0; j < nx && !what; ++j)
      if (bad(A[i + nx * j])) what = "its derivative";
    for (int j = 0; j < nu && !what; ++j)
      if (bad(B[i + nx * j])) what = "its derivative";
    if (!what) continue;
    const std::string text = i < static_cast<int>(definition.dynamics.size()) ? definition.dynamics[i] : "";
    return "model_definition.dynamics[" + std::to_string(i) + "] (" + definition.states[i] +
           ") " + Quoted(text) + ": " + what +
           " is not finite at the start (start state, controls at 0 or the bound nearest "
           "to it); write an expression defined there";
  }
  for (int i = 0; i < n * n; ++i)
    if (bad(H[i]))
      return "model_definition.dynamics: a second derivative is not finite at the start "
             "(start state, controls at 0 or the bound nearest to it); write expressions "
             "defined there";
  return "";
}

long ExpressionModelCompilations() { return g_compilations.load(); }

}  // namespace tlqr
