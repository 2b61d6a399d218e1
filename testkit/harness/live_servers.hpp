#pragma once
// Waiting for a set of live servers as a client sees them (scale-out tests and bench).

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "tlqr/client/client.hpp"

namespace tlqr::testing {

/// Waits until `c` sees exactly the servers `ids` live; false after `timeout`.
inline bool WaitLive(client::Client& c, std::vector<std::string> ids, std::chrono::milliseconds timeout) {
  std::sort(ids.begin(), ids.end());
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::vector<std::string> live;
    for (const auto& [s, ok] : c.Servers()) {
      if (ok) live.push_back(s.server_id);
    }
    std::sort(live.begin(), live.end());
    if (live == ids) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace tlqr::testing
