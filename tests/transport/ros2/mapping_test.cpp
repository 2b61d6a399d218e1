// The ROS 2 mapping (transport/ros2, docs/ros2.md): names, the request's defaults, the tube's
// ellipses.
#include <gtest/gtest.h>

#include <cmath>

#include "tlqr/ros2/mapping.hpp"
#include "tlqr/ros2/names.hpp"

namespace tlqr::ros2 {
namespace {

TEST(Ros2Names, TopicsAndServicesGetRmwCycloneddsPrefixesUnderTheNamespace) {
  const Names n("/fleet/tlqr");
  EXPECT_EQ(n.Topic("path"), "rt/fleet/tlqr/path");
  EXPECT_EQ(n.ServiceRequest("plan"), "rq/fleet/tlqr/planRequest");
  EXPECT_EQ(n.ServiceReply("plan"), "rr/fleet/tlqr/planReply");
  EXPECT_EQ(Names("/").Topic("path"), "rt/path");
  EXPECT_EQ(Names("/").Ros("plan"), "/plan");
}

TEST(Ros2Names, NamespacesAreChecked) {
  EXPECT_FALSE(NamespaceProblem("/tlqr"));
  EXPECT_FALSE(NamespaceProblem("/"));
  EXPECT_FALSE(NamespaceProblem("/a_1/b"));
  EXPECT_TRUE(NamespaceProblem(""));
  EXPECT_TRUE(NamespaceProblem("tlqr"));
  EXPECT_TRUE(NamespaceProblem("/tlqr/"));
  EXPECT_TRUE(NamespaceProblem("/a//b"));
  EXPECT_TRUE(NamespaceProblem("/a-b"));
  EXPECT_TRUE(NamespaceProblem("/1a"));
}

TEST(Ros2Mapping, ZeroAndEmptyFieldsAreLeftOutAndTheIdsComeFromTheHeader) {
  tlqr_msgs_srv_dds__Plan_Request_ s{};
  s.request_header_guid = 0xabcdefull;
  s.request_header_seq = 42;
  char empty[] = "", model[] = "unicycle";
  s.request.client_id = s.request.request_id = s.request.replan_metric = s.request.solver = empty;
  s.request.initial_guess = s.request.angle_error = s.request.integrator = empty;
  s.request.model = model;
  s.request.horizon = 7;
  const PlanCall call = FromPlanRequest(s);
  EXPECT_TRUE(call.refused.empty()) << call.refused;
  EXPECT_EQ(call.message.client_id, "ros2-0000000000abcdef");
  EXPECT_EQ(call.message.request_id, "42");
  const Request& r = call.message.request;
  EXPECT_EQ(r.model, "unicycle");
  EXPECT_EQ(r.horizon, 7);
  EXPECT_FALSE(r.dt);
  EXPECT_FALSE(r.replan_threshold);
  EXPECT_FALSE(r.deadline_ms);
  EXPECT_FALSE(r.noise_eps);
  EXPECT_FALSE(r.max_iterations);
  EXPECT_FALSE(r.bounds.u_min);
  EXPECT_FALSE(r.weights.Q);
  EXPECT_EQ(r.solver, "auto");
  EXPECT_EQ(r.starts, 1);
  EXPECT_FALSE(r.search_ms);
  EXPECT_FALSE(r.integrator);
  char rk4[] = "rk4";
  s.request.integrator = rk4;
  s.request.search_ms = 12.5;
  EXPECT_EQ(FromPlanRequest(s).message.request.integrator, std::optional<std::string>("rk4"));
  EXPECT_EQ(FromPlanRequest(s).message.request.search_ms, std::optional<double>(12.5));
  s.request.integrator = empty;
  s.request.search_ms = 0;
  s.request.dt = {1, 500000000};
  EXPECT_DOUBLE_EQ(*FromPlanRequest(s).message.request.dt, 1.5);
  s.request.dt = {0, 1000000000};
  EXPECT_NE(FromPlanRequest(s).refused.find("dt.nanosec"), std::string::npos);
}

TEST(Ros2Mapping, TheTwoSigmaEllipseOfADiagonalAndOfARotatedCovariance) {
  Ellipse e = TwoSigmaEllipse(4.0, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(e.semi_major, 4.0);  // 2 sigma, sigma = 2
  EXPECT_DOUBLE_EQ(e.semi_minor, 2.0);
  EXPECT_DOUBLE_EQ(e.angle, 0.0);
  // Rotated by 45 degrees: R diag(4, 1) R' = [[2.5, 1.5], [1.5, 2.5]].
  e = TwoSigmaEllipse(2.5, 1.5, 2.5);
  EXPECT_NEAR(e.semi_major, 4.0, 1e-12);
  EXPECT_NEAR(e.semi_minor, 2.0, 1e-12);
  EXPECT_NEAR(e.angle, M_PI / 4, 1e-12);
}

}  // namespace
}  // namespace tlqr::ros2
