#include "client.hpp"

#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <thread>
#include <unordered_map>

#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/plan_writers.hpp"
#include "tlqr/protocol/reply_fence.hpp"
#include "tlqr/dds/server_directory.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/runtime/spin.hpp"

namespace tlqr::client {

namespace {
constexpr dds_attach_t kStop = 1, kStatus = 2;
// How often a waiting request checks that its server is still live (takeover latency).
constexpr auto kMembershipCheck = std::chrono::milliseconds(50);
constexpr size_t kMaxReplies = 4096;  // request ids remembered, oldest dropped first
// Replanned plan ids whose newest revision (>= 1) is kept, least recently revised dropped
// first: a client follows one plan at a time, and a K=1000 plan is ~150 kB (4096 of them
// were 600 MB, and each reply landed in fresh memory: ~40 page faults).
constexpr size_t kMaxFollowed = 8;
/// Resend interval: the timeout's share per attempt, but from 250 ms doubling to at most 1 s.
constexpr auto kFirstResend = std::chrono::milliseconds(250);
constexpr auto kMaxResend = std::chrono::milliseconds(1000);

std::unique_ptr<dds::ServerDirectory> MakeDirectory(const dds::Participant& p) {
  try {
    return std::make_unique<dds::ServerDirectory>(p);
  } catch (const dds::Error&) {
    return nullptr;  // not permitted: see Impl::directory
  }
}

template <class Sample>
bool SameClient(const void* sample, void* id) {
  return std::strcmp(static_cast<const Sample*>(sample)->client_id,
                     static_cast<const std::string*>(id)->c_str()) == 0;
}

/// ClientOptions::shared_readers: one plan reader, one replan-event reader and one server
/// directory for all such clients of a participant, each sample handed to the client whose
/// id it carries. Per-client readers with a content filter make Cyclone deserialize every
/// sample once per reader of the participant to evaluate the filter: with N clients in a
/// process each plan costs N deserializations (docs/benchmarks.md "Fleet").
class SharedReaders {
 public:
  struct Sink {
    std::function<void(dds::PlanMessage)> plan;
    std::function<void(dds::ReplanEvent)> event;
  };

  /// The participant's instance, made by its first client with the option.
  static std::shared_ptr<SharedReaders> For(const dds::Participant& p) {
    static std::mutex mutex;
    static std::map<const dds::Participant*, std::weak_ptr<SharedReaders>> all;
    std::lock_guard lock(mutex);
    for (auto it = all.begin(); it != all.end();) it = it->second.expired() ? all.erase(it) : std::next(it);
    if (auto shared = all[&p].lock()) return shared;
    auto shared = std::make_shared<SharedReaders>(p);
    all[&p] = shared;
    return shared;
  }

  explicit SharedReaders(const dds::Participant& p)
      : participant(p), plan_topic(p), event_topic(p), directory(MakeDirectory(p)), stop(p) {
    plans.emplace(p, plan_topic, dds::qos::PlanReader());
    events.emplace(p, event_topic, dds::qos::ReplanEvent());
    plans->OnDataAvailable([this] {
      plans->Take([this](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
        std::lock_guard lock(mutex);
        auto it = s.client_id ? sinks.find(s.client_id) : sinks.end();
        if (it == sinks.end()) return;  // a client of another process, or one gone
        try {
          it->second.plan(dds::ToPlanMessage(s));
        } catch (const std::exception&) {
          // A malformed plan is not ours to answer; the request will time out and retry.
        }
      });
    });
    events->OnDataAvailable([this] {
      events->Take([this](const tlqr_idl_ReplanEvent& s, const dds_sample_info_t&) {
        std::lock_guard lock(mutex);
        auto it = s.client_id ? sinks.find(s.client_id) : sinks.end();
        if (it != sinks.end()) it->second.event(dds::ToReplanEvent(s));
      });
    });
    if (directory) {
      thread = std::thread([this] {
        dds::WaitSet waitset(participant);
        waitset.Attach(directory->read_condition(), kStatus);
        waitset.Attach(stop.get(), kStop);
        while (!stop.triggered()) {
          waitset.WaitForever();
          directory->Poll();
        }
      });
    }
  }
  ~SharedReaders() {
    stop.Trigger();
    if (thread.joinable()) thread.join();
    plans.reset();
    events.reset();
  }

