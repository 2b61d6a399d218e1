#include "server.hpp"

#include <spdlog/spdlog.h>

#include <unistd.h>

#include <set>
#include <stdexcept>

#include "codec.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/plan_writers.hpp"
#include "tlqr/dds/server_directory.hpp"
#include "tlqr/dds/topics.hpp"
#include "monitor.hpp"
#include "plan_store.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/types/limits.hpp"
#include "tlqr/types/validate.hpp"
#include "request_cache.hpp"
#include "ros2_door.hpp"
#include "tlqr/runtime/version.hpp"

namespace tlqr::server {

namespace {
using Clock = std::chrono::steady_clock;
constexpr dds_attach_t kStop = 2, kPlans = 3, kStatus = 4, kDeferred = 5;

/// True on a thread that holds Impl::intake (see there).
thread_local bool t_in_intake = false;

/// How a reply touches the idempotency cache.
enum class Keep {
  kCache,   ///< the answer to this request: a retry gets it again
  kForget,  ///< transient (busy, internal error): a retry is handled anew
  kBypass,  ///< not about the cached request (an id reused with other content)
};

/// A request refused before it reaches a solver.
struct Rejection : std::runtime_error {
  Rejection(Status s, const std::string& message, Keep k = Keep::kCache)
      : std::runtime_error(message), status(s), keep(k) {}
  Status status;
  Keep keep;
};
}  // namespace

struct Server::Impl {
  ServerConfig config;
  std::unique_ptr<WorkerPool> pool;  // before DDS: workers are spawned without DDS sockets
  dds::Participant participant;
  dds::Topic<tlqr_idl_PlanRequest> request_topic;
  dds::Topic<tlqr_idl_Plan> plan_topic;
  dds::Topic<tlqr_idl_ServerStatus> status_topic;
  std::optional<dds::Reader<tlqr_idl_PlanRequest>> requests;
  dds::PlanWriters plans;  // one, or one per client partition (config.client_partitions)
  dds::Writer<tlqr_idl_ServerStatus> status;
  dds::Reader<tlqr_idl_Plan> plan_reader;  // every server's plans: the PlanStore
  dds::ServerDirectory directory;          // the live servers
  dds::GuardCondition stop;
  // Requests are taken on Cyclone's delivering thread (a request listener: no wake-up of a
  // thread of ours before the solver's). Intake (taking plans, statuses and requests, and
  // judging them) runs under `intake`, there or on the main thread, never both at once, and
  // in that order, so a retry's reply and a client's sticky owner are known before its
  // request is judged. Plans are never written under `intake`: a write can wait for
  // acknowledgements that Cyclone's receive thread, waiting for `intake`, would have to
  // process. Those writes (refusals, repeated replies, takeovers) are deferred to the main
  // thread; solved replies are written by the solver threads.
  std::mutex intake;
  std::mutex deferred_mutex;
  std::vector<std::pair<std::shared_ptr<const dds::PlanMessage>, const char*>> deferred;
  dds::GuardCondition deferred_ready;
  RequestCache cache;
  PlanStore store;
  std::mutex written_mutex;
  std::map<std::string, Clock::time_point> written;  // clients this server's writer holds
  std::set<std::pair<std::string, std::string>> adopted;  // (client, plan@revision) republished
  std::uint64_t last_solves = 0;
  Clock::time_point last_status_time = Clock::now();
  // This process's own loop stalled longer than a lease (frozen, SIGSTOP, swapped out): its
  // view of the live set is stale (every peer looks gone) until fresh statuses are read, so
  // no takeover before this time.
  Clock::time_point last_pass = Clock::now();
  Clock::time_point adopt_after{};
  double solves_per_s = 0;
  std::unique_ptr<ReplanMonitor> monitor;
  std::unique_ptr<Ros2Door> ros2;  // [ros2] enabled (docs/ros2.md)
  std::atomic<bool> draining{false};
  std::atomic<std::uint64_t> plan_seq{0}, requests_total{0}, replies_total{0}, busy_total{0},
      ignored_total{0}, dropped_total{0}, unknown_target_total{0}, absorbed_total{0};
  // Requests addressed to a server that is not live in this server's view (a mistyped or
  // stale target, a server that died or is monitor-only), by (client id, request id): held
  // for one lease, since the target may be a server whose status has not reached this one
  // yet, then answered by the client's owner (docs/protocol.md "Routing"). Under `intake`.
  struct Held {
    std::shared_ptr<const dds::RequestMessage> request;
    Clock::time_point since;  ///< the first copy's arrival
  };
  std::map<std::pair<std::string, std::string>, Held> held;
  static constexpr std::size_t kMaxHeld = 1024;

