#pragma once
/// @file codec.hpp
/// The front <-> solver-worker wire format: length-prefixed frames over a stream socket,
/// each a binary encoding of a Request or a Plan, generated from their field lists
/// (Request::VisitFields, Plan::VisitFields: new fields travel without changes here). Same
/// machine, same build: native byte order.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "tlqr/planner/planner.hpp"
#include "tlqr/types/plan.hpp"
#include "tlqr/types/request.hpp"

namespace tlqr::server {

/// A frame that cannot be decoded (truncated, oversized, wrong kind).
class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest frame accepted (a K=5000 plan with covariance is ~5 MB).
inline constexpr std::uint32_t kMaxFrameBytes = 64u << 20;

std::string EncodeRequest(const Request& request);
/// A 128-bit hash (16 bytes) of EncodeRequest(request), computed without building it:
/// equal requests, equal digests; the idempotency cache compares these.
std::string RequestDigest(const Request& request);
/// @throws CodecError
Request DecodeRequest(std::string_view bytes);

std::string EncodePlan(const Plan& plan);
/// @throws CodecError
Plan DecodePlan(std::string_view bytes);

/// A job for a solver: the request and its absolute deadline on the system-wide monotonic
/// clock (steady_clock is CLOCK_MONOTONIC on Linux, shared by all processes).
struct SolveJob {
  /// The request as given, when `valid` is not set: the solver validates it (the monitor's
  /// replans). Unused when `valid` is set.
  Request request;
  std::chrono::steady_clock::time_point deadline;
  /// The request validated once, at intake, with its problem built: no solver checks it
  /// again (a worker process rebuilds only the problem: TrustValidated()).
  std::shared_ptr<const ValidRequest> valid = {};
  /// Set when an in-process solver thread handed the job on to a worker (it needs Ipopt):
  /// what that thread's planner solved already, so the worker continues from there.
  std::shared_ptr<const HandOver> hand_over = {};

  const Request& get() const { return valid ? valid->request() : request; }
};
std::string EncodeJob(const SolveJob& job);
SolveJob DecodeJob(std::string_view bytes);

/// Writes one frame (4-byte length + payload), retrying on EINTR and short writes.
/// @throws std::system_error when the peer is gone.
void WriteFrame(int fd, std::string_view payload);

enum class ReadStatus { kOk, kClosed, kTimeout };

/// Reads one frame; waits at most until `deadline` (nullopt = forever).
/// @throws std::system_error on socket errors, CodecError on an oversized frame.
ReadStatus ReadFrame(int fd, std::string& payload,
                     std::optional<std::chrono::steady_clock::time_point> deadline);

}  // namespace tlqr::server