  void Add(const std::string& id, Sink sink) {
    std::lock_guard lock(mutex);
    sinks[id] = std::move(sink);
  }
  /// After this no sample reaches the client (a delivery in progress has ended).
  void Remove(const std::string& id) {
    std::lock_guard lock(mutex);
    sinks.erase(id);
  }

  const dds::Participant& participant;
  dds::Topic<tlqr_idl_Plan> plan_topic;
  dds::Topic<tlqr_idl_ReplanEvent> event_topic;
  std::optional<dds::Reader<tlqr_idl_Plan>> plans;
  std::optional<dds::Reader<tlqr_idl_ReplanEvent>> events;
  std::unique_ptr<dds::ServerDirectory> directory;  // null: not permitted (see Impl)
  dds::GuardCondition stop;
  std::thread thread;
  std::mutex mutex;
  std::unordered_map<std::string, Sink> sinks;
};
}  // namespace

namespace {
/// "<host>-<pid>-", made once per process (two syscalls a request otherwise), and made again
/// in a forked child, whose ids must not repeat its parent's.
std::string g_id_base;

void MakeIdBase() {
  char host[64] = {};
  gethostname(host, sizeof host - 1);
  g_id_base = std::string(host) + "-" + std::to_string(getpid()) + "-";
}

const std::string& IdBase() {
  static const bool made = [] {
    MakeIdBase();
    pthread_atfork(nullptr, nullptr, MakeIdBase);
    return true;
  }();
  (void)made;
  return g_id_base;
}
}  // namespace

std::string NewId(const std::string& prefix) {
  static std::atomic<unsigned> counter{0};
  static const unsigned salt = std::random_device{}();
  return prefix + IdBase() + std::to_string(++counter) + "-" + std::to_string(salt % 100000);
}

int ExitCode(Status status) {
  switch (status) {
    case Status::kOk: return 0;
    case Status::kInvalidRequest: return 2;
    case Status::kInfeasible: return 3;
    case Status::kMaxIterations: return 4;
    case Status::kTimeout: return 5;
    case Status::kBusy: return 6;
    case Status::kInternalError: return 7;
  }
  return 7;
}

struct Client::Impl {
  std::string id;
  ClientOptions options;
  const dds::Participant& participant;
  dds::Topic<tlqr_idl_PlanRequest> request_topic;
  dds::Topic<tlqr_idl_Plan> plan_topic;
  dds::Topic<tlqr_idl_TrackingReport> report_topic;
  dds::Topic<tlqr_idl_ReplanEvent> event_topic;
  dds::Writer<tlqr_idl_PlanRequest> requests;
  dds::Writer<tlqr_idl_TrackingReport> reports;
  std::atomic<bool> report_reader_matched{false};
  std::optional<dds::Reader<tlqr_idl_Plan>> plans;
  std::optional<dds::Reader<tlqr_idl_ReplanEvent>> events;
  // Null when this participant may not read tlqr/server_status (DDS Security permissions):
  // requests then go untargeted and the owner by the servers' own view answers.
  std::unique_ptr<dds::ServerDirectory> own_directory;
  std::shared_ptr<SharedReaders> shared;  // ClientOptions::shared_readers
  dds::ServerDirectory* directory = nullptr;  // own_directory's or shared's
  dds::GuardCondition stop;

  mutable std::mutex mutex;
  std::condition_variable changed;
  // Received plans are shared between these (a K=1000 plan is ~100 kB).
  using Shared = std::shared_ptr<const dds::PlanMessage>;
  std::map<std::string, Shared> replies;  // first reply per request id
  std::map<std::string, int> reply_counts;
  std::deque<std::string> reply_order;  // request ids as they first got a reply, oldest first
  std::map<std::string, Shared> revisions;  // newest revision (>= 1) per replanned plan id
  std::deque<std::string> revision_order;  // plan ids, least recently revised first
  Shared latest;
  std::vector<dds::ReplanEvent> new_events;
  std::atomic<bool> server_seen{false};
  // Bumped after every plan accepted (ClientOptions::busy_wait polls it, not the mutex).
  std::atomic<std::uint64_t> accepted{0};
  // Per request id: the server it was last sent to and its target epoch; also the epochs
  // learnt from plans (fencing, dds/reply_fence.hpp).
  dds::ReplyFence fence{kMaxReplies};
  std::uint64_t stale = 0;
  std::thread thread;

