// The server's ROS 2 door checked on the wire, against code nobody here wrote (docs/ros2.md,
// "What was verified"): every ROS 2 sample is taken raw (Cyclone's serialized-sample API,
// dds_takecdr) and decoded by Foxglove's ROS 2 deserializer (wire.js), with our .msg files
// and the standard definitions of @foxglove/rosmsg-msgs-common; requests are serialized by
// Foxglove's serializer, prefixed with the service request header and written raw
// (dds_writecdr). The decoded values are compared with the plan the server published on its
// own tlqr/plan topic. The discovered endpoints (DCPSPublication, DCPSSubscription) are
// compared with what rmw_cyclonedds_cpp uses (the expected values and where they come from
// are listed with kExpected below).
//
// One tlqr_server per test, with --ros2, on a DDS domain of the pool (dds_domain.hpp),
// built-in loopback configuration; stopped at the end whatever happens (process.hpp).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <thread>
#include <fstream>
#include <map>
#include <sstream>

extern "C" {
#include <dds/ddsi/ddsi_serdata.h>
}

#include "dds_domain.hpp"
#include "tlqr/process/process.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "ros2.h"
#include "tlqr/client/client.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/topics.hpp"

namespace tlqr::testing {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr auto kWait = std::chrono::seconds(60);  // generous: the machine may be loaded

std::string Tmp(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() / "tlqr_ros2_tests";
  std::filesystem::create_directories(dir);
  return (dir / (std::string(info->name()) + "-" + name)).string();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs wire.js (Foxglove's serializer) and returns what it printed; fails the test on error.
std::string Wire(std::vector<std::string> args, const std::string& log) {
  args.insert(args.begin(), {TLQR_NODE_EXE, TLQR_WIRE_JS});
  const int status = RunProgram(args, log);
  const std::string out = ReadFile(log);
  EXPECT_EQ(status, 0) << out;
  return out;
}

/// Foxglove-decodes a raw sample of `type`.
Json Decode(const std::string& type, const std::string& bytes, const std::string& name, bool service = false,
           bool humble = false) {
  const std::string in = Tmp(name + ".bin");
  std::ofstream(in, std::ios::binary) << bytes;
  std::vector<std::string> args{"decode", type, in};
  if (service) args.push_back("--service");
  if (humble) args.push_back("--humble");
  const std::string out = Wire(args, Tmp(name + ".json"));
  try {
    return Json::parse(out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wire.js printed no JSON: " << out;
    return Json::object();
  }
}

/// Foxglove-encodes `message` (JSON) as `type`; with a header, the service request header
/// goes in front of it.
std::string Encode(const std::string& type, const Json& message, const std::string& name,
                   std::optional<std::pair<std::uint64_t, std::int64_t>> header = std::nullopt) {
  const std::string in = Tmp(name + ".in.json"), out = Tmp(name + ".bin");
  std::ofstream(in) << message.dump();
  std::vector<std::string> args{"encode", type, in, out};
  if (header) {
    args.push_back(std::to_string(header->first));
    args.push_back(std::to_string(header->second));
  }
  Wire(args, Tmp(name + ".log"));
  return ReadFile(out);
}

/// The QoS of rmw_cyclonedds_cpp for a ROS 2 profile (as the door's, docs/ros2.md).
dds_qos_t* RosQos(int depth, bool transient_local) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  dds_qset_durability(q, transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

/// A reader of one ROS 2 topic that keeps every sample as its serialized bytes.
class RawReader {
 public:
  RawReader(dds_entity_t participant, const dds_topic_descriptor_t* type, const std::string& topic,
            bool transient_local = false) {
    topic_ = dds_create_topic(participant, type, topic.c_str(), nullptr, nullptr);
    EXPECT_GT(topic_, 0) << topic;
    dds_qos_t* q = RosQos(100, transient_local);
    reader_ = dds_create_reader(participant, topic_, q, nullptr);
    dds_delete_qos(q);
    EXPECT_GT(reader_, 0) << topic;
    waitset_ = dds_create_waitset(participant);
    rc_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
    dds_waitset_attach(waitset_, rc_, 0);
  }
  ~RawReader() {
    dds_delete(waitset_);
    dds_delete(reader_);
  }
  /// Waits until `n` samples in all arrived; returns every sample so far.
  const std::vector<std::string>& WaitFor(std::size_t n, std::chrono::seconds timeout = kWait) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      Take();
      if (samples_.size() >= n || Clock::now() >= deadline) return samples_;
      dds_waitset_wait_until(waitset_, nullptr, 0,
                             dds_time() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              deadline - Clock::now()).count());
    }
  }
  /// Waits for a sample that `accept` takes; returns it (empty when none came in time).
  template <class Accept>
  std::string WaitUntil(Accept accept, std::chrono::seconds timeout = kWait) {
    const auto deadline = Clock::now() + timeout;
    std::size_t seen = 0;
    for (;;) {
      Take();
      for (; seen < samples_.size(); ++seen) {
        if (accept(samples_[seen])) return samples_[seen];
      }
      if (Clock::now() >= deadline) return {};
      dds_waitset_wait_until(waitset_, nullptr, 0,
                             dds_time() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              deadline - Clock::now()).count());
    }
  }
  dds_entity_t get() const { return reader_; }

 private:
  void Take() {
    for (;;) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t info{};
      const dds_return_t n = dds_takecdr(reader_, &sd, 1, &info, DDS_ANY_STATE);
      if (n <= 0) return;
      if (info.valid_data) {
        const uint32_t size = ddsi_serdata_size(sd);
        std::string bytes(size, '\0');
        ddsi_serdata_to_ser(sd, 0, size, bytes.data());
        samples_.push_back(std::move(bytes));
      }
      ddsi_serdata_unref(sd);
    }
  }
  dds_entity_t topic_ = 0, reader_ = 0, waitset_ = 0, rc_ = 0;
  std::vector<std::string> samples_;
};

