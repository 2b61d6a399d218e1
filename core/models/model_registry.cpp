#include <stdexcept>

#include "tlqr/models/model.hpp"

namespace tlqr {

#define TLQR_MODEL(name, Type)         \
  const ModelInfo& Type##ModelInfo(); \
  std::unique_ptr<Model> Make##Type##Model(const std::map<std::string, double>& params, \
                                           Integrator integrator);
#include "tlqr/models/model_list.inc"
#undef TLQR_MODEL

namespace {

struct Entry {
  const char* name;
  const ModelInfo& (*info)();
  ModelFactory make;
};

const Entry kEntries[] = {
#define TLQR_MODEL(name, Type) {#name, &Type##ModelInfo, &Make##Type##Model},
#include "tlqr/models/model_list.inc"
#undef TLQR_MODEL
};

const Entry* Find(std::string_view name) {
  for (const Entry& e : kEntries) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

}  // namespace

const ModelInfo* FindModelInfo(std::string_view name) {
  const Entry* e = Find(name);
  return e ? &e->info() : nullptr;
}

std::string ModelNames() {
  std::string names;
  for (const Entry& e : kEntries) {
    if (!names.empty()) names += ", ";
    names += e.name;
  }
  return names;
}

const char* IntegratorName(Integrator integrator) {
  return integrator == Integrator::kRk4 ? "rk4" : "euler";
}

std::unique_ptr<Model> MakeModel(std::string_view name,
                                 const std::map<std::string, double>& params,
                                 Integrator integrator) {
  const Entry* e = Find(name);
  if (!e) {
    throw std::invalid_argument("model: unknown model '" + std::string(name) +
                                "'; use one of " + ModelNames());
  }
  for (const auto& [key, value] : params) {
    if (!e->info().param_defaults.count(key)) {
      std::string known;
      for (const auto& [k, unused] : e->info().param_defaults) known += (known.empty() ? "" : ", ") + k;
      throw std::invalid_argument("model_params." + key + ": model '" + e->name +
                                  "' has no such parameter; it accepts: " +
                                  (known.empty() ? "none" : known));
    }
  }
  return e->make(params, integrator);
}

}  // namespace tlqr

namespace tlqr {

using CMap = Eigen::Map<const Eigen::VectorXd>;

void Model::StepRaw(double dt, const double* x, const double* u, double* next) const {
  Eigen::Map<Eigen::VectorXd> n(next, nx());
  Step(dt, CMap(x, nx()), CMap(u, nu()), n);
}

void Model::JacobiansRaw(double dt, const double* x, const double* u, double* A,
                         double* B) const {
  Eigen::Map<Eigen::MatrixXd> a(A, nx(), nx()), b(B, nx(), nu());
  Jacobians(dt, CMap(x, nx()), CMap(u, nu()), a, b);
}

void Model::WeightedHessianRaw(double dt, const double* x, const double* u,
                               const double* lambda, double* H) const {
  const int n = nx() + nu();
  Eigen::Map<Eigen::MatrixXd> h(H, n, n);
  WeightedHessian(dt, CMap(x, nx()), CMap(u, nu()), CMap(lambda, nx()), h);
}

void Model::DerivativesRaw(double dt, const double* x, const double* u, const double* lambda,
                           double* A, double* B, double* H) const {
  JacobiansRaw(dt, x, u, A, B);
  WeightedHessianRaw(dt, x, u, lambda, H);
}

}  // namespace tlqr
