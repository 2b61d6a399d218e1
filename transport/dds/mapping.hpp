#pragma once
/// @file mapping.hpp
/// Value types (messages.hpp, Request, Plan) <-> IDL samples (idl/tlqr.idl).
///
/// Writing: a *Sample object builds the IDL struct pointing into the value's own storage
/// (strings and number sequences are not copied), so the value must stay alive and unchanged
/// while the sample is used; samples are neither copyable nor movable.
/// Reading: To*() copies a received (loaned) sample into a value.

#include <deque>
#include <vector>

#include "tlqr/protocol/messages.hpp"
#include "tlqr.h"

namespace tlqr::dds {

/// Side storage of a sample under construction (arrays the IDL struct points into).
class SampleStorage {
 public:
  template <class T>
  T* Keep(std::vector<T> items);

 private:
  std::deque<std::vector<tlqr_idl_Doubles>> rows_;
  std::deque<std::vector<tlqr_idl_ModelParam>> params_;
  std::deque<std::vector<tlqr_idl_Obstacle>> obstacles_;
  std::deque<std::vector<double>> numbers_;
  std::deque<std::vector<char*>> strings_;
};

class RequestSample {
 public:
  explicit RequestSample(const RequestMessage& message);
  RequestSample(const RequestSample&) = delete;
  RequestSample& operator=(const RequestSample&) = delete;
  const tlqr_idl_PlanRequest& get() const { return sample_; }

 private:
  SampleStorage storage_;
  tlqr_idl_PlanRequest sample_{};
};

class PlanSample {
 public:
  explicit PlanSample(const PlanMessage& message);
  PlanSample(const PlanSample&) = delete;
  PlanSample& operator=(const PlanSample&) = delete;
  const tlqr_idl_Plan& get() const { return sample_; }

 private:
  SampleStorage storage_;
  tlqr_idl_Plan sample_{};
};

class TrackingSample {
 public:
  explicit TrackingSample(const TrackingReport& report);
  TrackingSample(const TrackingSample&) = delete;
  TrackingSample& operator=(const TrackingSample&) = delete;
  const tlqr_idl_TrackingReport& get() const { return sample_; }

 private:
  tlqr_idl_TrackingReport sample_{};
};

class ReplanEventSample {
 public:
  explicit ReplanEventSample(const ReplanEvent& event);
  ReplanEventSample(const ReplanEventSample&) = delete;
  ReplanEventSample& operator=(const ReplanEventSample&) = delete;
  const tlqr_idl_ReplanEvent& get() const { return sample_; }

 private:
  tlqr_idl_ReplanEvent sample_{};
};

class ServerStatusSample {
 public:
  explicit ServerStatusSample(const ServerStatus& status);
  ServerStatusSample(const ServerStatusSample&) = delete;
  ServerStatusSample& operator=(const ServerStatusSample&) = delete;
  const tlqr_idl_ServerStatus& get() const { return sample_; }

 private:
  tlqr_idl_ServerStatus sample_{};
};

/// @throws std::invalid_argument when the sample is not self-consistent (e.g. a sequence
///         whose length does not match the dimensions it states); what() names the field.
RequestMessage ToRequestMessage(const tlqr_idl_PlanRequest& sample);
PlanMessage ToPlanMessage(const tlqr_idl_Plan& sample);
TrackingReport ToTrackingReport(const tlqr_idl_TrackingReport& sample);
ReplanEvent ToReplanEvent(const tlqr_idl_ReplanEvent& sample);
ServerStatus ToServerStatus(const tlqr_idl_ServerStatus& sample);

tlqr_idl_PlanStatus ToIdl(Status status);
Status FromIdl(tlqr_idl_PlanStatus status);

}  // namespace tlqr::dds
