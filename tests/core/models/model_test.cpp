// The derivatives of every registered model, with both integrators, against central
// differences of Model::Step (an independent truth: only the step itself is trusted), and
// the integrators against closed forms (docs/models.md).
#include <gtest/gtest.h>

#include <sstream>
#include <unsupported/Eigen/MatrixFunctions>

#include "tlqr/models/ad_model.hpp"
#include "tlqr/models/model.hpp"
#include "rng.hpp"

namespace tlqr {
namespace {

constexpr double kDt = 0.7;

// Every registered model (ModelNames(), so registering a model adds it) with each integrator.
struct ModelCase {
  std::string name;
  Integrator integrator;
};

std::vector<ModelCase> AllModelCases() {
  std::vector<ModelCase> cases;
  std::stringstream names(ModelNames());
  for (std::string name; std::getline(names, name, ',');) {
    name.erase(0, name.find_first_not_of(' '));
    for (Integrator i : {Integrator::kEuler, Integrator::kRk4}) cases.push_back({name, i});
  }
  return cases;
}

class ModelDerivatives : public ::testing::TestWithParam<ModelCase> {
 protected:
  void SetUp() override {
    model_ = MakeModel(GetParam().name, {}, GetParam().integrator);
  }

  // A random point with controls inside 80% of the default bounds, states inside 80% of
  // their default bounds where they have some, else in [-2, 2].
  std::pair<Eigen::VectorXd, Eigen::VectorXd> RandomPoint() {
    const ModelInfo& info = model_->info();
    Eigen::VectorXd x(info.nx), u(info.nu);
    for (int i = 0; i < info.nx; ++i) {
      const bool bounded = info.x_min.size() && std::isfinite(info.x_min(i)) && std::isfinite(info.x_max(i));
      x(i) = bounded ? 0.5 * (info.x_min(i) + info.x_max(i)) +
                           0.4 * (info.x_max(i) - info.x_min(i)) * rng_.Uniform()
                     : 2.0 * rng_.Uniform();
    }
    for (int j = 0; j < info.nu; ++j) {
      const double mid = 0.5 * (info.u_min(j) + info.u_max(j));
      const double half = 0.5 * (info.u_max(j) - info.u_min(j));
      u(j) = mid + 0.8 * half * rng_.Uniform();
    }
    return {x, u};
  }

  Eigen::VectorXd F(const Eigen::VectorXd& z) const {
    const int nx = model_->nx(), nu = model_->nu();
    Eigen::VectorXd next(nx);
    model_->Step(kDt, z.head(nx), z.tail(nu), next);
    return next;
  }

  std::unique_ptr<Model> model_;
  testing::Rng rng_{42};
};

TEST_P(ModelDerivatives, JacobiansMatchCentralDifferences) {
  const int nx = model_->nx(), nu = model_->nu();
  for (int trial = 0; trial < 20; ++trial) {
    auto [x, u] = RandomPoint();
    Eigen::MatrixXd A(nx, nx), B(nx, nu);
    model_->Jacobians(kDt, x, u, A, B);
    Eigen::VectorXd z(nx + nu);
    z << x, u;
    constexpr double h = 1e-6;
    for (int k = 0; k < nx + nu; ++k) {
      Eigen::VectorXd zp = z, zm = z;
      zp(k) += h;
      zm(k) -= h;
      const Eigen::VectorXd fd = (F(zp) - F(zm)) / (2 * h);
      const Eigen::VectorXd analytic = k < nx ? Eigen::VectorXd(A.col(k)) : Eigen::VectorXd(B.col(k - nx));
      EXPECT_LT((fd - analytic).cwiseAbs().maxCoeff(), 1e-7) << "column " << k;
    }
  }
}

TEST_P(ModelDerivatives, WeightedHessianMatchesSecondDifferences) {
  const int nx = model_->nx(), nu = model_->nu(), n = nx + nu;
  for (int trial = 0; trial < 10; ++trial) {
    auto [x, u] = RandomPoint();
    Eigen::VectorXd lambda(nx);
    for (int i = 0; i < nx; ++i) lambda(i) = rng_.Uniform();
    Eigen::MatrixXd H(n, n);
    model_->WeightedHessian(kDt, x, u, lambda, H);
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-14);
    Eigen::VectorXd z(n);
    z << x, u;
    auto phi = [&](const Eigen::VectorXd& zz) { return lambda.dot(F(zz)); };
    constexpr double h = 1e-4;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        Eigen::VectorXd ea = Eigen::VectorXd::Unit(n, a) * h, eb = Eigen::VectorXd::Unit(n, b) * h;
        const double fd = (phi(z + ea + eb) - phi(z + ea - eb) - phi(z - ea + eb) + phi(z - ea - eb)) /
                          (4 * h * h);
        EXPECT_NEAR(H(a, b), fd, 1e-5) << "entry (" << a << "," << b << ")";
      }
  }
}

