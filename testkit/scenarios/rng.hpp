#pragma once
// The one source of random numbers of the tests and benchmarks: a std::mt19937 with a seed
// the test names, so that every run draws the same numbers on every platform. Values come
// from the engine's own output (its sequence is fixed by the standard), not from
// std::uniform_real_distribution or Eigen's Random(), whose algorithms are the library's.

#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace tlqr::testing {

class Rng {
 public:
  explicit Rng(std::uint32_t seed) : engine_(seed) {}

  /// Uniform in [lo, hi).
  double Uniform(double lo = -1.0, double hi = 1.0) {
    return lo + (hi - lo) * (static_cast<double>(engine_()) * 0x1p-32);
  }

  /// rows x cols, each entry uniform in [-1, 1) (what Eigen's Random() is used for).
  Eigen::MatrixXd Matrix(Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index c = 0; c < cols; ++c)
      for (Eigen::Index r = 0; r < rows; ++r) m(r, c) = Uniform();
    return m;
  }

  Eigen::VectorXd Vector(Eigen::Index n) { return Matrix(n, 1); }

  std::mt19937& engine() { return engine_; }

 private:
  std::mt19937 engine_;
};

}  // namespace tlqr::testing