  static ServerConfig WithPoolReserve(ServerConfig c) {
    c.pool.heap_reserve_bytes = c.heap_reserve_bytes;
    return c;
  }

  explicit Impl(ServerConfig c)
      : config(WithPoolReserve(std::move(c))),
        pool(std::make_unique<WorkerPool>(config.pool)),
        participant(config.dds),
        request_topic(participant), plan_topic(participant), status_topic(participant),
        plans(participant, plan_topic, dds::qos::PlanWriter(), config.client_partitions, kMaxIdLength),
        status(participant, status_topic, dds::qos::ServerStatus(config.lease)),
        plan_reader(participant, plan_topic,
                    dds::qos::PeerPlanReader().Partitions(dds::PlanReaderPartitions(""))),
        directory(participant),
        stop(participant),
        deferred_ready(participant),
        cache(config.cache_entries, config.cache_bytes, config.refusal_holdoff) {
    if (config.monitor.enabled || config.monitor_only) {
      MonitorConfig monitor_config = config.monitor;
      monitor_config.client_partitions = config.client_partitions;
      monitor = std::make_unique<ReplanMonitor>(
          participant, monitor_config,
          [this](SolveJob job, WorkerPool::Done done) { return pool->Submit(std::move(job), std::move(done)); },
          [this] { return pool->solves(); }, config.server_id,
          [this](const dds::PlanMessage& current) {
            return config.monitor_only || Owner(current.client_id, current.server_id) == config.server_id;
          },
          [this](const dds::PlanMessage& revision) {
            store.Add(revision, Clock::now());
            if (ros2) ros2->OnPlan(std::make_shared<const dds::PlanMessage>(revision));
          });
    }
    if (!config.monitor_only) requests.emplace(participant, request_topic, dds::qos::RequestReader());
    if (config.ros2.enabled && !config.monitor_only) {
      ros2 = std::make_unique<Ros2Door>(
          participant, config.ros2, config.server_id,
          [this](std::shared_ptr<const dds::RequestMessage> m) { return SubmitForeign(std::move(m)); },
          [this](const dds::TrackingReport& r, const std::string& sender) {
            if (monitor) monitor->Report(r, sender);
          });
    }
    spdlog::info("tlqr_server {} ({}): domain {}, dds config {}, {} workers, monitor {}, plans in {}",
                 config.server_id, config.monitor_only ? "monitor only" : "planning service",
                 participant.domain(), participant.config_source(), pool->workers(),
                 monitor ? "on" : "off",
                 config.client_partitions ? "each client's partition" : "the default partition");
  }

  /// A request from another door (ROS 2): judged like one read from tlqr/plan_request,
  /// untargeted (its client's owner answers), under `intake`; any thread. False when it is
  /// left to another server.
  bool SubmitForeign(std::shared_ptr<const dds::RequestMessage> m) {
    std::lock_guard lock(intake);
    t_in_intake = true;
    const bool mine = OwnerIsMe(m->client_id);
    if (mine) {
      OnRequest(std::move(m));
    } else {
      ++ignored_total;
    }
    t_in_intake = false;
    return mine;
  }

  std::string NewPlanId() { return config.server_id + "-" + std::to_string(++plan_seq); }

  /// The ownership rule of membership.hpp over the live servers, this one included while it
  /// serves (its own status may not have come back yet).
  std::string Owner(const std::string& client_id, const std::string& sticky) const {
    std::vector<std::string> live = directory.membership().Live(Clock::now());
    if (!draining && !config.monitor_only &&
        !std::binary_search(live.begin(), live.end(), config.server_id)) {
      live.insert(std::upper_bound(live.begin(), live.end(), config.server_id), config.server_id);
    }
    if (!sticky.empty() && std::binary_search(live.begin(), live.end(), sticky)) return sticky;
    return dds::RendezvousOwner(client_id, live);
  }

  /// Whether this server answers for the client's owner (empty: none live, e.g. while
  /// draining; this server then answers, busy).
  bool OwnerIsMe(const std::string& client_id) const {
    const std::string owner = Owner(client_id, store.LatestServer(client_id));
    return owner == config.server_id || owner.empty();
  }

