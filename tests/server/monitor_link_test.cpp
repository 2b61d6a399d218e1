// The monitor link (server/monitor_link.hpp): which clients' reports this server's monitor
// handles.
#include "tlqr/server/monitor_link.hpp"

#include <gtest/gtest.h>

namespace tlqr::server {
namespace {

TEST(MonitorLink, AServerHandlesTheReportsOfTheClientsItOwns) {
  ServerConfig config;
  config.server_id = "a";
  std::vector<std::pair<std::string, std::string>> asked;
  OwnerOf owner = [&](const std::string& client, const std::string& sticky) {
    asked.emplace_back(client, sticky);
    return client == "mine" ? std::string("a") : std::string("b");
  };
  dds::PlanMessage current;
  current.client_id = "mine";
  current.server_id = "b";  // the server of its latest plan: the sticky owner
  EXPECT_TRUE(MonitorOwns(config, owner, current));
  ASSERT_EQ(asked.size(), 1u);
  EXPECT_EQ(asked[0], std::make_pair(std::string("mine"), std::string("b")));
  current.client_id = "theirs";
  EXPECT_FALSE(MonitorOwns(config, owner, current));
  config.monitor_only = true;  // a monitor-only server handles every client
  EXPECT_TRUE(MonitorOwns(config, owner, current));
}

}  // namespace
}  // namespace tlqr::server
