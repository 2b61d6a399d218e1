#include "tlqr/optimizer/initial_guess.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <algorithm>

namespace tlqr {
namespace {

Eigen::MatrixXd Clamp(const PlanningProblem& p, Eigen::MatrixXd u) {
  for (int t = 0; t < u.cols(); ++t)
    u.col(t) = u.col(t).cwiseMax(p.u_min).cwiseMin(p.u_max);
  return u;
}

InitialGuess ZeroGuess(const PlanningProblem& p) {
  InitialGuess g;
  g.traj.controls = Clamp(p, Eigen::MatrixXd::Zero(p.nu(), p.K));
  g.traj.states = Rollout(p, g.traj.controls);
  g.label = "zero";
  return g;
}

// Damped Gauss-Newton fit of u_t to the given states g.traj.states:
//   min_u ||x_{t+1} - f(x_t, u)||^2 + rho ||u - u_c||^2,  u_c a quarter of the way to u_max.
void FitControls(const PlanningProblem& p, InitialGuess& g) {
  const int nx = p.nx(), nu = p.nu();
  const Eigen::VectorXd mid = 0.5 * (p.u_min + p.u_max);
  const Eigen::VectorXd cruise = mid + 0.25 * (p.u_max - mid);
  constexpr double kRho = 1e-2;
  // Workspaces outside the loops: no allocation per step (one solve makes several guesses,
  // and malloc is shared by the server's solver threads).
  Eigen::MatrixXd A(nx, nx), B(nx, nu), H(nu, nu);
  Eigen::VectorXd next(nx), r(nx), u(nu), rhs(nu), du(nu);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(nu);
  g.traj.controls.resize(nu, p.K);
  for (int t = 0; t < p.K; ++t) {
    u = cruise;
    for (int it = 0; it < 5; ++it) {
      p.model->Step(p.dt, g.traj.states.col(t), u, next);
      p.model->Jacobians(p.dt, g.traj.states.col(t), u, A, B);
      r.noalias() = g.traj.states.col(t + 1) - next;
      H.noalias() = B.transpose() * B;
      H.diagonal().array() += kRho;
      rhs.noalias() = B.transpose() * r;
      rhs -= kRho * (u - cruise);
      ldlt.compute(H);
      du = ldlt.solve(rhs);
      u += du;
      u = u.cwiseMax(p.u_min).cwiseMin(p.u_max);
    }
    g.traj.controls.col(t) = u;
  }
}

// The straight line from start to goal, controls fitted to it.
InitialGuess InterpolateGuess(const PlanningProblem& p) {
  InitialGuess g;
  g.label = "interpolate";
  g.traj.states.resize(p.nx(), p.K + 1);
  for (int t = 0; t <= p.K; ++t) {
    const double s = static_cast<double>(t) / p.K;
    g.traj.states.col(t) = (1 - s) * p.x0 + s * p.xg;
  }
  FitControls(p, g);
  return g;
}

// Smooth pseudo-random controls: per control, a sum of three sinusoids over the horizon
// with random amplitudes and phases, scaled into the bounds.
InitialGuess RandomGuess(const PlanningProblem& p, unsigned seed) {
  std::mt19937_64 rng(0x9E3779B97F4A7C15ull ^ (seed + 1));
  std::uniform_real_distribution<double> amp(-1.0, 1.0), phase(0.0, 2 * M_PI);
  const Eigen::VectorXd mid = 0.5 * (p.u_min + p.u_max);
  const Eigen::VectorXd half = 0.5 * (p.u_max - p.u_min);
  Eigen::MatrixXd u(p.nu(), p.K);
  for (int j = 0; j < p.nu(); ++j) {
    double a[3], ph[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = amp(rng) / (k + 1);
      ph[k] = phase(rng);
    }
    for (int t = 0; t < p.K; ++t) {
      const double s = (t + 0.5) / p.K;
      double v = 0;
      for (int k = 0; k < 3; ++k) v += a[k] * std::sin(M_PI * (k + 1) * s + ph[k]);
      u(j, t) = mid(j) + 0.7 * half(j) * std::tanh(v);
    }
  }
  InitialGuess g;
  g.traj.controls = Clamp(p, u);
  g.traj.states = Rollout(p, g.traj.controls);
  g.label = "random#" + std::to_string(seed);
  return g;
}

}  // namespace

bool IsGuessStrategy(std::string_view name) {
  for (std::string_view s : kInitialGuessNames)
    if (s == name) return true;
  return false;
}

InitialGuess MakeGuess(const PlanningProblem& p, std::string_view strategy, unsigned seed) {
  if (strategy == "zero") return ZeroGuess(p);
  if (strategy == "interpolate" || strategy == "auto") return InterpolateGuess(p);
  if (strategy == "random") return RandomGuess(p, seed);
  throw std::invalid_argument("initial_guess: unknown strategy '" + std::string(strategy) +
                              "'; use auto, zero, interpolate or random");
}

int TotalStarts(std::string_view strategy, int starts) {
  return strategy == "auto" ? std::max(starts, kAutoStarts) : starts;
}

StartSchedule ScheduleStarts(int total, int K) {
  StartSchedule s;
  s.first = total;
  if (total > kAutoStarts && K >= 2) {
    s.first = std::max(kAutoStarts, (3 * total + 7) / 8);
    s.moves = total - s.first;
  }
  return s;
}

std::vector<InitialGuess> MakeInitialGuesses(const PlanningProblem& p, std::string_view strategy,
                                             int starts) {
  if (starts < 1) throw std::invalid_argument("starts: must be >= 1");
  if (!IsGuessStrategy(strategy)) MakeGuess(p, strategy);  // throws with the message
  const int first = ScheduleStarts(TotalStarts(strategy, starts), p.K).first;
  std::vector<InitialGuess> guesses;
  guesses.reserve(first);
  if (strategy == "auto") {
    // Never the degenerate zero guess alone: the straight line, the paper's guess, and
    // smooth random ones; the best feasible plan wins.
    guesses.push_back(InterpolateGuess(p));
    guesses.push_back(ZeroGuess(p));
    for (int i = 1; static_cast<int>(guesses.size()) < first; ++i)
      guesses.push_back(RandomGuess(p, i));
    return guesses;
  }
  guesses.push_back(MakeGuess(p, strategy, 0));
  for (int i = 1; i < first; ++i) guesses.push_back(RandomGuess(p, i));
  return guesses;
}

InitialGuess ShiftGuess(const PlanningProblem& p, const Eigen::MatrixXd& u0, int round, int k,
                        bool fresh) {
  const int K = p.K;
  int a = 0, b = K - 1;
  bool earlier = true;
  if (fresh && k < 2) {
    earlier = k == 0;
  } else {
    std::mt19937_64 rng(0xC3C3ull * (static_cast<unsigned long long>(round) * 101 + k + 11));
    std::uniform_int_distribution<int> step(0, K - 1);
    a = step(rng), b = step(rng);
    while (b == a) b = step(rng);
    if (a > b) std::swap(a, b);
    earlier = rng() & 1;
    if (rng() & 1) a = 0;
    else b = K - 1;
  }
  Eigen::MatrixXd u = u0;
  if (earlier) {
    for (int t = a; t < b; ++t) u.col(t) = u0.col(t + 1);
  } else {
    for (int t = a + 1; t <= b; ++t) u.col(t) = u0.col(t - 1);
  }
  InitialGuess g;
  g.traj.controls = Clamp(p, std::move(u));
  g.traj.states = Rollout(p, g.traj.controls);
  g.label = "shift#" + std::to_string(round) + "." + std::to_string(k);
  return g;
}

InitialGuess KickGuess(const PlanningProblem& p, const Eigen::MatrixXd& u0, unsigned seed) {
  const InitialGuess noise = RandomGuess(p, 0x5EED0000u + seed);
  const Eigen::VectorXd mid = 0.5 * (p.u_min + p.u_max);
  Eigen::MatrixXd u = u0;
  for (int t = 0; t < p.K; ++t) u.col(t) += kKickScale * (noise.traj.controls.col(t) - mid);
  InitialGuess g;
  g.traj.controls = Clamp(p, std::move(u));
  g.traj.states = Rollout(p, g.traj.controls);
  g.label = "kick#" + std::to_string(seed);
  return g;
}

std::vector<InitialGuess> DetourGuesses(const PlanningProblem& p) {
  std::vector<InitialGuess> guesses;
  if (p.obstacles.empty() || p.K < 2) return guesses;
  const Eigen::Vector2d a(p.x0(0), p.x0(1)), b(p.xg(0), p.xg(1));
  const Eigen::Vector2d d = b - a;
  const double length = d.norm();
  if (length <= 0) return guesses;
  const Eigen::Vector2d along = d / length, normal(-along.y(), along.x());
  // The obstacles in the way: their circle, widened by half its radius, meets the segment.
  struct InTheWay {
    double s;  // position along the segment, 0..1
    Eigen::Vector2d center;
    double radius;
  };
  std::vector<InTheWay> in_the_way;
  for (const CircleObstacle& o : p.obstacles) {
    const Eigen::Vector2d c(o.cx, o.cy);
    const double s = std::clamp((c - a).dot(along) / length, 0.0, 1.0);
    if ((a + s * d - c).norm() < 1.5 * o.radius) in_the_way.push_back({s, c, o.radius});
  }
  std::stable_sort(in_the_way.begin(), in_the_way.end(),
                   [](const InTheWay& x, const InTheWay& y) { return x.s < y.s; });
  if (in_the_way.empty()) return guesses;
  if (in_the_way.size() > static_cast<size_t>(kMaxDetourObstacles)) in_the_way.resize(kMaxDetourObstacles);
  const int n = static_cast<int>(in_the_way.size());
  for (int sides = 0; sides < (1 << n); ++sides) {
    // The polyline start -> one waypoint beside each obstacle -> goal, by arc length.
    std::vector<Eigen::Vector2d> points{a};
    for (int i = 0; i < n; ++i) {
      const double side = (sides >> i) & 1 ? -1.0 : 1.0;
      points.push_back(in_the_way[i].center + side * 1.6 * in_the_way[i].radius * normal);
    }
    points.push_back(b);
    std::vector<double> arc{0.0};
    for (size_t i = 1; i < points.size(); ++i) arc.push_back(arc.back() + (points[i] - points[i - 1]).norm());
    InitialGuess g;
    g.traj.states.resize(p.nx(), p.K + 1);
    size_t seg = 1;
    for (int t = 0; t <= p.K; ++t) {
      const double s = static_cast<double>(t) / p.K;
      g.traj.states.col(t) = (1 - s) * p.x0 + s * p.xg;
      const double at = s * arc.back();
      while (seg + 1 < points.size() && arc[seg] < at) ++seg;
      const double span = arc[seg] - arc[seg - 1];
      const double w = span > 0 ? std::clamp((at - arc[seg - 1]) / span, 0.0, 1.0) : 1.0;
      const Eigen::Vector2d q = (1 - w) * points[seg - 1] + w * points[seg];
      g.traj.states(0, t) = q.x();
      g.traj.states(1, t) = q.y();
    }
    FitControls(p, g);
    g.label = "detour#" + std::to_string(sides);
    guesses.push_back(std::move(g));
  }
  return guesses;
}

std::vector<InitialGuess> FlipGuesses(const PlanningProblem& p, const Trajectory& incumbent) {
  std::vector<InitialGuess> guesses;
  const Eigen::MatrixXd& x = incumbent.states;
  if (p.obstacles.empty() || p.K < 2 || x.cols() != p.K + 1) return guesses;
  struct Near {
    double clearance;  // (d - r) / r
    int obstacle, step;
    double distance;
  };
  std::vector<Near> near;
  for (int j = 0; j < static_cast<int>(p.obstacles.size()); ++j) {
    const CircleObstacle& o = p.obstacles[j];
    if (o.radius <= 0) continue;
    int step = 0;
    double best = INFINITY;
    for (int t = 0; t <= p.K; ++t) {
      const double d = std::hypot(x(0, t) - o.cx, x(1, t) - o.cy);
      if (d < best) best = d, step = t;
    }
    if (best < kFlipReach * o.radius && best > 0) near.push_back({(best - o.radius) / o.radius, j, step, best});
  }
  std::stable_sort(near.begin(), near.end(),
                   [](const Near& a, const Near& b) { return a.clearance < b.clearance; });
  if (near.size() > static_cast<size_t>(kMaxFlipObstacles)) near.resize(kMaxFlipObstacles);
  // Arc length along the path's planar positions.
  std::vector<double> arc(p.K + 1, 0.0);
  for (int t = 1; t <= p.K; ++t)
    arc[t] = arc[t - 1] + std::hypot(x(0, t) - x(0, t - 1), x(1, t) - x(1, t - 1));
  for (const Near& n : near) {
    const CircleObstacle& o = p.obstacles[n.obstacle];
    const Eigen::Vector2d c(o.cx, o.cy), at(x(0, n.step), x(1, n.step));
    const double reach = std::max(n.distance, 1.6 * o.radius);
    const Eigen::Vector2d q = c - (at - c) / n.distance * reach;
    const Eigen::Vector2d shift = q - at;
    const double flat = 1.5 * reach, taper = 2.0 * reach;
    InitialGuess g;
    g.traj.states = x;
    g.traj.states.col(0) = p.x0;
    for (int t = 1; t <= p.K; ++t) {
      const double s = std::abs(arc[t] - arc[n.step]);
      const double w = s <= flat ? 1.0 : s >= flat + taper ? 0.0 : 0.5 * (1 + std::cos(M_PI * (s - flat) / taper));
      g.traj.states(0, t) += w * shift.x();
      g.traj.states(1, t) += w * shift.y();
    }
    FitControls(p, g);
    g.label = "flip#" + std::to_string(n.obstacle);
    guesses.push_back(std::move(g));
  }
  return guesses;
}

InitialGuess MirrorGuess(const PlanningProblem& p, const Eigen::MatrixXd& u0, unsigned mask, bool reversed) {
  Eigen::MatrixXd u(u0.rows(), u0.cols());
  for (int t = 0; t < u0.cols(); ++t) {
    u.col(t) = u0.col(reversed ? u0.cols() - 1 - t : t);
    for (int j = 0; j < u.rows(); ++j)
      if (mask >> j & 1u) u(j, t) = p.u_min(j) + p.u_max(j) - u(j, t);
  }
  InitialGuess g;
  g.traj.controls = Clamp(p, std::move(u));
  g.traj.states = Rollout(p, g.traj.controls);
  g.label = std::string(reversed ? "reverse" : "mirror") + "#" + std::to_string(mask);
  return g;
}

std::vector<InitialGuess> MirrorGuesses(const PlanningProblem& p, const Eigen::MatrixXd& u) {
  std::vector<InitialGuess> guesses;
  if (u.cols() != p.K || p.K < 1 || p.nu() > kMaxMirrorControls) return guesses;
  const unsigned masks = 1u << p.nu();
  for (unsigned mask = 1; mask < masks; ++mask) guesses.push_back(MirrorGuess(p, u, mask, false));
  for (unsigned mask = 0; mask < masks; ++mask) guesses.push_back(MirrorGuess(p, u, mask, true));
  return guesses;
}

InitialGuess RotateGuess(const PlanningProblem& p, const Eigen::MatrixXd& u0, int shift) {
  const int K = static_cast<int>(u0.cols());
  Eigen::MatrixXd u(u0.rows(), K);
  for (int t = 0; t < K; ++t) u.col(t) = u0.col(((t + shift) % K + K) % K);
  InitialGuess g;
  g.traj.controls = Clamp(p, std::move(u));
  g.traj.states = Rollout(p, g.traj.controls);
  g.label = "rotate#" + std::to_string(shift);
  return g;
}

InitialGuess GuessFromWarmStart(const PlanningProblem& p, const WarmStart& w) {
  InitialGuess g;
  g.label = "warm_start";
  g.traj.states.resize(p.nx(), p.K + 1);
  g.traj.controls.resize(p.nu(), p.K);
  for (int t = 0; t <= p.K; ++t)
    g.traj.states.col(t) = Eigen::Map<const Eigen::VectorXd>(w.states.at(t).data(), p.nx());
  for (int t = 0; t < p.K; ++t)
    g.traj.controls.col(t) = Eigen::Map<const Eigen::VectorXd>(w.controls.at(t).data(), p.nu());
  g.traj.states.col(0) = p.x0;
  if (w.multipliers) {
    Eigen::MatrixXd m(p.nx(), p.K);
    for (int t = 0; t < p.K; ++t)
      m.col(t) = Eigen::Map<const Eigen::VectorXd>(w.multipliers->at(t).data(), p.nx());
    g.multipliers = m;
  }
  return g;
}

}  // namespace tlqr