  enum class Route {
    kMine,           ///< this server answers
    kOther,          ///< another live server answers (ignored here)
    kUnknownTarget,  ///< addressed to a server that is not live here: held (see `held`)
  };
  /// Routing: a request addressed to a live server is that server's alone; an untargeted one
  /// (an older client, or one that cannot read statuses) is answered by the owner in this
  /// server's view; one addressed to a server that is not live is held, then the owner's.
  /// A target longer than any server id can be (a refused sample) counts as none.
  Route RouteOf(const dds::RequestMessage& m) const {
    const std::string& target = m.target_server;
    if (target.empty() || target.size() > kMaxIdLength) {
      return OwnerIsMe(m.client_id) ? Route::kMine : Route::kOther;
    }
    if (target == config.server_id) return Route::kMine;
    if (directory.membership().IsLive(target, Clock::now())) return Route::kOther;
    return Route::kUnknownTarget;
  }

  /// What the reply to a request with an unknown target says besides its own message.
  std::string UnknownTargetNote(const std::string& target) const {
    return "target_server " + Quote(target) + " is not a live server; answered by '" + config.server_id +
           "', the client's owner; address requests to a live server's id, or leave target_server empty";
  }

  /// The plan writer keeps all and is reliable: a write blocks up to its max_blocking (1 s)
  /// while the data its readers have not acknowledged passes Cyclone's WhcHigh, then fails
  /// with a timeout. Under heavy loss the acknowledgements can lag for longer
  /// (reliability.burst_loss at 20 % loss: about one run in six), and a reply given up then
  /// was lost for good. So a full writer is written to again, for up to 60 s.
  void WriteAgainWhileFull(const tlqr_idl_Plan& sample, const dds::PlanMessage& m, const char* what) {
    const auto give_up = Clock::now() + std::chrono::seconds(60);
    for (int attempt = 1;; ++attempt) {
      try {
        plans.Write(sample);
        return;
      } catch (const dds::Error& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT || Clock::now() >= give_up) throw;
        spdlog::warn("{} to {}/{}: the plan writer is full (readers have not acknowledged its "
                     "data); writing again (attempt {})", what, m.client_id, m.request_id, attempt + 1);
      }
    }
  }

  static bool IsRefusal(const dds::PlanMessage& m) {
    return m.plan.revision == 0 && (m.plan.status == Status::kBusy || m.plan.status == Status::kInternalError);
  }

  /// Writes a plan and records it in this server's own store (its plan reader does not get
  /// this participant's plans back: no local delivery, wake-up and copy on the reply path).
  void Publish(const std::shared_ptr<const dds::PlanMessage>& m, const char* what = "reply") {
    if (t_in_intake) {
      {
        std::lock_guard lock(deferred_mutex);
        deferred.emplace_back(m, what);
      }
      deferred_ready.Trigger();
      return;
    }
    // A transient refusal (Reply(), Keep::kForget): the cache's hold-off for copies of its
    // request starts once it is written (or its write failed), whatever happens below.
    struct RefusalGuard {
      RequestCache* cache;
      const dds::PlanMessage* m;
      ~RefusalGuard() {
        if (cache) cache->RefusalWritten(m->client_id, m->request_id, m->plan.plan_id);
      }
    } refusal_guard{IsRefusal(*m) ? &cache : nullptr, m.get()};
    const auto now = Clock::now();
    // A reply to a sample whose ids break their limit (docs/protocol.md, Limits): no client
    // can have such an id, so nothing of it is kept: not in the store, and its plan instance
    // is unregistered once written (else the writer would keep it, ids and all, for late
    // joiners: a megabyte per distinct over-long id, for as long as the client looks active).
    const bool keep = !HasOverlongIds(*m);
    if (keep) {
      std::lock_guard lock(written_mutex);
      written[m->client_id] = now;
    }
    const dds::PlanSample sample(*m);
    WriteAgainWhileFull(sample.get(), *m, what);
    ++replies_total;
    if (!keep) {
      plans.Unregister(sample.get());
      return;
    }
    store.Add(m, now);
    if (ros2) ros2->OnPlan(m);
    spdlog::debug("{} {}/{}: {} ({}) epoch {}", what, m->client_id, m->request_id,
                  ToString(m->plan.status), m->plan.plan_id, m->target_epoch);
  }

  /// A copy of a plan that exists (a retry's cached reply, another server's reply, an
  /// orphan) republished by this server: it names this server as publisher and, for a
  /// reply, the target epoch of the request it now answers.
  std::shared_ptr<const dds::PlanMessage> Restamp(const dds::PlanMessage& existing, int epoch) const {
    auto copy = std::make_shared<dds::PlanMessage>(existing);
    copy->target_epoch = std::max(existing.target_epoch, epoch);
    copy->publisher = config.server_id;
    return copy;
  }