/// A writer of one ROS 2 topic that writes given serialized bytes (dds_writecdr).
class RawWriter {
 public:
  RawWriter(dds_entity_t participant, const dds_topic_descriptor_t* type, const std::string& topic) {
    topic_ = dds_create_topic(participant, type, topic.c_str(), nullptr, nullptr);
    dds_qos_t* q = RosQos(10, false);
    writer_ = dds_create_writer(participant, topic_, q, nullptr);
    // The type's sertype (dds_writecdr needs serdata of it): from a sample written and
    // taken on a private topic of the same type in this participant.
    const std::string probe_name = "tlqr_test_probe_" + std::to_string(reinterpret_cast<std::uintptr_t>(this));
    const dds_entity_t probe = dds_create_topic(participant, type, probe_name.c_str(), nullptr, nullptr);
    const dds_entity_t pw = dds_create_writer(participant, probe, q, nullptr);
    const dds_entity_t pr = dds_create_reader(participant, probe, q, nullptr);
    dds_delete_qos(q);
    std::vector<char> zero(type->m_size, 0);
    EXPECT_EQ(dds_write(pw, zero.data()), DDS_RETCODE_OK);
    dds_sample_info_t info{};
    for (int i = 0; i < 1000 && sertype_ == nullptr; ++i) {
      ddsi_serdata* sd = nullptr;
      if (dds_takecdr(pr, &sd, 1, &info, DDS_ANY_STATE) == 1) {
        sertype_ = sd->type;
        ddsi_serdata_unref(sd);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));  // local delivery is synchronous
      }
    }
    EXPECT_NE(sertype_, nullptr);
  }
  ~RawWriter() { dds_delete(writer_); }
  bool WaitForReader() const {
    return dds::WaitForCount(1, std::chrono::milliseconds(60000), [this] {
      dds_publication_matched_status_t s{};
      dds_get_publication_matched_status(writer_, &s);
      return static_cast<int>(s.current_count);
    });
  }
  void Write(const std::string& bytes) const {
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<char*>(bytes.data());
    iov.iov_len = static_cast<ddsrt_iov_len_t>(bytes.size());
    ddsi_serdata* sd = ddsi_serdata_from_ser_iov(sertype_, SDK_DATA, 1, &iov, bytes.size());
    ASSERT_NE(sd, nullptr) << "Cyclone refused the serialized sample";
    ASSERT_EQ(dds_writecdr(writer_, sd), DDS_RETCODE_OK);
  }

 private:
  dds_entity_t topic_ = 0, writer_ = 0;
  const ddsi_sertype* sertype_ = nullptr;
};

std::string Hex(const unsigned char* v, int n) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  for (int i = 0; i < n; ++i) {
    s += kDigits[v[i] >> 4];
    s += kDigits[v[i] & 15];
  }
  return s;
}

/// A discovered endpoint of another participant.
struct Endpoint {
  std::string topic, type, participant, guid;
  dds_reliability_kind_t reliability{};
  dds_durability_kind_t durability{};
  dds_history_kind_t history{};
  int32_t depth = 0;
  bool has_history = false;
  std::vector<dds_data_representation_id_t> representations;
};

std::vector<Endpoint> Discovered(dds_entity_t participant, dds_entity_t builtin, const std::set<std::string>& topics,
                                 std::size_t n) {
  const dds_entity_t reader = dds_create_reader(participant, builtin, nullptr, nullptr);
  std::map<std::string, Endpoint> found;
  dds_guid_t own{};
  dds_get_guid(participant, &own);
  const auto deadline = Clock::now() + kWait;
  while (found.size() < n && Clock::now() < deadline) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t k = dds_read(reader, samples, infos, 16, 16);
    for (dds_return_t i = 0; i < k; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!topics.count(e->topic_name) || std::memcmp(e->participant_key.v, own.v, 16) == 0) continue;
      Endpoint p;
      p.topic = e->topic_name;
      p.type = e->type_name;
      p.participant = Hex(e->participant_key.v, 16);
      p.guid = Hex(e->key.v, 16);
      dds_duration_t blocking = 0;
      dds_qget_reliability(e->qos, &p.reliability, &blocking);
      dds_qget_durability(e->qos, &p.durability);
      p.has_history = dds_qget_history(e->qos, &p.history, &p.depth);
      uint32_t nrep = 0;
      dds_data_representation_id_t* reps = nullptr;
      if (dds_qget_data_representation(e->qos, &nrep, &reps)) {
        p.representations.assign(reps, reps + nrep);
        dds_free(reps);
      }
      found[p.topic] = p;
    }
    if (k > 0) dds_return_loan(reader, samples, k);
    if (found.size() < n) std::this_thread::sleep_for(std::chrono::milliseconds(20));  // polls a builtin topic
  }
  dds_delete(reader);
  std::vector<Endpoint> out;
  for (auto& [t, e] : found) out.push_back(e);
  return out;
}

