// The front <-> worker wire format (server/codec.hpp).
#include <gtest/gtest.h>

#include <cstring>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "field_texts.hpp"
#include "tlqr/server/codec.hpp"
#include "rng.hpp"

namespace tlqr::server {
namespace {

Request SomeRequest() {
  Request r;
  r.model = "car";
  r.model_params = {{"wheelbase", 0.4}};
  r.start = {-1.5, 0.5, 0};
  r.goal = {-0.5, 1, 0};
  r.horizon = 2;
  r.dt = 0.7;
  r.weights.Qf = Numbers{100, 100, 100};
  r.obstacles = {{{-1, 0.75}, 0.1}};
  r.replan_threshold = 0.2;
  r.warm_start = WarmStart{{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, {{0.1, 0.2}, {0.3, 0.4}}, std::nullopt};
  r.max_iterations = 9;
  return r;
}

TEST(Codec, RequestRoundTripsToTheSameBytes) {
  const std::string bytes = EncodeRequest(SomeRequest());
  const Request back = DecodeRequest(bytes);
  EXPECT_EQ(EncodeRequest(back), bytes);
  EXPECT_EQ(back.obstacles[0].center, (Numbers{-1, 0.75}));
  EXPECT_EQ(back.warm_start->controls[1], (Numbers{0.3, 0.4}));
  EXPECT_FALSE(back.warm_start->multipliers.has_value());
  EXPECT_EQ(back.max_iterations, 9);
  EXPECT_FALSE(back.noise_eps.has_value());
}

TEST(Codec, DifferentRequestsEncodeDifferently) {
  Request a = SomeRequest(), b = SomeRequest();
  b.goal[1] = 1.0000000001;
  EXPECT_NE(EncodeRequest(a), EncodeRequest(b));
}

TEST(Codec, PlanAndJobRoundTrip) {
  testing::Rng rng(1);
  Plan p;
  p.status = Status::kMaxIterations;
  p.message = "max_iterations: raise it";
  p.nx = 3;
  p.nu = 2;
  p.horizon = 2;
  p.nominal.states = rng.Matrix(3, 3);
  p.nominal.controls = rng.Matrix(2, 2);
  p.gains = {rng.Matrix(2, 3), rng.Matrix(2, 3)};
  p.covariance = std::vector<Eigen::MatrixXd>(3, Eigen::MatrixXd::Identity(3, 3));
  p.details.raw_code = -1;
  const Plan q = DecodePlan(EncodePlan(p));
  EXPECT_EQ(q.status, Status::kMaxIterations);
  EXPECT_EQ(q.message, p.message);
  EXPECT_EQ(q.nominal.states, p.nominal.states);
  EXPECT_EQ(q.gains[1], p.gains[1]);
  EXPECT_EQ(q.covariance->size(), 3u);
  EXPECT_EQ(q.details.raw_code, -1);

  const SolveJob job{SomeRequest(), std::chrono::steady_clock::now()};
  const SolveJob back = DecodeJob(EncodeJob(job));
  EXPECT_EQ(back.deadline, job.deadline);
  EXPECT_EQ(EncodeRequest(back.request), EncodeRequest(job.request));
}

TEST(Codec, AJobCarriesItsValidationAndAHandOver) {
  Request r = SomeRequest();
  r.warm_start.reset();
  std::shared_ptr<const ValidRequest> valid;
  ASSERT_TRUE(ValidateRequest(r, valid).ok());
  auto hand_over = std::make_shared<HandOver>();
  hand_over->starts.resize(2);
  hand_over->starts[0].tried = true;
  hand_over->starts[0].backend = "riccati";
  hand_over->starts[0].status = Status::kMaxIterations;
  hand_over->starts[0].controls = Eigen::MatrixXd::Constant(2, 2, 0.25);
  hand_over->starts[0].solve_time_ms = 1.5;
  SolveJob job{{}, std::chrono::steady_clock::now(), valid, hand_over};
  const SolveJob back = DecodeJob(EncodeJob(job));
  ASSERT_TRUE(back.valid) << "validated at the front: the worker does not check it again";
  EXPECT_EQ(EncodeRequest(back.get()), EncodeRequest(r));
  EXPECT_EQ(back.valid->request().horizon, 2);
  ASSERT_TRUE(back.hand_over);
  ASSERT_EQ(back.hand_over->starts.size(), 2u);
  EXPECT_TRUE(back.hand_over->starts[0].tried);
  EXPECT_FALSE(back.hand_over->starts[1].tried);
  EXPECT_EQ(back.hand_over->starts[0].status, Status::kMaxIterations);
  EXPECT_EQ(back.hand_over->starts[0].controls, hand_over->starts[0].controls);
  EXPECT_EQ(back.hand_over->starts[0].solve_time_ms, 1.5);
  // Without them, a job stays a plain request that the worker validates.
  const SolveJob plain = DecodeJob(EncodeJob(SolveJob{r, job.deadline}));
  EXPECT_FALSE(plain.valid);
  EXPECT_FALSE(plain.hand_over);
}

TEST(Codec, EveryPlanFieldSurvivesTheWorkerFrame) {
  const Plan p = testing::DistinctPlan();
  ASSERT_EQ(testing::EveryFieldIsSet(p), "");
  const Plan q = DecodePlan(EncodePlan(p));
  EXPECT_EQ(testing::DifferentFields(p, q), "");
  EXPECT_EQ(q.status, Status::kOk);
  EXPECT_EQ(q.details.start_index, 13);
  EXPECT_EQ(q.details.solver, "solver-9");
  EXPECT_EQ(q.start_step, 19);
  EXPECT_EQ(q.replan_reason, "reason-20");
  EXPECT_EQ(q.nominal.controls(1, 3), p.nominal.controls(1, 3));
  EXPECT_EQ((*q.covariance)[4](2, 1), (*p.covariance)[4](2, 1));
  const Plan refused = Plan::Failure(Status::kBusy, "queue full");
  EXPECT_EQ(testing::DifferentFields(refused, DecodePlan(EncodePlan(refused))), "");
}

TEST(Codec, AFrameWithAStatusOutOfRangeIsRefused) {
  std::string frame = EncodePlan(Plan::Failure(Status::kBusy, "x"));
  const std::int64_t bad = 99;
  std::memcpy(&frame[1], &bad, 8);  // the tag, then the status
  EXPECT_THROW(DecodePlan(frame), CodecError);
}

TEST(Codec, TruncatedOrForeignFramesAreRefused) {
  const std::string plan = EncodePlan(Plan::Failure(Status::kBusy, "x"));
  EXPECT_THROW(DecodePlan(plan.substr(0, plan.size() - 1)), CodecError);
  EXPECT_THROW(DecodePlan(plan + "z"), CodecError);
  EXPECT_THROW(DecodeJob(plan), CodecError);
  std::string huge = EncodeRequest(SomeRequest());
  huge[0] = '\xff';  // first field (model) claims an absurd length
  EXPECT_THROW(DecodeRequest(huge), CodecError);
}

TEST(Codec, AGainScheduleHeaderThatDoesNotFitTheFrameIsRefused) {
  testing::Rng rng(2);
  Plan p = Plan::Failure(Status::kOk, "");
  p.nx = 3;
  p.nu = 2;
  p.horizon = 2;
  p.gains = {rng.Matrix(2, 3), rng.Matrix(2, 3)};
  const std::string frame = EncodePlan(p);
  ASSERT_EQ(DecodePlan(frame).gains, p.gains);
  // The schedule's header: count 2, rows 2, cols 3 (8 bytes each), then its 12 numbers.
  std::string header(24, '\0');
  const std::uint64_t count = 2;
  const std::int64_t rows = 2, cols = 3;
  std::memcpy(&header[0], &count, 8);
  std::memcpy(&header[8], &rows, 8);
  std::memcpy(&header[16], &cols, 8);
  const size_t at = frame.find(header);
  ASSERT_NE(at, std::string::npos);
  std::string more = frame, empty_rows = frame;
  const std::uint64_t absurd = std::uint64_t{1} << 40;
  std::memcpy(&more[at], &absurd, 8);  // more matrices than the frame holds
  EXPECT_THROW(DecodePlan(more), CodecError);
  const std::int64_t zero = 0;
  std::memcpy(&empty_rows[at + 8], &zero, 8);  // 2 matrices of 0 x 3
  EXPECT_THROW(DecodePlan(empty_rows), CodecError);
}

TEST(Codec, FramesCrossASocketPair) {
  int sv[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  const std::string big(3 << 20, 'a');  // larger than a socket buffer: needs partial writes
  std::thread writer([&] {
    WriteFrame(sv[0], "hello");
    WriteFrame(sv[0], big);
    close(sv[0]);
  });
  std::string got;
  EXPECT_EQ(ReadFrame(sv[1], got, std::nullopt), ReadStatus::kOk);
  EXPECT_EQ(got, "hello");
  EXPECT_EQ(ReadFrame(sv[1], got, std::nullopt), ReadStatus::kOk);
  EXPECT_EQ(got.size(), big.size());
  EXPECT_EQ(ReadFrame(sv[1], got, std::nullopt), ReadStatus::kClosed);
  writer.join();
  close(sv[1]);
}

TEST(Codec, ReadTimesOutWhenNothingComes) {
  int sv[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  std::string got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(30);
  EXPECT_EQ(ReadFrame(sv[1], got, deadline), ReadStatus::kTimeout);
  close(sv[0]);
  close(sv[1]);
}

}  // namespace
}  // namespace tlqr::server

namespace tlqr::server {
namespace {

// The idempotency cache compares digests instead of whole encodings.
TEST(RequestDigest, EqualRequestsEqualDigestsAndAnyChangeChangesIt) {
  Request a;
  a.model = "car";
  a.start = {-1.5, 0.5, 0};
  a.goal = {-0.5, 1, 0};
  a.horizon = 20;
  const std::string d = RequestDigest(a);
  EXPECT_EQ(d.size(), 16u);
  Request b = a;
  EXPECT_EQ(RequestDigest(b), d);
  std::vector<std::string> seen{d};
  auto differs = [&](const char* what, auto change) {
    Request c = a;
    change(c);
    const std::string dc = RequestDigest(c);
    for (const auto& s : seen) EXPECT_NE(dc, s) << what;
    seen.push_back(dc);
  };
  differs("start", [](Request& r) { r.start[2] = 1e-300; });
  differs("horizon", [](Request& r) { r.horizon = 21; });
  differs("model", [](Request& r) { r.model = "cat"; });
  differs("solver", [](Request& r) { r.solver = "ipopt"; });
  differs("deadline", [](Request& r) { r.deadline_ms = 5; });
  differs("an extra zero", [](Request& r) { r.start.push_back(0); });
  differs("warm start", [](Request& r) { r.warm_start = WarmStart{}; });
  // A long request (many whole words and a tail) against its one-number change.
  Request big = a;
  big.start.assign(100001, 0.25);
  Request big2 = big;
  big2.start[77777] = 0.2500000000000001;
  EXPECT_NE(RequestDigest(big), RequestDigest(big2));
  EXPECT_EQ(RequestDigest(big), RequestDigest(Request(big)));
}

}  // namespace
}  // namespace tlqr::server