  /// Fencing (docs/protocol.md): the target epoch a solved reply to `m` is published at, or nullopt
  /// when the client has re-addressed the request to another server meanwhile (every
  /// server reads every request sample), so this server's answer would be a stale one.
  std::optional<int> StillMine(const dds::RequestMessage& m) const {
    const auto a = store.Address(m.client_id, m.request_id);
    if (!a || a->epoch <= m.target_epoch) return m.target_epoch;
    if (a->target == config.server_id) return a->epoch;  // moved away and back to us
    return std::nullopt;  // another server's, or an epoch known only from its answer
  }

  /// `echo`: the reply carries the request (for replanning: only requests that passed
  /// validation and were solved, so a reply's size stays bounded whatever a request holds).
  /// `note`: added to the message (a request answered for an unknown target).
  void Reply(const dds::RequestMessage& m, Plan plan, Keep keep, bool echo = false,
             int epoch = -1, const std::string& note = {}) {
    if (plan.status == Status::kBusy) ++busy_total;
    // Never a NaN or an infinity in a reply (the planner already turns them into
    // internal_error; this also covers a plan that did not come from it).
    if (const std::string field = NonFiniteField(plan); !field.empty()) {
      plan = Plan::Failure(Status::kInternalError,
                           "server: the plan's " + field + " is not finite; retry, or change the request");
      keep = keep == Keep::kBypass ? keep : Keep::kForget;
      echo = false;
    }
    if (!note.empty()) plan.message = plan.message.empty() ? note : plan.message + " (" + note + ")";
    plan.message = BoundMessage(std::move(plan.message));
    plan.plan_id = NewPlanId();
    plan.revision = 0;
    plan.start_step = 0;
    auto reply = std::make_shared<dds::PlanMessage>();
    reply->client_id = m.client_id;
    reply->request_id = m.request_id;
    reply->plan = std::move(plan);
    reply->replan_threshold = m.request.replan_threshold.value_or(config.monitor.default_threshold);
    reply->server_id = config.server_id;
    reply->solves_total = pool->solves();
    if (echo) {
      reply->request = m.request;
      reply->request.warm_start.reset();
    }
    reply->requester = m.sender;
    reply->target_epoch = epoch >= 0 ? epoch : m.target_epoch;
    reply->publisher = config.server_id;
    // A transient refusal is not the answer kept, but it answers the copies of the request
    // taken within the hold-off (request_cache.hpp; docs/protocol.md, retries).
    if (keep != Keep::kBypass &&
        !(keep == Keep::kCache ? cache.Finish(m.client_id, m.request_id, reply, true)
                               : cache.Refuse(m.client_id, m.request_id, reply->target_epoch, reply->plan.plan_id))) {
      spdlog::error("second reply to {}/{} suppressed", m.client_id, m.request_id);
      return;
    }
    // The in-process monitor learns the plan before the client can report on it (over the
    // plan topic a fast client's first report could overtake it and be ignored).
    if (monitor) monitor->Follow(reply);
    Publish(reply);
  }

  /// The one place where a request becomes a reply (now, or when its solve finishes).
  /// `note`: for the reply's message (UnknownTargetNote()).
  void OnRequest(std::shared_ptr<const dds::RequestMessage> m, const std::string& note = {}) {
    ++requests_total;
    try {
      Admit(m, note);
    } catch (const Rejection& r) {
      Reply(*m, Plan::Failure(r.status, r.what()), r.keep, false, -1, note);
    } catch (const std::exception& e) {
      Reply(*m, Plan::Failure(Status::kInternalError, std::string("server: ") + e.what()), Keep::kForget,
            false, -1, note);
    }
  }