  Impl(const dds::Participant& p, ClientOptions o)
      : id(o.client_id.empty() ? NewId() : o.client_id), options(std::move(o)), participant(p),
        request_topic(p), plan_topic(p), report_topic(p), event_topic(p),
        requests(p, request_topic, dds::qos::RequestWriter()),
        reports(p, report_topic, dds::qos::Tracking()), stop(p) {
    if (options.shared_readers) {
      shared = SharedReaders::For(p);
      directory = shared->directory.get();
      shared->Add(id, {[this](dds::PlanMessage m) { OnPlan(std::move(m)); },
                       [this](dds::ReplanEvent e) { OnEvent(std::move(e)); }});
      return;
    }
    own_directory = MakeDirectory(p);
    directory = own_directory.get();
    // Filters on this client's own topic objects: other clients' plans never reach us.
    plan_topic.SetFilter(&SameClient<tlqr_idl_Plan>, &id);
    event_topic.SetFilter(&SameClient<tlqr_idl_ReplanEvent>, &id);
    // The default partition and this client's own (servers with client partitions write
    // its plans there: docs/protocol.md, Client partitions).
    plans.emplace(p, plan_topic, dds::qos::PlanReader().Partitions(dds::PlanReaderPartitions(id)));
    events.emplace(p, event_topic, dds::qos::ReplanEvent());
    // Plans and events are taken on Cyclone's delivering thread: a waiting caller is woken
    // straight from there (a thread of ours in between costs a wake-up per reply).
    plans->OnDataAvailable([this] { TakePlans(); });
    events->OnDataAvailable([this] { TakeEvents(); });
    if (directory) thread = std::thread([this] { Loop(); });
  }

  ~Impl() {
    if (shared) shared->Remove(id);  // no delivery to this client from here on
    stop.Trigger();
    if (thread.joinable()) thread.join();
    // The readers go first: their callbacks use the members below them.
    plans.reset();
    events.reset();
  }

  void TakePlans() {
    plans->Take([this](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
      try {
        OnPlan(dds::ToPlanMessage(s));
      } catch (const std::exception&) {
        // A malformed plan is not ours to answer; the request will time out and retry.
      }
    });
  }

  void TakeEvents() {
    events->Take([this](const tlqr_idl_ReplanEvent& s, const dds_sample_info_t&) { OnEvent(dds::ToReplanEvent(s)); });
  }

  void OnEvent(dds::ReplanEvent e) {
    {
      std::lock_guard lock(mutex);
      new_events.push_back(std::move(e));
      if (new_events.size() > kMaxReplies) new_events.erase(new_events.begin());
    }
    changed.notify_all();
  }

  bool WaitForPlanWriters(std::chrono::milliseconds timeout) const {
    return shared ? shared->plans->WaitForWriters(1, timeout) : plans->WaitForWriters(1, timeout);
  }

  /// The server directory follows the servers' statuses on a thread of its own.
  void Loop() {
    dds::WaitSet waitset(participant);
    waitset.Attach(directory->read_condition(), kStatus);
    waitset.Attach(stop.get(), kStop);
    while (!stop.triggered()) {
      waitset.WaitForever();
      directory->Poll();
    }
  }

  /// The first reply to `request_id`, waiting until `deadline`; null on timeout.
  Shared WaitReply(const std::string& request_id, Clock::time_point deadline) {
    if (options.busy_wait.count() > 0) {
      if (Shared reply = PollReply(request_id, std::min(deadline, Clock::now() + options.busy_wait))) {
        return reply;
      }
    }
    std::unique_lock lock(mutex);
    Shared reply;
    changed.wait_until(lock, deadline, [&] {
      auto it = replies.find(request_id);
      if (it != replies.end()) reply = it->second;
      return reply != nullptr;
    });
    return reply;
  }

  /// ClientOptions::busy_wait: looks for the reply each time a plan was accepted, until `until`.
  Shared PollReply(const std::string& request_id, Clock::time_point until) {
    std::uint64_t checked = accepted.load(std::memory_order_acquire) - 1;  // look once at first
    do {
      const std::uint64_t now_accepted = accepted.load(std::memory_order_acquire);
      if (now_accepted != checked) {
        checked = now_accepted;
        std::lock_guard lock(mutex);
        if (auto it = replies.find(request_id); it != replies.end()) return it->second;
      } else {
        runtime::CpuRelax();
      }
    } while (Clock::now() < until);
    return nullptr;
  }

