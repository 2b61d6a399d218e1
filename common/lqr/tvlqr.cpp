#include "lqr/tvlqr.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>

namespace tlqr {

Linearization Linearize(const Model& model, double dt, const Trajectory& nominal) {
  const int K = nominal.horizon(), nx = model.nx(), nu = model.nu();
  Linearization lin;
  lin.A.assign(K, Eigen::MatrixXd(nx, nx));
  lin.B.assign(K, Eigen::MatrixXd(nx, nu));
  for (int t = 0; t < K; ++t) {
    model.Jacobians(dt, nominal.states.col(t), nominal.controls.col(t), lin.A[t], lin.B[t]);
  }
  return lin;
}

void ComputeGainsInto(const Linearization& lin, const Eigen::MatrixXd& Wx,
                      const Eigen::MatrixXd& Wu, const Eigen::MatrixXd& PK, GainSchedule& out) {
  const int K = static_cast<int>(lin.A.size());
  const int nx = static_cast<int>(Wx.rows()), nu = static_cast<int>(Wu.rows());
  auto sized = [](const MatrixSequence& s, int count, int rows, int cols) {
    return static_cast<int>(s.size()) == count && (count == 0 || (s.rows() == rows && s.cols() == cols));
  };
  if (!sized(out.L, K, nu, nx)) out.L = MatrixSequence(K, nu, nx);
  if (!sized(out.P, K + 1, nx, nx)) out.P = MatrixSequence(K + 1, nx, nx);
  out.P[K] = PK;
  Eigen::LLT<Eigen::MatrixXd> llt(nu);
  // Workspaces outside the loop: no allocation per step.
  Eigen::MatrixXd PB(nx, nu), S(nu, nu), PtA(nu, nx), Lt(nu, nx), closed(nx, nx), AtP(nx, nx),
      next(nx, nx);
  for (int t = K - 1; t >= 0; --t) {
    const Eigen::MatrixXd& A = lin.A[t];
    const Eigen::MatrixXd& B = lin.B[t];
    PB.noalias() = out.P[t + 1] * B;
    S = Wu;
    S.noalias() += B.transpose() * PB;
    llt.compute(S);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument("Wu + B'PB is not positive definite at step " +
                                  std::to_string(t) + "; make Wu positive definite");
    PtA.noalias() = PB.transpose() * A;
    Lt = llt.solve(PtA);
    out.L[t] = Lt;
    closed = A;
    closed.noalias() -= B * Lt;
    AtP.noalias() = A.transpose() * out.P[t + 1];
    next = Wx;
    next.noalias() += AtP * closed;
    out.P[t] = 0.5 * (next + next.transpose());
  }
}

GainSchedule ComputeGains(const Linearization& lin, const Eigen::MatrixXd& Wx,
                          const Eigen::MatrixXd& Wu, const Eigen::MatrixXd& PK) {
  GainSchedule g;
  ComputeGainsInto(lin, Wx, Wu, PK, g);
  return g;
}

std::vector<Eigen::MatrixXd> PredictCovariance(const Linearization& lin, const MatrixSequence& L,
                                               const Eigen::MatrixXd& Sigma_w) {
  const int K = static_cast<int>(lin.A.size());
  std::vector<Eigen::MatrixXd> sigma(K + 1);
  sigma[0] = Eigen::MatrixXd::Zero(Sigma_w.rows(), Sigma_w.cols());
  for (int t = 0; t < K; ++t) {
    const Eigen::MatrixXd D = lin.A[t] - lin.B[t] * L[t];
    sigma[t + 1] = D * sigma[t] * D.transpose() + Sigma_w;
  }
  return sigma;
}

}  // namespace tlqr