  void Admit(const std::shared_ptr<const dds::RequestMessage>& m, const std::string& note) {
    if (m->client_id.empty() || m->request_id.empty()) {
      throw Rejection(Status::kInvalidRequest,
                      "client_id, request_id: must not be empty; give every request an id",
                      Keep::kBypass);
    }
    // A sample that breaks a rule of the wire (mapping.hpp): refused, not cached (a retry
    // gets the same answer anyway, and the ids themselves may be what is wrong).
    if (!m->refused.empty()) throw Rejection(Status::kInvalidRequest, m->refused, Keep::kBypass);
    std::shared_ptr<const dds::PlanMessage> cached;
    switch (cache.Begin(m->client_id, m->request_id, RequestDigest(m->request), cached, m->target_epoch)) {
      case RequestCache::Lookup::kPending:
        return;  // the reply to the first copy answers this retry too
      case RequestCache::Lookup::kRefused:
        // Sent before the client could read the refusal just published (e.g. resends queued
        // while this server stalled): that refusal is its answer; a second one would make
        // two answers to one request id.
        ++absorbed_total;
        spdlog::debug("copy of {}/{} (target epoch {}) absorbed: refused just now", m->client_id,
                      m->request_id, m->target_epoch);
        return;
      case RequestCache::Lookup::kAnswered: {
        // If the request was answered at a higher epoch meanwhile (it went to another
        // server, which answered, and now comes back), that answer is the one that counts.
        auto existing = store.Reply(m->client_id, m->request_id);
        if (!existing || existing->target_epoch <= cached->target_epoch) existing = cached;
        spdlog::debug("retry {}/{}: same reply again ({})", m->client_id, m->request_id,
                      existing->plan.plan_id);
        Publish(Restamp(*existing, m->target_epoch));
        return;
      }
      case RequestCache::Lookup::kConflict:
        throw Rejection(Status::kInvalidRequest,
                        "request_id: " + Quote(m->request_id) +
                            " was already used for a different request; use a new request id",
                        Keep::kBypass);
      case RequestCache::Lookup::kNew:
        break;
    }
    // A retry that reaches a new owner (its first server died or left): the reply that is
    // already on the plan topic is the answer; solving anew could give a different plan.
    if (auto existing = store.Reply(m->client_id, m->request_id)) {
      spdlog::info("retry {}/{}: republishing the reply of {} ({})", m->client_id, m->request_id,
                   existing->server_id, existing->plan.plan_id);
      if (cache.Finish(m->client_id, m->request_id, existing, true)) {
        Publish(Restamp(*existing, m->target_epoch));
      }
      return;
    }
    if (draining) {
      throw Rejection(Status::kBusy, "server is shutting down; retry (another server may answer)",
                      Keep::kForget);
    }
    const StatusMessage valid = ValidateRequest(m->request);
    if (!valid.ok()) throw Rejection(Status::kInvalidRequest, valid.message);
    const double budget_ms = m->request.deadline_ms.value_or(config.default_deadline_ms);
    const auto deadline = Clock::now() + std::chrono::microseconds(static_cast<long long>(budget_ms * 1000));
    auto done = [this, m, note, received = Clock::now()](Plan plan) {
      spdlog::debug("solved {}/{}: {:.3f} ms in the server, {:.3f} ms solving", m->client_id,
                    m->request_id, std::chrono::duration<double, std::milli>(Clock::now() - received).count(),
                    plan.details.solve_time_ms);
      const Keep keep = plan.status == Status::kInternalError ? Keep::kForget : Keep::kCache;
      // Fencing: the client may have moved the request to another server while this one
      // solved it (e.g. this server was frozen or cut off past its lease): then that
      // server's answer counts and this one is dropped, not published.
      const auto epoch = StillMine(*m);
      if (!epoch) {
        ++dropped_total;
        const auto a = store.Address(m->client_id, m->request_id);
        spdlog::info("solved {}/{} dropped: the client re-addressed it to {} (target epoch {} > {})",
                     m->client_id, m->request_id, a ? a->target : "?", a ? a->epoch : -1, m->target_epoch);
        cache.Finish(m->client_id, m->request_id, nullptr, false);
        return;
      }
      try {
        Reply(*m, std::move(plan), keep, /*echo=*/true, *epoch, note);
      } catch (const std::exception& e) {
        spdlog::error("reply to {}/{} failed: {}", m->client_id, m->request_id, e.what());
      }
    };
    if (!pool->Submit(SolveJob{m->request, deadline}, done)) {
      throw Rejection(Status::kBusy,
                      "server busy: " + std::to_string(pool->capacity()) +
                          " requests already queued; retry later",
                      Keep::kForget);
    }
    spdlog::debug("queued {}/{} (target epoch {})", m->client_id, m->request_id, m->target_epoch);
  }

  /// Writes what intake deferred (main thread, not under `intake`).
  void PublishDeferred() {
    deferred_ready.Reset();
    std::vector<std::pair<std::shared_ptr<const dds::PlanMessage>, const char*>> batch;
    {
      std::lock_guard lock(deferred_mutex);
      batch.swap(deferred);
    }
    for (const auto& [m, what] : batch) {
      try {
        Publish(m, what);
      } catch (const std::exception& e) {
        spdlog::error("{} to {}/{} failed: {}", what, m->client_id, m->request_id, e.what());
      }
    }
  }