// What rmw_cyclonedds_cpp makes of a ROS 2 topic or service (docs/ros2.md, "Wire format"):
//  - DDS topic names: "rt" + the ROS topic name; a service's "rq" + name + "Request" and
//    "rr" + name + "Reply" (rmw_node.cpp: make_fqtopic with ros_topic_prefix "rt",
//    ros_service_requester_prefix "rq", ros_service_response_prefix "rr", suffixes
//    "Request"/"Reply"); the graph topic "ros_discovery_info" without prefix.
//  - type names: pkg::msg::dds_::Name_, pkg::srv::dds_::Name_Request_ / _Response_
//    (rmw_cyclonedds_cpp's create_type_name: namespace + "::dds_::" + name + "_").
//  - QoS (create_readwrite_qos): reliable, keep last depth, volatile unless transient-local;
//    ROS 2's default profile (rmw_qos_profile_default) has depth 10, services
//    (rmw_qos_profile_services_default) likewise; ros_discovery_info keep last 1,
//    transient-local (rmw_init: the graph publisher's QoS).
//  - data representation XCDR1 (final types: encapsulation 0x0001, CDR little endian).
struct Expected {
  const char* topic;
  const char* type;
  bool writer;  ///< the server writes it (else reads it)
  bool transient_local;
  int depth;
};
constexpr Expected kExpected[] = {
    {"rq/tlqr/planRequest", "tlqr_msgs::srv::dds_::Plan_Request_", false, false, 10},
    {"rr/tlqr/planReply", "tlqr_msgs::srv::dds_::Plan_Response_", true, false, 10},
    {"rt/tlqr/policy", "tlqr_msgs::msg::dds_::Policy_", true, true, 10},
    {"rt/tlqr/path", "nav_msgs::msg::dds_::Path_", true, true, 10},
    {"rt/tlqr/tube", "visualization_msgs::msg::dds_::MarkerArray_", true, false, 10},
    {"rt/tlqr/replan_event", "tlqr_msgs::msg::dds_::ReplanEvent_", true, false, 10},
    {"rt/tlqr/tracking", "tlqr_msgs::msg::dds_::TrackingReport_", false, false, 10},
    {"ros_discovery_info", "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_", true, true, 1},
};