  /// WaitReply(), resending to the new owner when the request's server leaves meanwhile.
  Shared WaitReplyOrTakeover(Client& client, const Request& request, const std::string& request_id,
                             Clock::time_point deadline) {
    for (;;) {
      const auto slice = std::min(deadline, Clock::now() + kMembershipCheck);
      if (Shared reply = WaitReply(request_id, slice)) return reply;
      if (Clock::now() >= deadline) return nullptr;
      std::string target;
      {
        std::lock_guard lock(mutex);
        if (auto a = fence.Latest(request_id)) target = a->target;
      }
      // The server this request went to left the set (died, cut off, draining): send it
      // again, same id, to the new owner, which republishes the reply if one exists.
      // Only when the target left: a view that merely grew (more servers heard of) must not
      // send the request to a second live server.
      if (target.empty() || !directory || directory->membership().IsLive(target, Clock::now())) {
        continue;
      }
      const std::string new_owner = Owner();
      if (!new_owner.empty() && new_owner != target) client.Send(request, request_id);
    }
  }

  void Forget(const std::string& request_id) {
    std::lock_guard lock(mutex);
    replies.erase(request_id);
    reply_counts.erase(request_id);
    // Its place in reply_order goes when it reaches the front.
  }

  /// The owner of this client (membership.hpp): the server of its latest plan while it
  /// lives, else the rendezvous winner; empty when no server status is known (old servers).
  std::string Owner() const {
    std::string sticky;
    {
      std::lock_guard lock(mutex);
      if (latest) sticky = latest->server_id;
    }
    return directory ? directory->membership().Owner(id, sticky, Clock::now()) : std::string();
  }

  void OnPlan(dds::PlanMessage message) {
    auto m = std::make_shared<const dds::PlanMessage>(std::move(message));
    std::optional<int> stale_against;  // set when m is fenced off: the request's epoch now
    // Plans m replaces die last, after the waiter is woken: the reply's receiver need not
    // wait for their memory to be freed (a K=1000 plan has many separate gain matrices; the
    // cost is measured in docs/benchmarks.md).
    std::vector<Shared> displaced;
    {
      std::lock_guard lock(mutex);
      // Fencing: an answer to a request at a lower target epoch than its latest (a server
      // this client has left since) is not a reply, not a revision, not the latest plan.
      // Plans of older servers (no publisher) are not fenced.
      if (!m->publisher.empty() && !fence.Admit(m->request_id, m->target_epoch)) {
        ++stale;
        stale_against = fence.Latest(m->request_id)->epoch;
      } else {
        Accept(m, displaced);
      }
    }
    if (!stale_against) {
      accepted.fetch_add(1, std::memory_order_release);
      changed.notify_all();
      if (options.on_plan) options.on_plan(m);
    } else if (options.on_stale) {
      options.on_stale(*m, *stale_against);
    }
  }