  /// Plans, membership, then requests (see `intake`); on any thread.
  void Intake() {
    std::lock_guard lock(intake);
    t_in_intake = true;
    try {
      TakePlans();
      directory.Poll();
      TakeRequests();
    } catch (const std::exception& e) {
      spdlog::error("intake: {}", e.what());
    }
    t_in_intake = false;
  }

  void TakeRequests() {
    if (!requests) return;
    requests->Take([this](const tlqr_idl_PlanRequest& s, const dds_sample_info_t& info) {
      std::shared_ptr<const dds::RequestMessage> m;
      try {
        dds::RequestMessage received = dds::ToRequestMessage(s);
        received.sender = requests->WriterParticipant(info.publication_handle);
        m = std::make_shared<const dds::RequestMessage>(std::move(received));
      } catch (const std::exception& e) {
        spdlog::warn("unreadable request dropped: {}", e.what());
        return;
      }
      // Who sent what (tests/reliability/security_test.sh counts these): ids as quoted in
      // messages (bounded), the writer's participant GUID.
      if (spdlog::should_log(spdlog::level::debug)) {
        spdlog::debug("received request {}/{} from participant {} (target {}, epoch {})", Shown(m->client_id),
                      Shown(m->request_id), m->sender.empty() ? "unknown" : m->sender,
                      m->target_server.empty() ? "none" : Shown(m->target_server), m->target_epoch);
      }
      // Every request sample, whoever it is addressed to: its target epoch fences stale
      // answers. Not a refused one: it is no request (and its epoch may be negative).
      if (m->refused.empty() && store.NoteRequest(*m, Clock::now())) {
        spdlog::info("request {}/{} re-addressed to {} (target epoch {})", m->client_id, m->request_id,
                     m->target_server.empty() ? "its owner" : m->target_server, m->target_epoch);
      }
      switch (RouteOf(*m)) {
        case Route::kMine:
          OnRequest(m);
          return;
        case Route::kOther:
          ++ignored_total;
          spdlog::trace("request {}/{} left to {}", m->client_id, m->request_id,
                        m->target_server.empty() ? "its owner" : m->target_server);
          return;
        case Route::kUnknownTarget:
          Hold(m);
          return;
      }
    });
  }

  /// A request for an unknown target (Route::kUnknownTarget; under `intake`).
  void Hold(const std::shared_ptr<const dds::RequestMessage>& m) {
    // Answered already (e.g. an earlier copy, released here): the owner answers a resend at
    // once, with that reply (Admit() republishes it).
    if (store.Reply(m->client_id, m->request_id)) {
      if (OwnerIsMe(m->client_id)) {
        OnRequest(m, UnknownTargetNote(m->target_server));
      } else {
        ++ignored_total;
      }
      return;
    }
    const auto key = std::make_pair(m->client_id, m->request_id);
    if (auto it = held.find(key); it != held.end()) {
      it->second.request = m;  // a resend: the latest copy, the first one's time
      return;
    }
    if (held.size() >= kMaxHeld) {
      if (OwnerIsMe(m->client_id)) {
        ++requests_total;
        Reply(*m, Plan::Failure(Status::kBusy, "server busy: " + std::to_string(kMaxHeld) +
                                                   " requests for unknown target servers wait already; retry later"),
              Keep::kBypass, false, -1, UnknownTargetNote(m->target_server));
      } else {
        ++ignored_total;
      }
      return;
    }
    held.emplace(key, Held{m, Clock::now()});
    spdlog::debug("request {}/{} addressed to {}, which is not live here: held for one lease", m->client_id,
                  m->request_id, Shown(m->target_server));
  }

  /// Held requests whose lease is over go to the client's owner; those whose target came
  /// up, that another server answered or that the client sent elsewhere are dropped.
  /// Main thread, under `intake`.
  void ReleaseHeld() {
    const auto now = Clock::now();
    for (auto it = held.begin(); it != held.end();) {
      const dds::RequestMessage& m = *it->second.request;
      const auto a = store.Address(m.client_id, m.request_id);
      const bool moved = a && (a->epoch > m.target_epoch ||
                               (a->epoch == m.target_epoch && !a->target.empty() && a->target != m.target_server));
      if (moved || directory.membership().IsLive(m.target_server, now)) {
        ++ignored_total;
        it = held.erase(it);
        continue;
      }
      if (now - it->second.since < config.lease) {
        ++it;
        continue;
      }
      const auto request = std::move(it->second.request);
      it = held.erase(it);
      if (!OwnerIsMe(request->client_id)) {
        ++ignored_total;
        continue;
      }
      ++unknown_target_total;
      spdlog::info("request {}/{} was addressed to {}, not a live server for a lease: answered here as the "
                   "client's owner", request->client_id, request->request_id, Quote(request->target_server));
      OnRequest(request, UnknownTargetNote(request->target_server));
    }
  }

