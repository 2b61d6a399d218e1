#pragma once
// Requests used across the core tests: the paper scenario (docs/problem.md) and variations.

#include "tlqr/types/request.hpp"

namespace tlqr::testing {

/// examples/paper.json: car, start (-1.5, 0.5, 0), goal (-0.5, 1, 0), K = 20, dt = 0.7.
inline Request PaperRequest() {
  Request r;
  r.model = "car";
  r.start = {-1.5, 0.5, 0.0};
  r.goal = {-0.5, 1.0, 0.0};
  r.horizon = 20;
  r.dt = 0.7;
  return r;
}

/// A goal straight sideways to the start heading: zero controls are a stationary point.
inline Request SidewaysRequest() {
  Request r = PaperRequest();
  r.start = {0.0, 0.0, 0.0};
  r.goal = {0.0, 1.0, 0.0};
  return r;
}

/// A short unicycle plan to (gx, gy) from the origin: cheap, for service tests that need many.
inline Request SmallUnicycleRequest(double gx, double gy, int horizon = 10) {
  Request r;
  r.model = "unicycle";
  r.start = {0, 0, 0};
  r.goal = {gx, gy, 0};
  r.horizon = horizon;
  r.dt = 0.5;
  r.initial_guess = "interpolate";
  return r;
}

/// Best known optimum of the paper scenario (a 1,300-start search).
inline constexpr double kPaperBestCost = 1.0340543436;
/// Ipopt from all-zero controls (two formulations agree).
inline constexpr double kPaperZeroGuessCost = 1.0393478;

}  // namespace tlqr::testing
