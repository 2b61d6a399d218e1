#pragma once
// Failure bounds of the tests scale with TLQR_TEST_TIME_SCALE (docs/development.md, "Tests"):
// a test sequences on events (a state, a log line, a reply) and uses durations only as
// bounds after which it gives up; on a slow or busy machine TLQR_TEST_TIME_SCALE=4 gives
// every such bound four times as long. Unset, empty or not a number >= 1: 1.
#include <chrono>
#include <cstdlib>

namespace tlqr::testing {

inline double TimeScale() {
  const char* s = std::getenv("TLQR_TEST_TIME_SCALE");
  if (s == nullptr || *s == '\0') return 1.0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  return end != s && *end == '\0' && v >= 1.0 && v <= 1000.0 ? v : 1.0;
}

/// `d` times TLQR_TEST_TIME_SCALE, in d's own unit.
template <class Rep, class Period>
std::chrono::duration<Rep, Period> Scaled(std::chrono::duration<Rep, Period> d) {
  return std::chrono::duration<Rep, Period>(static_cast<Rep>(static_cast<double>(d.count()) * TimeScale()));
}

}  // namespace tlqr::testing