  /// A reply seen on the plan topic answers a held request (e.g. a draining target's busy).
  void AnsweredElsewhere(const char* client_id, const char* request_id, int epoch) {
    if (held.empty() || client_id == nullptr || request_id == nullptr) return;
    auto it = held.find(std::make_pair(std::string(client_id), std::string(request_id)));
    if (it != held.end() && epoch >= it->second.request->target_epoch) {
      ++ignored_total;
      held.erase(it);
    }
  }

  void TakePlans() {
    plan_reader.Take([this](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
      if (s.revision == 0) AnsweredElsewhere(s.client_id, s.request_id, s.target_epoch);
      try {
        if (!store.Add(dds::ToPlanMessage(s), Clock::now())) {
          spdlog::info("stale plan {} rev {} for {}/{} from {} ignored: its request is at a higher "
                       "target epoch than {}", s.plan_id, s.revision, s.client_id, s.request_id,
                       s.publisher != nullptr && *s.publisher ? s.publisher : s.server_id, s.target_epoch);
        }
      } catch (const std::exception& e) {
        spdlog::warn("unreadable plan ignored: {}", e.what());
      }
    });
  }

  /// The main loop passes here at least every status period (its wait's deadline): a longer
  /// gap is a stall of this process (frozen, SIGSTOP, a write blocked during a cable cut), so
  /// its view of the live set is stale (every peer looks gone): no takeover for one lease.
  void CheckStall() {
    const auto now = Clock::now();
    if (now - last_pass > config.lease + config.status_period) {
      spdlog::warn("this server stalled for {} ms (> lease): no takeover for one lease",
                   std::chrono::duration_cast<std::chrono::milliseconds>(now - last_pass).count());
      adopt_after = now + config.lease;
    }
    last_pass = now;
  }

  /// Takeover: the latest plans of clients whose server left the set and that this server
  /// now owns are republished by this server's writer, so that they stay on the topic for
  /// late joiners (a restarted server, a reconnecting client) after their writer is gone.
  void AdoptOrphans() {
    if (config.monitor_only || draining) return;
    const auto now = Clock::now();
    if (now < adopt_after) return;
    auto gone = [&](const std::string& id) {
      return id != config.server_id && !directory.membership().IsLive(id, now);
    };
    for (const auto& p : store.Orphans(gone)) {
      if (Owner(p->client_id, {}) != config.server_id) continue;
      auto key = std::make_pair(p->client_id, p->plan.plan_id + "@" + std::to_string(p->plan.revision));
      if (!adopted.insert(key).second) continue;
      spdlog::info("takeover: client {} (plan {} rev {} of {})", p->client_id, p->plan.plan_id,
                   p->plan.revision, p->server_id);
      try {
        Publish(Restamp(*p, p->target_epoch), "republish");
      } catch (const std::exception& e) {
        spdlog::warn("takeover of {} not republished: {}", p->client_id, e.what());
      }
    }
  }

  /// Idle clients (docs/protocol.md): forgotten after client_idle; this writer unregisters
  /// their plan instance (unregister, not dispose: another server's copy stays valid).
  void SweepIdle() {
    const auto now = Clock::now();
    for (const auto& id : store.Sweep(now, config.client_idle)) {
      for (auto it = adopted.begin(); it != adopted.end();) {
        it = it->first == id ? adopted.erase(it) : std::next(it);
      }
    }
    std::vector<std::string> idle;
    {
      std::lock_guard lock(written_mutex);
      for (auto it = written.begin(); it != written.end();) {
        if (now - it->second >= config.client_idle && !store.Latest(it->first)) {
          idle.push_back(it->first);
          it = written.erase(it);
        } else {
          ++it;
        }
      }
    }
    for (const auto& id : idle) {
      dds::PlanMessage key;
      key.client_id = id;
      try {
        plans.Unregister(dds::PlanSample(key).get());
        spdlog::debug("client {} idle: plan instance unregistered", id);
      } catch (const std::exception& e) {
        spdlog::warn("unregister {}: {}", id, e.what());
      }
    }
  }

