// tlqr_test_domain: runs a test command with DDS domains of the test pool held for its whole
// life (the same flock pool as dds_domain.hpp, docs/development.md "Tests"), so that shell
// tests never use hand-numbered domains and two ctest runs (two build trees) never collide.
//
//   tlqr_test_domain [--count N] [--] COMMAND [ARG...]
//
// Takes N (default 1) free domains, replaces each argument "@DOMAIN@" by the first id and
// "@DOMAIN2@" ... "@DOMAIN<N>@" by the others (also inside a longer argument), sets
// TLQR_DOMAIN (and TLQR_DOMAIN2 ...) in the environment, and executes COMMAND in its own
// place: the lock files stay open across exec, so the locks live exactly as long as the
// command and the children it leaves behind. Exit 2 on a usage error, 75 when the pool is
// exhausted, 127 when COMMAND cannot be executed.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "dds_domain.hpp"

namespace {
std::string ReplaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  int count = 1;
  int i = 1;
  for (; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--count" && i + 1 < argc) {
      count = std::atoi(argv[++i]);
      if (count < 1 || count > 8) {
        std::fprintf(stderr, "tlqr_test_domain: --count %s: give 1 to 8 domains\n", argv[i]);
        return 2;
      }
    } else if (a == "--") {
      ++i;
      break;
    } else {
      break;
    }
  }
  if (i >= argc) {
    std::fprintf(stderr, "usage: tlqr_test_domain [--count N] [--] COMMAND [ARG...]\n");
    return 2;
  }
  std::vector<std::unique_ptr<tlqr::testing::DdsDomain>> held;  // never destroyed: exec keeps the fds
  std::vector<std::string> ids;
  try {
    for (int k = 0; k < count; ++k) {
      held.push_back(std::make_unique<tlqr::testing::DdsDomain>());
      ids.push_back(std::to_string(held.back()->id()));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tlqr_test_domain: %s\n", e.what());
    return 75;
  }
  std::vector<std::string> args;
  for (int k = i; k < argc; ++k) {
    std::string a = argv[k];
    for (int n = count; n >= 2; --n) a = ReplaceAll(a, "@DOMAIN" + std::to_string(n) + "@", ids[n - 1]);
    args.push_back(ReplaceAll(a, "@DOMAIN@", ids[0]));
  }
  for (int n = 1; n <= count; ++n) {
    const std::string name = n == 1 ? "TLQR_DOMAIN" : "TLQR_DOMAIN" + std::to_string(n);
    ::setenv(name.c_str(), ids[n - 1].c_str(), 1);
  }
  std::vector<char*> exec_argv;
  for (auto& a : args) exec_argv.push_back(a.data());
  exec_argv.push_back(nullptr);
  ::execvp(exec_argv[0], exec_argv.data());
  std::fprintf(stderr, "tlqr_test_domain: cannot execute %s: %s\n", exec_argv[0], std::strerror(errno));
  return 127;
}
