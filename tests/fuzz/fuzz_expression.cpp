// libFuzzer target over the models defined in the request (docs/models.md "Models defined
// in the request"): the bytes are up to three expressions (split at newlines) of a model
// with the car's names; the first byte picks discrete / continuous Euler / continuous RK4.
// A definition must compile or be refused with std::invalid_argument naming the field
// ("model_definition.") and saying what to change ("; "); a compiled model must evaluate
// its step and derivatives without a crash. Anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "tlqr/expr/expression_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int mode = data[0] % 3;
  std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  tlqr::ModelDefinition d;
  d.states = {"px", "py", "theta"};
  d.controls = {"v", "phi"};
  d.parameters = {{"L", 0.5}};
  d.time = mode == 0 ? "discrete" : "continuous";
  d.dt = 0.7;
  d.u_min = {-0.6, -1.5};
  d.u_max = {0.6, 1.5};
  std::size_t from = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = text.find('\n', from);
    d.dynamics.push_back(text.substr(from, end == std::string::npos ? std::string::npos : end - from));
    from = end == std::string::npos ? text.size() : end + 1;
  }
  std::shared_ptr<const tlqr::Model> model;
  try {
    model = tlqr::MakeExpressionModel(d, mode == 2 ? tlqr::Integrator::kRk4 : tlqr::Integrator::kEuler);
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    if (m.rfind("model_definition.", 0) != 0 || m.find("; ") == std::string::npos) {
      std::fprintf(stderr, "fuzz_expression: a message without field or fix: %s\n", m.c_str());
      std::abort();
    }
    return 0;
  }
  const double x[3] = {0.1, -0.2, 0.3}, u[2] = {0.4, -0.5}, lambda[3] = {1, -1, 0.5};
  double next[3], A[9], B[6], H[25];
  model->StepRaw(0.7, x, u, next);
  model->DerivativesRaw(0.7, x, u, lambda, A, B, H);
  model->JacobiansRaw(0.7, x, u, A, B);
  (void)tlqr::NonFiniteAt(*model, d, 0.7, x, u);
  return 0;
}
