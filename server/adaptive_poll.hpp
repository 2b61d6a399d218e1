#pragma once
/// @file adaptive_poll.hpp
/// How long an idle solver thread polls for its next job before it sleeps (PoolConfig::fast_spin),
/// learned from when jobs came, in the manner of KVM's halt polling: no poll at first; when a
/// job came within the longest poll after the thread went idle, but after its poll ended, the
/// next poll is twice as long (from kFirst, up to the longest); when it came later than that,
/// no poll until one comes soon again; a poll that caught its job stays as it is.

#include <algorithm>
#include <chrono>

namespace tlqr::server {

class AdaptivePoll {
 public:
  static constexpr std::chrono::nanoseconds kFirst = std::chrono::microseconds(25);

  /// longest: the most a poll may last; 0 = never poll.
  explicit AdaptivePoll(std::chrono::nanoseconds longest) : longest_(longest) {}

  /// How long to poll now.
  std::chrono::nanoseconds poll() const { return poll_; }

  /// The thread was idle, and the job it took came `after` its idle time began (negative or
  /// zero: it was waiting already); `caught`: the job came before the poll ended.
  void Learn(std::chrono::nanoseconds after, bool caught) {
    if (caught || after <= poll_) return;
    poll_ = after <= longest_ ? std::min(longest_, std::max(2 * poll_, kFirst)) : std::chrono::nanoseconds{0};
  }

 private:
  std::chrono::nanoseconds longest_;
  std::chrono::nanoseconds poll_{0};
};

}  // namespace tlqr::server
