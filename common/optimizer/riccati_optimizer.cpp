// Placeholder until the Riccati-structured interior point lands (issue 5).
#include "optimizer/trajectory_optimizer.hpp"

namespace tlqr {
namespace {
class RiccatiOptimizer final : public TrajectoryOptimizer {
 public:
  std::string_view name() const override { return "riccati"; }
  SolveResult Solve(const PlanningProblem&, const InitialGuess& guess, const SolveOptions&) override {
    SolveResult r;
    r.status = Status::kInternalError;
    r.message = "solver: the riccati backend is not available yet; use \"ipopt\"";
    r.traj = guess.traj;
    return r;
  }
};
}  // namespace
std::unique_ptr<TrajectoryOptimizer> MakeRiccatiOptimizer() { return std::make_unique<RiccatiOptimizer>(); }
}  // namespace tlqr
