#include "dockline/core/runtime.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "dockline/base/error.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime_topics.hpp"
#include "dockline/core/security.hpp"

namespace dockline {

namespace {
std::mutex g_m;
std::unique_ptr<Runtime> g_rt;

std::string exe_name() {
  std::ifstream f("/proc/self/comm");
  std::string s;
  std::getline(f, s);
  return s.empty() ? "dockline" : s;
}

long read_sysctl(const char* path) {
  std::ifstream f(path);
  long v = -1;
  f >> v;
  return v;
}
}  // namespace

struct Runtime::SimClockFollower {
  explicit SimClockFollower(Clock& c)
      : exec("clock", c),
        sub(topics::kClock.name, topics::kClock.qos, exec,
            [&c](const MsgPtr<topics::m::Clock>& m) { c.set_sim_time(m->time_ns); }) {
    exec.start_thread();
  }
  ~SimClockFollower() { exec.stop(); }
  Executor exec;
  Subscription<topics::m::Clock> sub;
};

int domain_from_env() {
  const char* s = std::getenv("ROS_DOMAIN_ID");
  if (!s || !*s) return 0;
  char* end = nullptr;
  long v = std::strtol(s, &end, 10);
  if (*end != '\0' || v < 0 || v > 232)
    throw Error(std::string("ROS_DOMAIN_ID='") + s + "' is not a domain id (0..232)");
  return static_cast<int>(v);
}

std::string participant_error_hint(int domain, dds_return_t rc) {
  std::string msg = "cannot create the DDS participant on domain " + std::to_string(domain) + ": " +
                    dds_strretcode(rc);
  const char* uri = std::getenv("CYCLONEDDS_URI");
  msg += std::string(" (CYCLONEDDS_URI=") + (uri ? uri : "<unset>") + ")";
  long rmem = read_sysctl("/proc/sys/net/core/rmem_max");
  long wmem = read_sysctl("/proc/sys/net/core/wmem_max");
  msg += ". Check the Cyclone log for the reason. If the configuration asks for socket buffers "
         "(SocketReceiveBufferSize/SocketSendBufferSize min=...) larger than the kernel allows, raise "
         "net.core.rmem_max (now " + std::to_string(rmem) + ") and net.core.wmem_max (now " +
         std::to_string(wmem) + ") as root, e.g. `sysctl -w net.core.rmem_max=33554432 "
         "net.core.wmem_max=33554432` (tools/setup.sh does this where permitted)";
  return msg;
}

Runtime::Runtime(const RuntimeOptions& opts) : opts_(opts) {
  if (opts_.process_name.empty()) opts_.process_name = exe_name();
  domain_ = opts_.domain_id ? *opts_.domain_id : domain_from_env();
  char hn[256] = {0};
  gethostname(hn, sizeof hn - 1);
  host_ = hn;
  pid_ = static_cast<int>(getpid());
  clock_ = std::make_unique<Clock>(opts_.clock);
  bus_ = std::make_unique<IntraBus>();
  // DDS Security from the environment (ROS_SECURITY_*; security.hpp).
  const auto sec = security::from_environment();
  dds_qos_t* pq = dds_create_qos();
  if (sec.enabled) {
    if (auto why = security::apply(sec, pq)) {
      dds_delete_qos(pq);
      if (sec.enforce) throw Error("DDS Security (ROS_SECURITY_STRATEGY=Enforce): " + *why);
      std::fprintf(stderr, "warning: DDS Security is enabled but not in effect (Permissive): %s\n", why->c_str());
      pq = dds_create_qos();
    } else {
      secure_enclave_ = sec.enclave;
      std::fprintf(stderr, "DDS Security: enclave %s (%s)%s\n", sec.enclave.c_str(), sec.enclave_dir.c_str(),
                   sec.enforce ? ", enforced" : "");
    }
  }
  participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_), pq, nullptr);
  dds_delete_qos(pq);
  if (participant_ < 0 && !secure_enclave_.empty())
    throw Error("cannot create the DDS participant on domain " + std::to_string(domain_) + " with the credentials of enclave " +
                secure_enclave_ + " (" + sec.enclave_dir + "): " + dds_strretcode(participant_) +
                ". Cyclone refuses a certificate or a signed document it cannot verify (wrong CA, expired, "
                "a permissions file whose subject is not the certificate's); its log says which");
  if (participant_ < 0) throw Error(participant_error_hint(domain_, participant_));
}

Runtime::~Runtime() {
  lockstep::detail::stop_agent();
  sim_follower_.reset();
  if (participant_ > 0) dds_delete(participant_);
}

void Runtime::start_sim_clock() {
  if (opts_.clock != ClockSource::Sim) return;
  // In lockstep the world's probes set the clock (each step's samples are handled before
  // the time moves on); /clock is then only for tools.
  if (lockstep::requested()) lockstep::detail::start_agent();
  else if (!sim_follower_) sim_follower_ = std::make_unique<SimClockFollower>(*clock_);
}

Runtime& Runtime::init(const RuntimeOptions& opts) {
  std::unique_lock lk(g_m);
  if (g_rt) {
    if ((opts.domain_id && *opts.domain_id != g_rt->domain_) || opts.clock != g_rt->opts_.clock)
      throw Error("the DDS runtime of this process was already started with other options");
    return *g_rt;
  }
  g_rt.reset(new Runtime(opts));
  lk.unlock();
  g_rt->start_sim_clock();
  return *g_rt;
}

Runtime& Runtime::get() {
  {
    std::lock_guard lk(g_m);
    if (g_rt) return *g_rt;
  }
  return init({});
}

bool Runtime::initialised() {
  std::lock_guard lk(g_m);
  return g_rt != nullptr;
}

void Runtime::shutdown() {
  std::unique_ptr<Runtime> rt;
  {
    std::lock_guard lk(g_m);
    rt = std::move(g_rt);
  }
}

dds_entity_t Runtime::topic(const std::string& dds_name, const dds_topic_descriptor_t* desc) {
  std::lock_guard lk(topics_m_);
  auto it = topics_.find(dds_name);
  if (it != topics_.end()) return it->second;
  dds_entity_t t = dds_create_topic(participant_, desc, dds_name.c_str(), nullptr, nullptr);
  if (t < 0)
    throw Error("cannot create DDS topic '" + dds_name + "' of type " + desc->m_typename + ": " + dds_strretcode(t));
  topics_[dds_name] = t;
  return t;
}

}  // namespace dockline