  void PublishStatus() {
    dds::ServerStatus s;
    s.server_id = config.server_id;
    s.version = runtime::kVersion;
    s.workers = pool->workers();
    s.queue_depth = pool->queued();
    s.queue_capacity = pool->capacity();
    s.in_flight = pool->running();
    s.requests_total = requests_total;
    s.replies_total = replies_total;
    s.solves_total = pool->solves();
    s.busy_total = busy_total;
    s.replans_total = monitor ? monitor->replans() : 0;
    s.draining = draining;
    s.accepts_requests = !config.monitor_only;
    s.lease_ms = static_cast<int>(config.lease.count());
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last_status_time).count();
    if (dt > 0.05) {
      solves_per_s = static_cast<double>(s.solves_total - last_solves) / dt;
      last_solves = s.solves_total;
      last_status_time = now;
    }
    s.solves_per_s = solves_per_s;
    s.load = s.workers > 0 ? static_cast<double>(s.queue_depth + s.in_flight) / s.workers : 0;
    s.clients = static_cast<int>(store.held());
    s.ignored_total = ignored_total;
    s.fenced_total = store.fenced() + dropped_total + (monitor ? monitor->fenced() : 0);
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    s.host = host;
    status.Write(dds::ServerStatusSample(s).get());
  }
};

Server::Server(ServerConfig config) {
  if (config.server_id.empty()) config.server_id = DefaultServerId();
  impl_ = std::make_unique<Impl>(std::move(config));
}

Server::~Server() = default;

void Server::Shutdown() { impl_->stop.Trigger(); }

int Server::Run() {
  Impl& s = *impl_;
  dds::WaitSet waitset(s.participant);
  waitset.Attach(s.plan_reader.read_condition(), kPlans);
  waitset.Attach(s.directory.read_condition(), kStatus);
  waitset.Attach(s.deferred_ready.get(), kDeferred);
  waitset.Attach(s.stop.get(), kStop);
  if (s.requests) s.requests->OnDataAvailable([&s] { s.Intake(); });
  if (s.ros2) s.ros2->Start();
  auto adopt = [&s] {
    std::lock_guard lock(s.intake);
    t_in_intake = true;
    s.AdoptOrphans();
    t_in_intake = false;
  };
  auto release = [&s] {
    std::lock_guard lock(s.intake);
    if (s.held.empty()) return;
    t_in_intake = true;
    try {
      s.ReleaseHeld();
    } catch (const std::exception& e) {
      spdlog::error("held requests: {}", e.what());
    }
    t_in_intake = false;
  };
  auto next_status = Clock::now();
  std::uint64_t generation = s.directory.membership().generation();
  while (!s.stop.triggered()) {
    s.CheckStall();
    if (Clock::now() >= next_status) {
      s.PublishStatus();
      adopt();  // also catches servers that fell silent (lease passed, no event)
      s.SweepIdle();
      if (s.monitor) s.monitor->Sweep(s.config.client_idle);
      next_status = Clock::now() + s.config.status_period;
    }
    waitset.WaitUntil(next_status);
    s.CheckStall();
    s.Intake();
    if (const auto g = s.directory.membership().generation(); g != generation) {
      generation = g;
      adopt();
    }
    release();
    s.PublishDeferred();
  }
  // Drain: late requests get `busy`, queued and running ones are solved and answered.
  spdlog::info("shutting down: answering {} queued and {} running requests", s.pool->queued(),
               s.pool->running());
  s.draining = true;
  s.PublishStatus();  // leave the routing set now: clients send new requests elsewhere
  const auto grace_end = Clock::now() + s.config.drain_grace;
  waitset.Detach(s.stop.get());
  while (Clock::now() < grace_end) {
    waitset.WaitUntil(grace_end);
    s.Intake();
    s.PublishDeferred();
  }
  if (s.requests) s.requests->StopListening();  // waits for an intake in progress
  if (s.ros2) s.ros2->Stop();
  s.PublishDeferred();
  if (s.monitor) s.monitor->Stop();
  s.pool->Drain();
  s.PublishStatus();
  if (!s.plans.WaitForAcks(std::chrono::milliseconds(2000))) {
    spdlog::warn("some readers did not acknowledge the last plans");
  }
  spdlog::info("stopped: {} requests, {} replies, {} solves ({} in-process: {} woke a solver thread, "
               "{} missed polls), {} busy, {} left to other servers, {} for unknown targets answered, "
               "{} solved replies dropped (fencing), {} copies of refused requests absorbed",
               s.requests_total.load(), s.replies_total.load(),
               s.pool->solves(), s.pool->fast_solves(), s.pool->fast_wakeups(), s.pool->poll_misses(),
               s.busy_total.load(), s.ignored_total.load(), s.unknown_target_total.load(),
               s.dropped_total.load(), s.absorbed_total.load());
  return 0;
}

}  // namespace tlqr::server