  /// A plan past the fence (mutex held); the plans it replaces go to `displaced`.
  void Accept(const Shared& m, std::vector<Shared>& displaced) {
    {
      if (m->plan.revision == 0) {
        if (++reply_counts[m->request_id] == 1) reply_order.push_back(m->request_id);
        replies.try_emplace(m->request_id, m);
        while (reply_order.size() > kMaxReplies) {  // the oldest answered or abandoned ids
          if (auto oldest = replies.find(reply_order.front()); oldest != replies.end()) {
            displaced.push_back(std::move(oldest->second));
            replies.erase(oldest);
          }
          reply_counts.erase(reply_order.front());
          reply_order.pop_front();
        }
      }
      if (m->plan.revision > 0) {  // a reply (revision 0) is RequestPlan's, not a revision
        auto [it, inserted] = revisions.try_emplace(m->plan.plan_id);
        if (inserted || m->plan.revision > it->second->plan.revision) {
          if (!inserted) displaced.push_back(std::move(it->second));
          it->second = m;
          if (!inserted) {
            revision_order.erase(std::find(revision_order.begin(), revision_order.end(), m->plan.plan_id));
          }
          revision_order.push_back(m->plan.plan_id);
        }
        while (revision_order.size() > kMaxFollowed) {
          if (auto oldest = revisions.find(revision_order.front()); oldest != revisions.end()) {
            displaced.push_back(std::move(oldest->second));
            revisions.erase(oldest);
          }
          revision_order.pop_front();
        }
      }
      // An older revision of the plan followed (a late copy from another writer) does not
      // replace the latest.
      if (!latest || dds::Supersedes(*m, *latest)) {
        if (latest) displaced.push_back(std::move(latest));
        latest = m;
      }
    }
  }
};

Client::Client(const dds::Participant& participant, ClientOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}

Client::~Client() = default;

const std::string& Client::id() const { return impl_->id; }

bool Client::WaitForServer(std::chrono::milliseconds timeout) {
  if (impl_->server_seen) return true;
  const auto deadline = Clock::now() + timeout;
  const bool ok = impl_->requests.WaitForReaders(1, timeout) &&
                  impl_->WaitForPlanWriters(
                      std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()));
  // Scale-out: the servers' statuses (transient-local) come with discovery; wait briefly
  // for one so the first request is addressed to its owner (else it goes untargeted).
  while (ok && impl_->directory && impl_->directory->membership().Live(Clock::now()).empty() &&
         Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  impl_->server_seen = ok;
  return ok;
}

std::string Client::Send(const Request& request, const std::string& request_id) {
  dds::RequestMessage m{impl_->id, request_id.empty() ? NewId("r-") : request_id, request, ""};
  std::string previous;
  int epoch = 0;
  {
    std::lock_guard lock(impl_->mutex);
    if (auto a = impl_->fence.Latest(m.request_id)) {
      previous = a->target;
      epoch = a->epoch;
    }
  }
  // A resend stays with the server it went to while that one lives (sending it to a second
  // live server could get two different plans); else it goes to the owner now.
  const bool keep = !previous.empty() && impl_->directory &&
                    impl_->directory->membership().IsLive(previous, Clock::now());
  m.target_server = keep ? previous : impl_->Owner();
  // Another server than before: a new target epoch; its answer is the one that counts.
  if (!previous.empty() && !m.target_server.empty() && m.target_server != previous) ++epoch;
  m.target_epoch = epoch;
  {
    std::lock_guard lock(impl_->mutex);
    impl_->fence.NoteRequest(m.request_id, m.target_epoch, m.target_server);
  }
  impl_->requests.Write(dds::RequestSample(m).get());
  return m.request_id;
}

std::string Client::Owner() const { return impl_->Owner(); }

std::vector<std::pair<dds::ServerStatus, bool>> Client::Servers() const {
  if (!impl_->directory) return {};
  return impl_->directory->membership().Servers(Clock::now());
}

std::optional<dds::PlanMessage> Client::WaitReplyOrTakeover(const Request& request,
                                                            const std::string& request_id,
                                                            Clock::time_point deadline) {
  if (auto reply = impl_->WaitReplyOrTakeover(*this, request, request_id, deadline)) return *reply;
  return std::nullopt;
}

std::optional<dds::PlanMessage> Client::WaitReply(const std::string& request_id,
                                                  Clock::time_point deadline) {
  if (auto reply = impl_->WaitReply(request_id, deadline)) return *reply;  // copied unlocked
  return std::nullopt;
}

void Client::Forget(const std::string& request_id) { impl_->Forget(request_id); }

int Client::ReplyCount(const std::string& request_id) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->reply_counts.find(request_id);
  return it == impl_->reply_counts.end() ? 0 : it->second;
}

dds::PlanMessage Client::RequestPlan(const Request& request, const RequestOptions& options) {
  return *RequestPlanShared(request, options);
}

std::shared_ptr<const dds::PlanMessage> Client::RequestPlanShared(const Request& request,
                                                                  const RequestOptions& options) {
  const auto start = Clock::now();
  const auto deadline = start + options.timeout;
  const auto discovery = std::min(options.timeout, impl_->options.discovery_timeout);
  if (!WaitForServer(discovery)) {
    dds::PlanMessage m;
    m.client_id = impl_->id;
    m.plan = Plan::Failure(Status::kTimeout,
                           std::string(kNoServer) + " in DDS domain " + std::to_string(impl_->participant.domain()) +
                               " within " + std::to_string(discovery.count()) + " ms (config " +
                               impl_->participant.config_source() +
                               "); start one, or check --domain / --dds-config, or raise --discovery-timeout-ms");
    return std::make_shared<const dds::PlanMessage>(std::move(m));
  }
  // Resends (same id) from kFirstResend apart, doubling up to the timeout's share per attempt
  // but never more than kMaxResend: a lost request or reply, or a restarted server, costs
  // about a second, not a third of the timeout. The resends go on until the timeout (the
  // server answers an id it is solving or has answered without a second solve).
  const auto share = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()) /
                     std::max(1, options.retries + 1);
  auto interval = std::max(std::chrono::milliseconds(10), std::min(share, kFirstResend));
  std::string id = options.request_id;
  int sent = 0;
  for (;;) {
    id = Send(request, id);
    ++sent;
    const auto until = options.retries <= 0 ? deadline : std::min(deadline, Clock::now() + interval);
    if (auto reply = impl_->WaitReplyOrTakeover(*this, request, id, until)) {
      impl_->Forget(id);  // answered: the caller has it (a late duplicate is dropped in time)
      return reply;
    }
    if (Clock::now() >= deadline) break;
    interval = std::max(std::chrono::milliseconds(10), std::min({share, interval * 2, kMaxResend}));
  }
  impl_->Forget(id);  // abandoned
  dds::PlanMessage m;
  m.client_id = impl_->id;
  m.request_id = id;
  m.plan = Plan::Failure(Status::kTimeout,
                         "no reply within " + std::to_string(options.timeout.count()) + " ms after " +
                             std::to_string(sent) + " attempts; raise --timeout-ms or check the server");
  return std::make_shared<const dds::PlanMessage>(std::move(m));
}

