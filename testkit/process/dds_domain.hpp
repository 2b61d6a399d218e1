#pragma once
// DDS domains of the tests, chosen by the harness and never by the test (docs/development.md,
// "Tests"): a DdsDomain takes a domain id of the pool that no other test holds, for as long
// as it lives. A test that needs a second, empty domain takes a second DdsDomain.
//
// The pool: TLQR_TEST_DDS_DOMAINS ("160-170,176-199" unless set; ids and ranges, comma
// separated). A domain is held with an exclusive flock on <lock dir>/<id>.lock
// (TLQR_TEST_DDS_LOCK_DIR, else $TMPDIR/tlqr-dds-domains, else /tmp/tlqr-dds-domains), so two
// test processes never share a domain, across ctest -j, several ctest runs and build trees
// on one machine. The kernel drops the lock when its holder exits, however it exits; child
// processes (servers the test started) inherit it, so a domain stays taken while a leftover
// child lives. Scan order starts at the pid, so consecutive tests rarely reuse a domain at once.

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace tlqr::testing {

inline constexpr const char* kDefaultDdsDomains = "160-170,176-199";

/// "160-170,176-199" -> {160, ..., 170, 176, ..., 199}. Throws on anything else.
inline std::vector<int> ParseDomainPool(const std::string& text) {
  std::vector<int> ids;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    const std::size_t dash = item.find('-');
    try {
      std::size_t used = 0;
      const int lo = std::stoi(item.substr(0, dash), &used);
      if (used != (dash == std::string::npos ? item.size() : dash)) throw std::invalid_argument(item);
      const int hi = dash == std::string::npos ? lo : std::stoi(item.substr(dash + 1), &used);
      if (dash != std::string::npos && used != item.size() - dash - 1) throw std::invalid_argument(item);
      if (lo < 0 || hi > 230 || lo > hi) throw std::out_of_range(item);
      for (int id = lo; id <= hi; ++id) ids.push_back(id);
    } catch (const std::logic_error&) {
      throw std::invalid_argument("TLQR_TEST_DDS_DOMAINS: '" + item + "' in '" + text +
                                  "' is not a domain id or a range lo-hi within 0..230; give e.g. "
                                  "160-170,176-199");
    }
    pos = comma + 1;
  }
  if (ids.empty()) throw std::invalid_argument("TLQR_TEST_DDS_DOMAINS is empty; give e.g. 160-170,176-199");
  return ids;
}

class DdsDomain {
 public:
  /// Takes a free domain of the pool. Throws std::runtime_error when every one is held.
  DdsDomain() {
    const char* pool_env = std::getenv("TLQR_TEST_DDS_DOMAINS");
    const std::vector<int> pool = ParseDomainPool(pool_env && *pool_env ? pool_env : kDefaultDdsDomains);
    const std::string dir = LockDir();
    ::mkdir(dir.c_str(), 0777);  // may exist; an open below fails if it cannot be made
    const std::size_t first = static_cast<std::size_t>(::getpid()) % pool.size();
    std::string last_error;
    for (std::size_t i = 0; i < pool.size(); ++i) {
      const int id = pool[(first + i) % pool.size()];
      const std::string path = dir + "/" + std::to_string(id) + ".lock";
      const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0666);
      if (fd < 0) {
        last_error = path + ": " + std::strerror(errno);
        continue;
      }
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        fd_ = fd;
        id_ = id;
        return;
      }
      ::close(fd);
    }
    throw std::runtime_error("no free DDS test domain in TLQR_TEST_DDS_DOMAINS (" +
                             std::to_string(pool.size()) + " ids, all held by other tests" +
                             (last_error.empty() ? "" : "; " + last_error) +
                             "): run fewer tests at once (ctest -j) or give a larger pool");
  }
  ~DdsDomain() {
    if (fd_ >= 0) ::close(fd_);
  }
  DdsDomain(const DdsDomain&) = delete;
  DdsDomain& operator=(const DdsDomain&) = delete;

  int id() const { return id_; }

 private:
  static std::string LockDir() {
    if (const char* d = std::getenv("TLQR_TEST_DDS_LOCK_DIR"); d && *d) return d;
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp && *tmp ? tmp : "/tmp") + "/tlqr-dds-domains";
  }

  int fd_ = -1;
  int id_ = -1;
};

}  // namespace tlqr::testing
