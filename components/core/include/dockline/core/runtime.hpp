#pragma once
// The process-wide runtime: one DDS participant per process, the topic cache,
// the intra-process bus and the clock. Components reach it through their Context.
#include <dds/dds.h>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "dockline/core/clock.hpp"

namespace dockline {

class IntraBus;
class Executor;

struct RuntimeOptions {
  std::optional<int> domain_id;   // default: $ROS_DOMAIN_ID, else 0
  std::string process_name;       // for logs and heartbeats (default: executable name)
  ClockSource clock = ClockSource::Wall;
};

class Runtime {
 public:
  // Creates the runtime (and its participant). Call once, before anything else
  // touches DDS; a later call with different options throws.
  static Runtime& init(const RuntimeOptions& opts = {});
  static Runtime& get();             // init({}) on first use
  static bool initialised();
  static void shutdown();            // deletes the participant (tests, end of main)

  dds_entity_t participant() const { return participant_; }
  int domain_id() const { return domain_; }
  // The enclave whose credentials this participant uses (DDS Security on), else empty.
  const std::string& secure_enclave() const { return secure_enclave_; }
  const std::string& process_name() const { return opts_.process_name; }
  const std::string& host() const { return host_; }
  int pid() const { return pid_; }
  Clock& clock() { return *clock_; }
  IntraBus& bus() { return *bus_; }
  // The DDS topic for `dds_name`, created once per process.
  dds_entity_t topic(const std::string& dds_name, const dds_topic_descriptor_t* desc);

  ~Runtime();

 private:
  explicit Runtime(const RuntimeOptions& opts);
  void start_sim_clock();

  RuntimeOptions opts_;
  int domain_ = 0;
  dds_entity_t participant_ = 0;
  std::string secure_enclave_;
  std::string host_;
  int pid_ = 0;
  std::unique_ptr<Clock> clock_;
  std::unique_ptr<IntraBus> bus_;
  std::mutex topics_m_;
  std::map<std::string, dds_entity_t> topics_;
  // Follows /clock when the clock source is Sim.
  struct SimClockFollower;
  std::unique_ptr<SimClockFollower> sim_follower_;
};

// Reads the domain id from $ROS_DOMAIN_ID (0 when unset); throws on a bad value.
int domain_from_env();
// The text of an error creating a participant, with hints (config, sysctls).
std::string participant_error_hint(int domain, dds_return_t rc);

}  // namespace dockline
