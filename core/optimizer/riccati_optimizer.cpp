// The riccati backend: a primal-dual interior point whose Newton steps are solved by a
// Riccati recursion (riccati_ipm.hpp, riccati_kkt.hpp). This file picks the instantiation
// for the model's dimensions, keeps it (and its workspaces) across solves, and times them.
#include <chrono>
#include <exception>
#include <memory>

#include "tlqr/optimizer/riccati_ipm.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"

namespace tlqr {
namespace {

class RiccatiOptimizer final : public TrajectoryOptimizer {
 public:
  std::string_view name() const override { return "riccati"; }

  SolveResult Solve(const PlanningProblem& problem, const InitialGuess& guess,
                    const SolveOptions& options) override {
    const auto start = Clock::now();
    internal::RiccatiIpmBase& ipm = Instance(problem.nx(), problem.nu());
    SolveResult r = ipm.Solve(problem, guess, options);
    r.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return r;
  }

 private:
  // Fixed-size stages for the registered models' shapes, dynamic ones for any other.
  internal::RiccatiIpmBase& Instance(int nx, int nu) {
    if (!ipm_ || nx != nx_ || nu != nu_) {
      nx_ = nx, nu_ = nu;
      if (nx == 3 && nu == 2) ipm_ = std::make_unique<internal::RiccatiIpm<3, 2>>();
      else if (nx == 4 && nu == 2) ipm_ = std::make_unique<internal::RiccatiIpm<4, 2>>();
      else if (nx == 5 && nu == 2) ipm_ = std::make_unique<internal::RiccatiIpm<5, 2>>();
      else ipm_ = std::make_unique<internal::RiccatiIpm<Eigen::Dynamic, Eigen::Dynamic>>();
    }
    return *ipm_;
  }

  std::unique_ptr<internal::RiccatiIpmBase> ipm_;
  int nx_ = 0, nu_ = 0;
};

}  // namespace

std::unique_ptr<TrajectoryOptimizer> MakeRiccatiOptimizer() {
  return std::make_unique<RiccatiOptimizer>();
}

}  // namespace tlqr