std::optional<dds::PlanMessage> Client::WaitRevision(const std::string& plan_id, int revision,
                                                     Clock::time_point deadline) {
  std::unique_lock lock(impl_->mutex);
  auto newer = [&] {
    auto it = impl_->revisions.find(plan_id);
    return it != impl_->revisions.end() && it->second->plan.revision > revision;
  };
  if (!impl_->changed.wait_until(lock, deadline, newer)) return std::nullopt;
  return *impl_->revisions.at(plan_id);
}

std::optional<dds::PlanMessage> Client::WaitReplan(const std::string& plan_id, int revision,
                                                   int step, Clock::time_point deadline) {
  std::unique_lock lock(impl_->mutex);
  std::optional<dds::PlanMessage> found;
  impl_->changed.wait_until(lock, deadline, [&] {
    auto it = impl_->revisions.find(plan_id);
    if (it != impl_->revisions.end() && it->second->plan.revision > revision) {
      found = *it->second;
      return true;
    }
    for (const auto& e : impl_->new_events) {
      const bool no_replan = e.kind == dds::ReplanEventKind::kSkipped ||
                             e.kind == dds::ReplanEventKind::kFailed;
      if (no_replan && e.plan_id == plan_id && e.from_revision == revision && e.step == step) return true;
    }
    return false;
  });
  return found;
}

bool Client::WaitReplyCount(const std::string& request_id, int n, Clock::time_point deadline) {
  std::unique_lock lock(impl_->mutex);
  return impl_->changed.wait_until(lock, deadline, [&] {
    auto it = impl_->reply_counts.find(request_id);
    return it != impl_->reply_counts.end() && it->second >= n;
  });
}

std::optional<dds::PlanMessage> Client::WaitLatestPlan(Clock::time_point deadline) {
  std::unique_lock lock(impl_->mutex);
  impl_->changed.wait_until(lock, deadline, [&] { return impl_->latest != nullptr; });
  if (!impl_->latest) return std::nullopt;
  return *impl_->latest;
}

std::uint64_t Client::StaleCount() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stale;
}

int Client::TargetEpoch(const std::string& request_id) const {
  std::lock_guard lock(impl_->mutex);
  const auto a = impl_->fence.Latest(request_id);
  return a ? a->epoch : -1;
}

std::optional<dds::PlanMessage> Client::LatestPlan() const {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->latest) return std::nullopt;
  return *impl_->latest;
}

void Client::Report(dds::TrackingReport report) {
  report.client_id = impl_->id;
  // A reliable volatile writer drops what it writes while no reader matches it: right after the
  // first plan the monitor's report reader can still be in discovery (seen under load). Wait
  // for it once, bounded, so that the first reports of a run are not lost.
  if (!impl_->report_reader_matched) {
    impl_->report_reader_matched = impl_->reports.WaitForReaders(1, std::chrono::milliseconds(2000));
  }
  impl_->reports.Write(dds::TrackingSample(report).get());
}

std::vector<dds::ReplanEvent> Client::TakeEvents() {
  std::lock_guard lock(impl_->mutex);
  return std::exchange(impl_->new_events, {});
}

bool Client::WaitForRequestAcks(std::chrono::milliseconds timeout) {
  return impl_->requests.WaitForAcks(timeout);
}

}  // namespace tlqr::client