// The raw-array forms (the riccati backend's inner loops) against the Ref forms, which the
// tests above check against differences of Step; the raw Step against the Ref Step.
TEST_P(ModelDerivatives, RawArrayFormsMatchTheRefForms) {
  const int nx = model_->nx(), nu = model_->nu(), n = nx + nu;
  for (int trial = 0; trial < 10; ++trial) {
    auto [x, u] = RandomPoint();
    Eigen::VectorXd lambda(nx);
    for (int i = 0; i < nx; ++i) lambda(i) = rng_.Uniform();
    Eigen::VectorXd next(nx), next_raw(nx);
    Eigen::MatrixXd A(nx, nx), B(nx, nu), H(n, n);
    model_->Step(kDt, x, u, next);
    model_->Jacobians(kDt, x, u, A, B);
    model_->WeightedHessian(kDt, x, u, lambda, H);
    model_->StepRaw(kDt, x.data(), u.data(), next_raw.data());
    EXPECT_LT((next_raw - next).cwiseAbs().maxCoeff(), 1e-15);
    Eigen::MatrixXd Ar = Eigen::MatrixXd::Constant(nx, nx, 7), Br = Eigen::MatrixXd::Constant(nx, nu, 7),
                    Hr = Eigen::MatrixXd::Constant(n, n, 7);
    model_->JacobiansRaw(kDt, x.data(), u.data(), Ar.data(), Br.data());
    model_->WeightedHessianRaw(kDt, x.data(), u.data(), lambda.data(), Hr.data());
    EXPECT_LT((Ar - A).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((Br - B).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((Hr - H).cwiseAbs().maxCoeff(), 1e-15);
    Ar.setConstant(7), Br.setConstant(7), Hr.setConstant(7);
    model_->DerivativesRaw(kDt, x.data(), u.data(), lambda.data(), Ar.data(), Br.data(), Hr.data());
    EXPECT_LT((Ar - A).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((Br - B).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((Hr - H).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST_P(ModelDerivatives, InfoIsConsistent) {
  const ModelInfo& info = model_->info();
  EXPECT_EQ(info.name, GetParam().name);
  EXPECT_EQ(model_->integrator(), GetParam().integrator);
  if (info.x_min.size() || info.x_max.size()) {
    EXPECT_EQ(info.x_min.size(), info.nx);
    EXPECT_EQ(info.x_max.size(), info.nx);
    EXPECT_TRUE((info.x_min.array() < info.x_max.array()).all());
  }
  EXPECT_EQ(info.u_min.size(), info.nu);
  EXPECT_EQ(info.u_max.size(), info.nu);
  EXPECT_TRUE((info.u_min.array() < info.u_max.array()).all());
  EXPECT_EQ(static_cast<int>(info.state_names.size()), info.nx);
  EXPECT_EQ(static_cast<int>(info.control_names.size()), info.nu);
  EXPECT_GT(info.default_dt, 0);
}

INSTANTIATE_TEST_SUITE_P(AllModels, ModelDerivatives, ::testing::ValuesIn(AllModelCases()),
                         [](const ::testing::TestParamInfo<ModelCase>& p) {
                           return p.param.name + "_" + IntegratorName(p.param.integrator);
                         });

// The scalars of the automatic differentiation (dual.hpp) on every operation and function
// they offer, the registered models' and the others: first derivatives against central
// differences of the double function, second derivatives against central differences of
// the first.
template <class S>
S EveryOperation(const S* z) {
  using std::cos, std::exp, std::log, std::sin, std::sqrt, std::tan;
  S a = exp(z[0]) * log(z[1] + 3.0) / sqrt(2.0 + z[2]) + tan(z[0] * z[1]) - cos(z[2]) / (1.0 + z[0] * z[0]);
  S b = 2.0 / (z[1] - 4.0) + sin(z[1]) * (3.0 - z[2]) - (-z[0]) * 0.5 + z[2] / 3.0;
  a += b;
  a -= z[0] * z[2];
  a *= 1.0 + z[1];
  a /= 2.0 + z[0] * z[0];
  return a - 1.0 + (1.0 - z[2]) * (z[0] - z[1]);
}

TEST(DualScalars, EveryOperationMatchesCentralDifferences) {
  testing::Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d z = 0.8 * rng.Vector(3);
    Dual<3> d[3];
    HyperDual<3> hd[3];
    for (int i = 0; i < 3; ++i) d[i] = Dual<3>::Variable(z(i), i), hd[i] = HyperDual<3>::Variable(z(i), i);
    const Dual<3> f1 = EveryOperation(d);
    const HyperDual<3> f2 = EveryOperation(hd);
    EXPECT_DOUBLE_EQ(f1.value(), EveryOperation(z.data()));
    EXPECT_DOUBLE_EQ(f2.value(), f1.value());
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d zp = z, zm = z;
      zp(j) += h;
      zm(j) -= h;
      const double fd = (EveryOperation(zp.data()) - EveryOperation(zm.data())) / (2 * h);
      EXPECT_NEAR(f1.g[j], fd, 1e-6 * (1 + std::abs(fd))) << "trial " << trial << " d/dz" << j;
      EXPECT_NEAR(f2.g[j], f1.g[j], 1e-13 * (1 + std::abs(fd)));
      Dual<3> dp[3], dm[3];
      for (int i = 0; i < 3; ++i) dp[i] = Dual<3>::Variable(zp(i), i), dm[i] = Dual<3>::Variable(zm(i), i);
      const Dual<3> gp = EveryOperation(dp), gm = EveryOperation(dm);
      for (int i = 0; i < 3; ++i) {
        const double fd2 = (gp.g[i] - gm.g[i]) / (2 * h);
        EXPECT_NEAR(f2.second(i, j), fd2, 1e-5 * (1 + std::abs(fd2))) << "trial " << trial << " " << i << j;
        EXPECT_EQ(f2.second(i, j), f2.second(j, i));
      }
    }
  }
}

TEST(ModelRegistry, ListsTheSixBuiltInModels) {
  EXPECT_EQ(ModelNames(), "car, unicycle, double_integrator_2d, bicycle, diff_drive, car_trailer");
  EXPECT_EQ(AllModelCases().size(), 12u);
}

// A linear model x' = M x + N u (a damped oscillator), written like every model: its step
// with RK4 against the exact discretization expm([M N; 0 0] dt), the independent truth.
class Oscillator final : public AdModel<Oscillator, 2, 1> {
 public:
  using AdModel::AdModel;
  const ModelInfo& info() const override {
    static const ModelInfo i = [] {
      ModelInfo m;
      m.name = "oscillator";
      m.nx = 2;
      m.nu = 1;
      return m;
    }();
    return i;
  }
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    xdot[0] = x[1];
    xdot[1] = -2.0 * x[0] - 0.3 * x[1] + u[0];
  }
};

// The largest error of one step against the exact discretization over a few points.
double StepError(const Model& m, double dt) {
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug.topLeftCorner<2, 2>() << 0, 1, -2, -0.3;
  aug(1, 2) = 1;
  const Eigen::Matrix3d exact = (aug * dt).exp();
  testing::Rng rng(7);
  double worst = 0;
  for (int k = 0; k < 10; ++k) {
    Eigen::Vector2d x = rng.Vector(2), next;
    Eigen::VectorXd u = rng.Vector(1);
    m.Step(dt, x, u, next);
    const Eigen::Vector2d truth = exact.topLeftCorner<2, 2>() * x + exact.topRightCorner<2, 1>() * u;
    worst = std::max(worst, (next - truth).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(Integrators, Rk4OnALinearModelIsTheExactDiscretizationToFourthOrder) {
  const Oscillator rk4(Integrator::kRk4), euler(Integrator::kEuler);
  // Local error of RK4 is O(dt^5), about |aug|^5 dt^5 / 5! with |aug| < 2.4 (so below
  // 0.7 dt^5 for |x|, |u| <= 1): halving dt divides it by about 32; Euler's O(dt^2): by 4.
  for (double dt : {0.4, 0.2, 0.1}) {
    const double e = StepError(rk4, dt), e2 = StepError(rk4, dt / 2);
    EXPECT_LT(e, 0.7 * std::pow(dt, 5)) << "dt " << dt;
    EXPECT_GT(e / e2, 24) << "dt " << dt;
    EXPECT_LT(e / e2, 40) << "dt " << dt;
    const double f = StepError(euler, dt), f2 = StepError(euler, dt / 2);
    EXPECT_GT(f / f2, 3.5) << "dt " << dt;
    EXPECT_LT(f / f2, 4.5) << "dt " << dt;
    EXPECT_GT(f, 100 * e);
  }
}

TEST(Integrators, Rk4JacobiansAreThoseOfTheRk4Polynomial) {
  // For a linear model the RK4 step is x+ = P(h M) x + ..., P(Z) = I + Z + Z^2/2 + Z^3/6 + Z^4/24.
  const Oscillator rk4(Integrator::kRk4);
  const double dt = 0.3;
  Eigen::Matrix2d M;
  M << 0, 1, -2, -0.3;
  const Eigen::Matrix2d Z = dt * M;
  const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() + Z + Z * Z / 2 + Z * Z * Z / 6 + Z * Z * Z * Z / 24;
  Eigen::MatrixXd A(2, 2), B(2, 1);
  rk4.Jacobians(dt, Eigen::Vector2d(0.3, -0.2), Eigen::VectorXd::Constant(1, 0.5), A, B);
  EXPECT_LT((A - P).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Integrators, Rk4IsExactOnTheDoubleIntegrator) {
  // Constant acceleration: p+ = p + dt v + dt^2/2 a, v+ = v + dt a (the cubic terms vanish).
  auto di = MakeModel("double_integrator_2d", {}, Integrator::kRk4);
  Eigen::Vector4d x(1, 2, 0.5, -0.5), next;
  const Eigen::Vector2d a(0.2, 0.4);
  di->Step(0.7, x, a, next);
  EXPECT_NEAR(next(0), 1 + 0.7 * 0.5 + 0.245 * 0.2, 1e-15);
  EXPECT_NEAR(next(1), 2 - 0.7 * 0.5 + 0.245 * 0.4, 1e-15);
  EXPECT_NEAR(next(2), 0.5 + 0.7 * 0.2, 1e-15);
  EXPECT_NEAR(next(3), -0.5 + 0.7 * 0.4, 1e-15);
}

TEST(NewModels, EquationsOfDocsModelsMd) {
  // One Euler step of each new model against its equations in docs/models.md.
  Eigen::VectorXd next(5);
  auto bicycle = MakeModel("bicycle", {{"wheelbase", 0.8}});
  Eigen::VectorXd xb(5);
  xb << 0.1, -0.2, 0.3, 0.4, 0.2;
  bicycle->Step(0.5, xb, Eigen::Vector2d(0.3, -0.6), next);
  EXPECT_NEAR(next(0), 0.1 + 0.5 * 0.4 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(next(1), -0.2 + 0.5 * 0.4 * std::sin(0.3), 1e-15);
  EXPECT_NEAR(next(2), 0.3 + 0.5 * 0.4 * std::tan(0.2) / 0.8, 1e-15);
  EXPECT_NEAR(next(3), 0.4 + 0.5 * 0.3, 1e-15);
  EXPECT_NEAR(next(4), 0.2 - 0.5 * 0.6, 1e-15);
  auto dd = MakeModel("diff_drive");
  dd->Step(0.5, xb, Eigen::Vector2d(0.3, -0.6), next);
  EXPECT_NEAR(next(2), 0.3 + 0.5 * 0.2, 1e-15);
  EXPECT_NEAR(next(3), 0.4 + 0.5 * 0.3, 1e-15);
  EXPECT_NEAR(next(4), 0.2 - 0.5 * 0.6, 1e-15);
  auto ct = MakeModel("car_trailer", {{"wheelbase", 0.5}, {"hitch_length", 0.8}});
  Eigen::Vector4d xt(0.1, -0.2, 0.3, 0.25), nt;
  ct->Step(0.5, xt, Eigen::Vector2d(0.4, 0.2), nt);
  EXPECT_NEAR(nt(2), 0.3 + 0.5 * 0.4 * std::tan(0.2) / 0.5, 1e-15);
  EXPECT_NEAR(nt(3), 0.25 + 0.5 * (0.4 * std::tan(0.2) / 0.5 - 0.4 * std::sin(0.25) / 0.8), 1e-15);
  // Driving straight, the trailer falls in line behind the car: |psi| shrinks.
  ct->Step(0.5, xt, Eigen::Vector2d(0.4, 0.0), nt);
  EXPECT_LT(std::abs(nt(3)), 0.25);
  EXPECT_THROW(MakeModel("car_trailer", {{"hitch_length", 0.0}}), std::invalid_argument);
}

TEST(CarModel, MatchesProblemMdEquations) {
  auto car = MakeModel("car", {{"wheelbase", 0.5}});
  Eigen::Vector3d x(-1.5, 0.5, 0.3), next;
  Eigen::Vector2d u(0.4, 0.2);
  car->Step(0.7, x, u, next);
  EXPECT_NEAR(next(0), -1.5 + 0.7 * 0.4 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(next(1), 0.5 + 0.7 * 0.4 * std::sin(0.3), 1e-15);
  EXPECT_NEAR(next(2), 0.3 + 0.7 * (0.4 / 0.5) * std::tan(0.2), 1e-15);
  const ModelInfo& info = car->info();
  EXPECT_DOUBLE_EQ(info.u_max(0), 0.6);
  EXPECT_DOUBLE_EQ(info.u_max(1), 1.5);
  EXPECT_DOUBLE_EQ(info.default_dt, 0.7);
}

TEST(CarModel, WheelbaseParameterChangesTurnRate) {
  auto car = MakeModel("car", {{"wheelbase", 1.0}});
  Eigen::Vector3d x(0, 0, 0), next;
  car->Step(1.0, x, Eigen::Vector2d(0.5, 0.3), next);
  EXPECT_NEAR(next(2), 0.5 * std::tan(0.3), 1e-15);
}

TEST(DoubleIntegrator, ExplicitEulerWithoutHalfDt2Term) {
  auto di = MakeModel("double_integrator_2d");
  Eigen::Vector4d x(1, 2, 0.5, -0.5), next;
  di->Step(0.7, x, Eigen::Vector2d(0.2, 0.4), next);
  EXPECT_NEAR(next(0), 1 + 0.7 * 0.5, 1e-15);
  EXPECT_NEAR(next(1), 2 - 0.7 * 0.5, 1e-15);
  EXPECT_NEAR(next(2), 0.5 + 0.7 * 0.2, 1e-15);
  EXPECT_NEAR(next(3), -0.5 + 0.7 * 0.4, 1e-15);
}

TEST(ModelRegistry, UnknownModelAndParameterAreRejectedWithTheFix) {
  EXPECT_EQ(FindModelInfo("boat"), nullptr);
  try {
    MakeModel("boat");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {

    EXPECT_NE(std::string(e.what()).find("car, unicycle, double_integrator_2d, bicycle"), std::string::npos);
  }
  try {
    MakeModel("car", {{"mass", 1.0}});
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("model_params.mass"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("wheelbase"), std::string::npos);
  }
  EXPECT_THROW(MakeModel("car", {{"wheelbase", -1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace tlqr