class Ros2Wire : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("CYCLONEDDS_URI");
    std::vector<std::string> argv{TLQR_SERVER_EXE, "--domain", std::to_string(domain_), "--log-level", "debug",
                                  "--workers", "1", "--ros2"};
    for (const auto& a : ExtraArgs()) argv.push_back(a);
    server_ = std::make_unique<Process>(argv, Tmp("server.log"));
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_, ""});
    native_topic_ = std::make_unique<dds::Topic<tlqr_idl_Plan>>(*participant_);
    native_ = std::make_unique<dds::Reader<tlqr_idl_Plan>>(*participant_, *native_topic_, dds::qos::PlanReader());
    client_ = std::make_unique<client::Client>(*participant_, client::ClientOptions{"native-client"});
    ASSERT_TRUE(client_->WaitForServer(std::chrono::seconds(60))) << server_->Log();
  }
  void TearDown() override {
    client_.reset();
    native_.reset();
    native_topic_.reset();
    if (HasFailure() && server_) std::cerr << "---- server log ----\n" << server_->Log();
  }
  dds_entity_t pp() const { return participant_->get(); }
  virtual std::vector<std::string> ExtraArgs() { return {}; }

  /// The server's endpoints on the topics of kExpected, from the discovery data; checks
  /// each against kExpected and returns them by topic (`participant`: the server's GUID).
  std::map<std::string, Endpoint> ExpectEndpoints(std::string* participant_out) {
    std::set<std::string> pub_topics, sub_topics;
    for (const auto& e : kExpected) (e.writer ? pub_topics : sub_topics).insert(e.topic);
    const auto pubs = Discovered(pp(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, pub_topics, pub_topics.size());
    const auto subs = Discovered(pp(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, sub_topics, sub_topics.size());
    std::map<std::string, Endpoint> all;
    for (const auto& e : pubs) all[e.topic] = e;
    for (const auto& e : subs) all[e.topic] = e;
    std::string participant;
    for (const auto& x : kExpected) {
      SCOPED_TRACE(x.topic);
      if (!all.count(x.topic)) {
        ADD_FAILURE() << "the server has no " << (x.writer ? "writer" : "reader") << " on " << x.topic;
        continue;
      }
      const Endpoint& e = all[x.topic];
      std::cout << (x.writer ? "writer " : "reader ") << e.topic << "  type " << e.type << "  "
                << (e.reliability == DDS_RELIABILITY_RELIABLE ? "reliable" : "best-effort") << ", "
                << (e.durability == DDS_DURABILITY_TRANSIENT_LOCAL ? "transient-local" : "volatile")
                << (e.has_history ? ", keep last " + std::to_string(e.depth) : std::string(", history not announced"))
                << ", representation " << (e.representations.empty() ? -1 : e.representations[0]) << "\n";
      EXPECT_EQ(e.type, x.type);
      EXPECT_EQ(e.reliability, DDS_RELIABILITY_RELIABLE);
      EXPECT_EQ(e.durability, x.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
      if (e.has_history) {
        EXPECT_EQ(e.history, DDS_HISTORY_KEEP_LAST);
        EXPECT_EQ(e.depth, x.depth);
      }
      EXPECT_EQ(e.representations, std::vector<dds_data_representation_id_t>{DDS_DATA_REPRESENTATION_XCDR1});
      if (participant.empty()) participant = e.participant;
      EXPECT_EQ(e.participant, participant) << "all on the server's one participant";
    }
    *participant_out = participant;
    return all;
  }

  /// The ros_discovery_info sample: the participant `participant` with one node, /tlqr_server,
  /// whose readers and writers are the door's endpoints of `all`. Humble: a 24-octet Gid, the
  /// GUID then 8 zero octets.
  void ExpectGraphEntry(std::map<std::string, Endpoint>& all, const std::string& participant, bool humble) {
    // Humble's layout under rmw_dds_common's type name (the reader's type only checks the
    // sample's layout when it arrives; the values are Foxglove's).
    static const dds_topic_descriptor_t humble_type = [] {
      dds_topic_descriptor_t d = tlqr_humble_rmw_dds_common_dds__ParticipantEntitiesInfo__desc;
      d.m_typename = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";
      return d;
    }();
    RawReader graph(pp(), humble ? &humble_type : &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                    "ros_discovery_info", true);
    const std::string bytes = graph.WaitUntil([&](const std::string&) { return true; });
    ASSERT_FALSE(bytes.empty());
    const Json info = Decode("rmw_dds_common/msg/ParticipantEntitiesInfo", bytes, "graph", false, humble)["message"];
    auto gid_hex = [&](const Json& gid) {
      std::string s;
      EXPECT_EQ(gid["data"].size(), humble ? 24u : 16u);
      for (std::size_t i = 0; i < gid["data"].size(); ++i) {
        const auto b = static_cast<unsigned char>(gid["data"][i].get<int>());
        if (i < 16) {
          s += Hex(&b, 1);
        } else {
          EXPECT_EQ(b, 0) << "octet " << i << " of a Humble Gid";
        }
      }
      return s;
    };
    EXPECT_EQ(gid_hex(info["gid"]), participant);
    ASSERT_EQ(info["node_entities_info_seq"].size(), 1u);
    const Json& node = info["node_entities_info_seq"][0];
    EXPECT_EQ(node["node_namespace"], "/");
    EXPECT_EQ(node["node_name"], "tlqr_server");
    std::set<std::string> writers, readers;
    for (const auto& g : node["writer_gid_seq"]) writers.insert(gid_hex(g));
    for (const auto& g : node["reader_gid_seq"]) readers.insert(gid_hex(g));
    for (const auto& x : kExpected) {
      if (std::string(x.topic) == "ros_discovery_info") continue;
      EXPECT_TRUE((x.writer ? writers : readers).count(all[x.topic].guid)) << x.topic << " not in the node's entities";
    }
  }

  /// The server's own tlqr/plan sample of (client, request id, revision).
  std::optional<dds::PlanMessage> NativePlan(const std::string& client, const std::string& request_id,
                                             int revision = 0) {
    const auto deadline = Clock::now() + kWait;
    while (Clock::now() < deadline) {
      native_->Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
        auto m = dds::ToPlanMessage(s);
        native_plans_.push_back(std::move(m));
      });
      for (const auto& m : native_plans_) {
        if (m.client_id == client && m.request_id == request_id && m.plan.revision == revision) return m;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polls the reader
    }
    return std::nullopt;
  }

  static Json Request(const std::string& client, double gx, double gy) {
    return {{"request",
             {{"client_id", client},
              {"model", "unicycle"},
              {"start", {0.0, 0.0, 0.0}},
              {"goal", {gx, gy, 0.0}},
              {"horizon", 10},
              {"dt", {{"sec", 0}, {"nanosec", 500000000}}},
              {"initial_guess", "interpolate"},
              {"noise_eps", 0.05},
              {"replan_threshold", 0.05}}}};
  }

  DdsDomain dds_domain_;
  const int domain_ = dds_domain_.id();
  std::unique_ptr<Process> server_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<client::Client> client_;
  std::unique_ptr<dds::Topic<tlqr_idl_Plan>> native_topic_;
  std::unique_ptr<dds::Reader<tlqr_idl_Plan>> native_;
  std::vector<dds::PlanMessage> native_plans_;
};

constexpr std::uint64_t kGuid = 0x1122334455667788ull;

void ExpectPolicyIs(const Json& policy, const dds::PlanMessage& native) {
  const Plan& p = native.plan;
  EXPECT_EQ(policy["status"], "ok");
  EXPECT_EQ(policy["client_id"], native.client_id);
  EXPECT_EQ(policy["request_id"], native.request_id);
  EXPECT_EQ(policy["plan_id"], p.plan_id);
  EXPECT_EQ(policy["revision"], p.revision);
  EXPECT_EQ(policy["start_step"], p.start_step);
  EXPECT_EQ(policy["model"], p.model);
  EXPECT_EQ(policy["nx"], p.nx);
  EXPECT_EQ(policy["nu"], p.nu);
  EXPECT_EQ(policy["horizon"], p.horizon);
  EXPECT_EQ(policy["cost"].get<double>(), p.cost);
  EXPECT_EQ(policy["server_id"], native.server_id);
  EXPECT_EQ(policy["search_ms"].get<double>(), p.details.search_ms);
  EXPECT_EQ(policy["stop_reason"], p.details.stop_reason);
  EXPECT_NEAR(policy["dt"]["sec"].get<double>() + policy["dt"]["nsec"].get<double>() * 1e-9, p.dt, 1e-9);
  ASSERT_EQ(policy["states"].size(), static_cast<std::size_t>(p.nx * (p.horizon + 1)));
  for (int t = 0; t <= p.horizon; ++t) {
    for (int i = 0; i < p.nx; ++i) EXPECT_EQ(policy["states"][t * p.nx + i].get<double>(), p.nominal.states(i, t));
  }
  ASSERT_EQ(policy["controls"].size(), static_cast<std::size_t>(p.nu * p.horizon));
  for (int t = 0; t < p.horizon; ++t) {
    for (int j = 0; j < p.nu; ++j) EXPECT_EQ(policy["controls"][t * p.nu + j].get<double>(), p.nominal.controls(j, t));
  }
  ASSERT_EQ(policy["gains"].size(), static_cast<std::size_t>(p.horizon * p.nu * p.nx));
  for (int t = 0; t < p.horizon; ++t) {
    const auto L = p.gains[static_cast<std::size_t>(t)];
    for (int j = 0; j < p.nu; ++j) {
      for (int i = 0; i < p.nx; ++i) EXPECT_EQ(policy["gains"][(t * p.nu + j) * p.nx + i].get<double>(), L(j, i));
    }
  }
  ASSERT_TRUE(p.covariance.has_value());
  ASSERT_EQ(policy["covariance"].size(), static_cast<std::size_t>((p.horizon + 1) * p.nx * p.nx));
  for (int t = 0; t <= p.horizon; ++t) {
    for (int i = 0; i < p.nx; ++i) {
      for (int k = 0; k < p.nx; ++k) {
        EXPECT_EQ(policy["covariance"][(t * p.nx + i) * p.nx + k].get<double>(), (*p.covariance)[t](i, k));
      }
    }
  }
}

TEST_F(Ros2Wire, PlanServiceAnswersAFoxgloveRequestWithTheHeaderEchoedAndThePlanOnEveryTopic) {
  RawReader replies(pp(), &tlqr_msgs_srv_dds__Plan_Response__desc, "rr/tlqr/planReply");
  RawReader policies(pp(), &tlqr_msgs_msg_dds__Policy__desc, "rt/tlqr/policy", true);
  RawReader paths(pp(), &nav_msgs_msg_dds__Path__desc, "rt/tlqr/path", true);
  RawReader tubes(pp(), &visualization_msgs_msg_dds__MarkerArray__desc, "rt/tlqr/tube");
  RawWriter requests(pp(), &tlqr_msgs_srv_dds__Plan_Request__desc, "rq/tlqr/planRequest");
  ASSERT_TRUE(requests.WaitForReader());
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", Request("robot1", 3, 1), "request", {{kGuid, 7}}));
  // A native client of the same server at the same time.
  const dds::PlanMessage native_reply = client_->RequestPlan(testing::SmallUnicycleRequest(2, 2));
  EXPECT_EQ(native_reply.plan.status, Status::kOk) << native_reply.plan.message;

  const auto& got = replies.WaitFor(1);
  ASSERT_EQ(got.size(), 1u);
  const Json reply = Decode("tlqr_msgs/srv/Plan_Response", got[0], "reply", /*service=*/true);
  // Encapsulation CDR_LE (0x0001: XCDR1, final types); the options bytes may count the
  // padding at the end (DDS-XTypes 1.3, 7.6.3.1.2), which readers ignore.
  EXPECT_EQ(reply["encapsulation"][0], 0);
  EXPECT_EQ(reply["encapsulation"][1], 1);
  EXPECT_EQ(reply["request_header"]["guid"], std::to_string(kGuid));
  EXPECT_EQ(reply["request_header"]["seq"], "7");
  // request_id: the header's sequence number (the request gave none).
  const auto native = NativePlan("robot1", "7");
  ASSERT_TRUE(native.has_value());
  ExpectPolicyIs(reply["message"]["policy"], *native);
  EXPECT_EQ(reply["message"]["policy"]["header"]["frame_id"], "map");

  // rt/tlqr/policy: the same plan (latched), and the native client's.
  const std::string policy_bytes = policies.WaitUntil([&](const std::string& b) {
    return Decode("tlqr_msgs/msg/Policy", b, "policy-probe")["message"]["client_id"] == "robot1";
  });
  ASSERT_FALSE(policy_bytes.empty());
  ExpectPolicyIs(Decode("tlqr_msgs/msg/Policy", policy_bytes, "policy")["message"], *native);

  // rt/tlqr/path: a pose per step at the nominal (px, py), heading along the path.
  const Plan& p = native->plan;
  const std::string path_bytes = paths.WaitUntil([&](const std::string& b) {
    const Json m = Decode("nav_msgs/msg/Path", b, "path-probe")["message"];
    return m["poses"].size() == static_cast<std::size_t>(p.horizon + 1) &&
           m["poses"][p.horizon]["pose"]["position"]["x"].get<double>() == p.nominal.states(0, p.horizon);
  });
  ASSERT_FALSE(path_bytes.empty());
  const Json path = Decode("nav_msgs/msg/Path", path_bytes, "path")["message"];
  EXPECT_EQ(path["header"]["frame_id"], "map");
  for (int t = 0; t <= p.horizon; ++t) {
    const Json& pose = path["poses"][t]["pose"];
    EXPECT_EQ(pose["position"]["x"].get<double>(), p.nominal.states(0, t));
    EXPECT_EQ(pose["position"]["y"].get<double>(), p.nominal.states(1, t));
    const double qz = pose["orientation"]["z"].get<double>(), qw = pose["orientation"]["w"].get<double>();
    EXPECT_NEAR(qz * qz + qw * qw, 1.0, 1e-12);
    if (t < p.horizon) {
      const double dx = p.nominal.states(0, t + 1) - p.nominal.states(0, t);
      const double dy = p.nominal.states(1, t + 1) - p.nominal.states(1, t);
      if (std::hypot(dx, dy) > 1e-9) {
        // The heading's direction (cos, sin) = (qw^2 - qz^2, 2 qw qz) points along the step.
        EXPECT_NEAR((qw * qw - qz * qz) * dy - (2 * qw * qz) * dx, 0.0, 1e-9) << "pose " << t;
        EXPECT_GT((qw * qw - qz * qz) * dx + (2 * qw * qz) * dy, 0.0) << "pose " << t;
      }
    }
  }

  // rt/tlqr/tube: per step, a flat cylinder at the nominal position whose diameters are
  // 4 sqrt(eigenvalues) of the (px, py) covariance block (2 sigma each way).
  const std::string tube_bytes = tubes.WaitUntil([&](const std::string& b) {
    const Json m = Decode("visualization_msgs/msg/MarkerArray", b, "tube-probe")["message"];
    return !m["markers"].empty() && m["markers"][0]["ns"] == "tlqr_tube/robot1";
  });
  ASSERT_FALSE(tube_bytes.empty());
  const Json tube = Decode("visualization_msgs/msg/MarkerArray", tube_bytes, "tube")["message"];
  ASSERT_EQ(tube["markers"].size(), static_cast<std::size_t>(p.horizon + 1));
  for (int t = 0; t <= p.horizon; ++t) {
    const Json& k = tube["markers"][t];
    EXPECT_EQ(k["id"], t);
    EXPECT_EQ(k["type"], 3);    // CYLINDER
    EXPECT_EQ(k["action"], 0);  // ADD
    EXPECT_EQ(k["header"]["frame_id"], "map");
    EXPECT_EQ(k["pose"]["position"]["x"].get<double>(), p.nominal.states(0, t));
    EXPECT_EQ(k["pose"]["position"]["y"].get<double>(), p.nominal.states(1, t));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig((*p.covariance)[t].topLeftCorner<2, 2>().eval());
    const double major = 4 * std::sqrt(std::max(eig.eigenvalues()(1), 0.0));
    const double minor = 4 * std::sqrt(std::max(eig.eigenvalues()(0), 0.0));
    EXPECT_NEAR(k["scale"]["x"].get<double>(), major, 1e-9 + 1e-9 * major) << "marker " << t;
    EXPECT_NEAR(k["scale"]["y"].get<double>(), minor, 1e-9 + 1e-9 * major) << "marker " << t;
    // The major axis along the major eigenvector.
    const double yaw = 2 * std::atan2(k["pose"]["orientation"]["z"].get<double>(), k["pose"]["orientation"]["w"].get<double>());
    const Eigen::Vector2d v = eig.eigenvectors().col(1);
    if (major - minor > 1e-6) {
      EXPECT_NEAR(std::abs(std::cos(yaw) * v(1) - std::sin(yaw) * v(0)), 0.0, 1e-6);
    }
  }
}

TEST_F(Ros2Wire, ABadRequestGetsInvalidRequestWithAMessageExactlyOnce) {
  RawReader replies(pp(), &tlqr_msgs_srv_dds__Plan_Response__desc, "rr/tlqr/planReply");
  RawWriter requests(pp(), &tlqr_msgs_srv_dds__Plan_Request__desc, "rq/tlqr/planRequest");
  ASSERT_TRUE(requests.WaitForReader());
  // Refused by the ROS 2 mapping (two names, one value), by the validator (no model), and a
  // good one: replies on one writer-reader pair arrive in order, so when the third is in
  // the first two came exactly once.
  Json mismatch = Request("bad1", 1, 1);
  mismatch["request"]["model_param_names"] = {"wheelbase", "mass"};
  mismatch["request"]["model_param_values"] = {0.5};
  Json no_model = Request("bad2", 1, 1);
  no_model["request"]["model"] = "";
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", mismatch, "mismatch", {{kGuid, 1}}));
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", no_model, "no-model", {{kGuid, 2}}));
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", Request("good", 1, 1), "good", {{kGuid, 3}}));
  std::map<std::string, Json> by_seq;
  std::map<std::string, int> count;
  replies.WaitUntil([&](const std::string& b) {
    const Json r = Decode("tlqr_msgs/srv/Plan_Response", b, "reply-" + std::to_string(by_seq.size()), true);
    const std::string seq = r["request_header"]["seq"];
    EXPECT_EQ(r["request_header"]["guid"], std::to_string(kGuid));
    by_seq[seq] = r["message"]["policy"];
    ++count[seq];
    return by_seq.count("3") > 0;
  });
  ASSERT_EQ(by_seq.size(), 3u);
  EXPECT_EQ(count["1"], 1);
  EXPECT_EQ(count["2"], 1);
  EXPECT_EQ(by_seq["1"]["status"], "invalid_request");
  EXPECT_NE(by_seq["1"]["message"].get<std::string>().find("model_param_values"), std::string::npos)
      << by_seq["1"]["message"];
  EXPECT_EQ(by_seq["2"]["status"], "invalid_request");
  EXPECT_NE(by_seq["2"]["message"].get<std::string>().find("model"), std::string::npos) << by_seq["2"]["message"];
  EXPECT_EQ(by_seq["3"]["status"], "ok") << by_seq["3"]["message"];
}

/// The paper scenario (docs/problem.md) as a ROS 2 request: riccati from zero controls, one
/// start (the same iterations whatever the machine's speed), with the tube.
Json PaperCarRequest(const std::string& client) {
  return {{"request",
           {{"client_id", client},
            {"model", "car"},
            {"start", {-1.5, 0.5, 0.0}},
            {"goal", {-0.5, 1.0, 0.0}},
            {"horizon", 20},
            {"dt", {{"sec", 0}, {"nanosec", 700000000}}},
            {"solver", "riccati"},
            {"initial_guess", "zero"},
            {"starts", 1},
            {"noise_eps", 0.01}}}};
}

/// The same with the car written out (docs/models.md "Models defined in the request").
Json DefinedCarRequest(const std::string& client) {
  Json r = PaperCarRequest(client);
  r["request"]["model"] = "";
  r["request"]["model_definition"] = {
      {"states", {"px", "py", "theta"}},
      {"controls", {"v", "phi"}},
      {"parameter_names", {"L"}},
      {"parameter_values", {0.5}},
      {"dynamics", {"v*cos(theta)", "v*sin(theta)", "v*tan(phi)/L"}},
      {"time", "continuous"},
      {"dt", {{"sec", 0}, {"nanosec", 700000000}}},
      {"u_min", {-0.6, -1.5}},
      {"u_max", {0.6, 1.5}},
      {"angles", {"theta"}}};
  return r;
}

TEST_F(Ros2Wire, AClientDefiningThePaperCarGetsThePlanOfTheNamedCar) {
  RawReader replies(pp(), &tlqr_msgs_srv_dds__Plan_Response__desc, "rr/tlqr/planReply");
  RawWriter requests(pp(), &tlqr_msgs_srv_dds__Plan_Request__desc, "rq/tlqr/planRequest");
  ASSERT_TRUE(requests.WaitForReader());
  Json mismatch = DefinedCarRequest("defined-bad1");
  mismatch["request"]["model_definition"]["parameter_values"] = {0.5, 1.0};
  Json unknown = DefinedCarRequest("defined-bad2");
  unknown["request"]["model_definition"]["dynamics"][2] = "v*tan(phi)/wheelbase";
  Json both = DefinedCarRequest("defined-bad3");
  both["request"]["model"] = "car";
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", PaperCarRequest("named-car"), "named", {{kGuid, 21}}));
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", DefinedCarRequest("defined-car"), "defined", {{kGuid, 22}}));
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", mismatch, "mismatch", {{kGuid, 23}}));
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", unknown, "unknown", {{kGuid, 24}}));
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", both, "both", {{kGuid, 25}}));
  std::map<std::string, Json> by_seq;
  replies.WaitUntil([&](const std::string& b) {
    const Json r = Decode("tlqr_msgs/srv/Plan_Response", b, "reply-" + std::to_string(by_seq.size()), true);
    by_seq[r["request_header"]["seq"]] = r["message"]["policy"];
    return by_seq.size() == 5;
  });
  ASSERT_EQ(by_seq.size(), 5u);
  const Json& named = by_seq["21"];
  const Json& defined = by_seq["22"];
  ASSERT_EQ(named["status"], "ok") << named["message"];
  ASSERT_EQ(defined["status"], "ok") << defined["message"];
  EXPECT_EQ(named["model"], "car");
  EXPECT_EQ(defined["model"], "model_definition");
  EXPECT_NEAR(defined["dt"]["sec"].get<double>() + defined["dt"]["nsec"].get<double>() * 1e-9, 0.7, 1e-9);
  // The defined car's policy is the plan the server published natively, field by field.
  const auto native = NativePlan("defined-car", "22");
  ASSERT_TRUE(native.has_value());
  ExpectPolicyIs(defined, *native);
  EXPECT_EQ(named["iterations"], defined["iterations"]);
  EXPECT_NEAR(named["cost"].get<double>(), defined["cost"].get<double>(), 1e-9);
  for (const char* field : {"states", "controls", "gains", "covariance"}) {
    ASSERT_EQ(named[field].size(), defined[field].size()) << field;
    ASSERT_FALSE(named[field].empty()) << field;
    for (std::size_t i = 0; i < named[field].size(); ++i) {
      EXPECT_NEAR(named[field][i].get<double>(), defined[field][i].get<double>(), 1e-9) << field << "[" << i << "]";
    }
  }
  // Malformed definitions: refused by the ROS 2 mapping (two values for one name, a model
  // named too) and by the validator (an unknown symbol), naming the field.
  auto refused = [&](const std::string& seq, const std::string& text) {
    EXPECT_EQ(by_seq[seq]["status"], "invalid_request") << seq;
    EXPECT_NE(by_seq[seq]["message"].get<std::string>().find(text), std::string::npos) << by_seq[seq]["message"];
  };
  refused("23", "model_definition.parameter_names, parameter_values: 1 names and 2 values");
  refused("24", "model_definition.dynamics[2] (theta) 'v*tan(phi)/wheelbase': unknown symbol 'wheelbase'");
  refused("25", "give either a model name or a model_definition");
}

TEST_F(Ros2Wire, ATrackingReportOnTheRosTopicMakesTheMonitorReplan) {
  RawReader replies(pp(), &tlqr_msgs_srv_dds__Plan_Response__desc, "rr/tlqr/planReply");
  RawReader policies(pp(), &tlqr_msgs_msg_dds__Policy__desc, "rt/tlqr/policy", true);
  RawReader events(pp(), &tlqr_msgs_msg_dds__ReplanEvent__desc, "rt/tlqr/replan_event");
  RawWriter requests(pp(), &tlqr_msgs_srv_dds__Plan_Request__desc, "rq/tlqr/planRequest");
  RawWriter tracking(pp(), &tlqr_msgs_msg_dds__TrackingReport__desc, "rt/tlqr/tracking");
  ASSERT_TRUE(requests.WaitForReader());
  ASSERT_TRUE(tracking.WaitForReader());
  requests.Write(Encode("tlqr_msgs/srv/Plan_Request", Request("tracker", 3, 1), "request", {{kGuid, 11}}));
  ASSERT_EQ(replies.WaitFor(1).size(), 1u);
  const auto plan = NativePlan("tracker", "11");
  ASSERT_TRUE(plan.has_value());
  ASSERT_EQ(plan->plan.status, Status::kOk);
  // Step 2, half a metre off the nominal in y: far above the threshold (0.05).
  Json report = {{"client_id", "tracker"}, {"plan_id", plan->plan.plan_id}, {"revision", 0}, {"step", 2},
                 {"state", {plan->plan.nominal.states(0, 2), plan->plan.nominal.states(1, 2) + 0.5,
                            plan->plan.nominal.states(2, 2)}},
                 {"error", 0.5}};
  tracking.Write(Encode("tlqr_msgs/msg/TrackingReport", report, "report"));
  const std::string event = events.WaitUntil([&](const std::string& b) {
    return Decode("tlqr_msgs/msg/ReplanEvent", b, "event-probe")["message"]["kind"] == "published";
  });
  ASSERT_FALSE(event.empty()) << "no replan published";
  const Json e = Decode("tlqr_msgs/msg/ReplanEvent", event, "event")["message"];
  EXPECT_EQ(e["client_id"], "tracker");
  EXPECT_EQ(e["plan_id"], plan->plan.plan_id);
  EXPECT_EQ(e["from_revision"], 0);
  EXPECT_EQ(e["to_revision"], 1);
  EXPECT_EQ(e["step"], 2);
  const auto revision = NativePlan("tracker", "11", 1);
  ASSERT_TRUE(revision.has_value());
  const std::string bytes = policies.WaitUntil([&](const std::string& b) {
    const Json m = Decode("tlqr_msgs/msg/Policy", b, "policy-probe")["message"];
    return m["client_id"] == "tracker" && m["revision"] == 1;
  });
  ASSERT_FALSE(bytes.empty());
  const Json policy = Decode("tlqr_msgs/msg/Policy", bytes, "policy")["message"];
  EXPECT_EQ(policy["start_step"], 2);
  EXPECT_EQ(policy["states"][1].get<double>(), plan->plan.nominal.states(1, 2) + 0.5);  // from the reported state
  ExpectPolicyIs(policy, *revision);
}

TEST_F(Ros2Wire, DiscoveredEndpointsHaveRmwCycloneddsNamesTypesQosAndRepresentation) {
  std::string participant;
  auto all = ExpectEndpoints(&participant);
  ASSERT_FALSE(participant.empty());
  // ros_discovery_info: the server's participant with one node, /tlqr_server, listing the
  // door's readers and writers by GUID (rmw_dds_common Gid: the 16-octet GUID).
  ExpectGraphEntry(all, participant, /*humble=*/false);
}

/// The same server configured for ROS 2 Humble ([ros2] distro = "humble").
class Ros2WireHumble : public Ros2Wire {
 protected:
  std::vector<std::string> ExtraArgs() override {
    const std::string path = Tmp("humble.toml");
    std::ofstream(path) << "[ros2]\nenabled = true\ndistro = \"humble\"\n";
    return {"--config", path};
  }
};

TEST_F(Ros2WireHumble, TheGraphEntryHasHumbleGidsAndTheEndpointsAreTheSame) {
  std::string participant;
  auto all = ExpectEndpoints(&participant);
  ASSERT_FALSE(participant.empty());
  ExpectGraphEntry(all, participant, /*humble=*/true);
}

}  // namespace
}  // namespace tlqr::testing
