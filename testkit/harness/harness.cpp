#include "harness.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "tlqr/dds/endpoint.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/qos.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/dds/waitset.hpp"
#include "tlqr/problem/problem.hpp"

namespace tlqr::reliability {

std::string Env(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

std::vector<std::string> TestEnv::ServerArgv(const std::vector<std::string>& extra) const {
  std::vector<std::string> argv{server, "--domain", std::to_string(domain)};
  if (!dds_config.empty()) {
    argv.push_back("--dds-config");
    argv.push_back(dds_config);
  }
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

Request PaperRequest() {
  Request r = testing::PaperRequest();
  r.obstacles = {Obstacle{{-1.0, 0.75}, 0.1}};
  r.deadline_ms = 5000;
  return r;
}

std::string CheckPlan(const Request& r, const dds::PlanMessage& m) {
  std::ostringstream err;
  const Plan& p = m.plan;
  if (p.status != Status::kOk) return "status " + std::string(ToString(p.status)) + ": " + p.message;
  const PlanningProblem prob = BuildProblem(r);
  if (p.nominal.states.rows() != prob.nx() || p.nominal.states.cols() != prob.K + 1 ||
      p.nominal.controls.rows() != prob.nu() || p.nominal.controls.cols() != prob.K ||
      static_cast<int>(p.gains.size()) != prob.K) {
    return "dimensions differ from the request";
  }
  if ((p.nominal.states.col(0) - prob.x0).norm() > 1e-12) return "first state is not the start";
  Eigen::VectorXd next(prob.nx());
  for (int t = 0; t < prob.K; ++t) {
    prob.model->Step(prob.dt, p.nominal.states.col(t), p.nominal.controls.col(t), next);
    const double d = (p.nominal.states.col(t + 1) - next).cwiseAbs().maxCoeff();
    if (!(d <= 1e-6)) {
      err << "dynamics residual " << d << " at step " << t;
      return err.str();
    }
    const auto u = p.nominal.controls.col(t);
    if (!((u.array() >= prob.u_min.array() - 1e-7).all() && (u.array() <= prob.u_max.array() + 1e-7).all())) {
      err << "control bounds violated at step " << t;
      return err.str();
    }
  }
  if (!std::isfinite(p.cost)) return "cost is not finite";
  return "";
}

struct PlanSpy::Impl {
  dds::Topic<tlqr_idl_Plan> topic;
  dds::Reader<tlqr_idl_Plan> reader;
  dds::GuardCondition stop;
  mutable std::mutex mutex;
  std::vector<Seen> seen;
  std::thread thread;

  Impl(const dds::Participant& p, const std::vector<std::string>& partitions)
      : topic(p), reader(p, topic, dds::qos::PlanReader().Partitions(partitions)), stop(p) {
    thread = std::thread([this, &p] {
      dds::WaitSet ws(p);
      ws.Attach(reader.read_condition(), 1);
      ws.Attach(stop.get(), 2);
      while (!stop.triggered()) {
        ws.WaitForever();
        reader.Take([this](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
          Seen x{s.client_id ? s.client_id : "", s.request_id ? s.request_id : "",
                 s.plan_id ? s.plan_id : "", s.revision, dds::FromIdl(s.status),
                 s.message ? s.message : ""};
          std::lock_guard lock(mutex);
          seen.push_back(std::move(x));
        });
      }
    });
  }
  ~Impl() {
    stop.Trigger();
    thread.join();
  }
};

PlanSpy::PlanSpy(const dds::Participant& participant, const std::vector<std::string>& partitions)
    : impl_(new Impl(participant, partitions)) {}
PlanSpy::~PlanSpy() { delete impl_; }
std::vector<PlanSpy::Seen> PlanSpy::seen() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->seen;
}
int PlanSpy::matched_writers() const { return impl_->reader.MatchedWriters(); }

}  // namespace tlqr::reliability
