// The Oculus M-series backend of sonar_driver::SonarDriver (`backend: oculus`): a TCP
// client of the sonar's data port, opened by address (never by broadcast). Its thread
// connects (with back-off after a loss), sends the SimpleFire configuration, cuts the
// stream into messages (oculus::Framer) and keeps the newest decoded ping; malformed or
// truncated messages are dropped and counted. The sonar's UDP status (port 52102) is
// listened for, from that address only, to learn its part number and range limits.
//
// In lockstep (SIL with simulated time) every tick fires once and waits, in wall time,
// for the ping rendered at or after the tick's simulated time (the simulator's Oculus
// server stamps v2 pings' pingStartTime with it), firing again for an older one.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include "dockline/base/error.hpp"
#include "dockline/base/params.hpp"
#include "dockline/core/component.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/sonar_driver/oculus.hpp"
#include "dockline/sonar_driver/sonar_backend.hpp"

namespace dockline::sonar_driver {
namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Range limits per part number (Blueprint's published table; unknown parts: 120 m LF, 40 m HF).
struct PartLimits {
  const char* model;
  double max_lf, max_hf;  // [m]; <= 0: no such mode
};
PartLimits part_limits(uint16_t part) {
  switch (part) {
    case 1041: case 1229: case 1217: case 1209: case 1218:
      return {"M370s", 200, -1};
    case 1032: case 1134: case 1135:
      return {"M750d", 120, 40};
    case 1042: case 1219: case 1228:
      return {"M1200d", 40, 10};
    case 1220: case 1221:
      return {"N1200s", -1, 10};
    default:
      return {"unknown part", 120, 40};
  }
}

// The smallest PingRate setting whose maximum is at least hz.
uint8_t rate_setting(double hz) {
  const uint8_t order[] = {oculus::kRateLowest, oculus::kRateLow, oculus::kRateNormal, oculus::kRateHigh,
                           oculus::kRateHighest};
  for (uint8_t r : order)
    if (oculus::ping_rate_hz(r) >= hz - 1e-9) return r;
  return oculus::kRateHighest;
}

class OculusBackend : public SonarBackend {
 public:
  OculusBackend(Context& ctx, SonarSettings& s) : ctx_(ctx), s_(s) {
    auto& p = ctx.params();
    address_ = p.get<std::string>("oculus.address");
    if (address_.empty()) throw Error("backend 'oculus' needs the parameter 'oculus.address' (the sonar's IPv4 address)");
    in_addr a{};
    if (inet_pton(AF_INET, address_.c_str(), &a) != 1)
      throw Error("oculus.address: '" + address_ + "' is not an IPv4 address (the sonar is opened by address)");
    port_ = static_cast<uint16_t>(p.get<int64_t>("oculus.port"));
    status_port_ = static_cast<uint16_t>(p.get<int64_t>("oculus.status_port"));
    const std::string mode = p.get<std::string>("oculus.mode");
    fire_.version = static_cast<int>(p.get<int64_t>("oculus.version"));
    fire_.master_mode = mode == "low" ? 1 : 2;
    fire_.gain_percent = p.get<double>("oculus.gain_percent");
    fire_.flags = oculus::kRangeInMetres | oculus::kSimpleReturn;
    const int64_t bits = p.get<int64_t>("oculus.data_size");
    if (bits != 8 && bits != 16)
      throw Error("oculus.data_size: " + std::to_string(bits) + " bit is not one the SimpleFire message can ask for (8 or 16)");
    if (bits == 16) fire_.flags |= oculus::kData16Bit;
    if (p.get<bool>("oculus.send_gain")) fire_.flags |= oculus::kSendGain;
    if (p.get<bool>("oculus.gain_assist")) fire_.flags |= oculus::kGainAssist;
    fire_.speed_of_sound = p.get<double>("oculus.speed_of_sound");
    fire_.salinity = p.get<double>("oculus.salinity");
    fire_.gamma = static_cast<uint8_t>(p.get<int64_t>("oculus.gamma"));
    fire_.network_speed = static_cast<uint8_t>(p.get<int64_t>("oculus.network_speed"));
    // In order: the mode, then the range within that mode's limit (the part's, once its
    // status is heard; until then an unknown part's).
    check_range(part_limits(0));
    fire_.range = s.max_range;
    reconnect_min_ = p.get<double>("oculus.reconnect_min");
    reconnect_max_ = std::max(reconnect_min_, p.get<double>("oculus.reconnect_max"));
    lockstep_ = lockstep::enabled();
    if (fire_.speed_of_sound > 0) s.sound_speed = fire_.speed_of_sound;
    thread_ = std::thread([this] { run(); });
    if (status_port_) status_thread_ = std::thread([this] { listen_status(); });
  }

  ~OculusBackend() override {
    stop_ = true;
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (status_thread_.joinable()) status_thread_.join();
  }

  std::string name() const override { return "oculus"; }
  bool live() const override { return true; }
  double max_ping_rate() const override {
    // The fastest PingRate setting, and the sound's two-way travel to the range.
    return std::min(oculus::ping_rate_hz(oculus::kRateHighest), s_.sound_speed / (2 * s_.max_range));
  }

  void set_ping_rate(double hz) override {
    std::lock_guard lk(m_);
    fire_.ping_rate = rate_setting(hz);
    refire_ = true;
  }

  SonarHealth health() const override {
    std::lock_guard lk(m_);
    return health_;
  }
  uint64_t dropped() const override { return malformed_ + superseded_; }

  bool ping(uint64_t, int64_t t_ns, SonarPing& out) override {
    std::unique_lock lk(m_);
    if (lockstep_) {
      // One ping per tick, rendered for this tick's time: fire, and fire again for an older one.
      // The first waits (wall time) for the connection, so the first pings do not depend on
      // how long connecting takes; after a loss nothing waits.
      if (fd_ < 0 && !connected_once_)
        cv_.wait_for(lk, std::chrono::duration<double>(kConnectHold), [&] { return stop_ || fd_ >= 0; });
      connected_once_ = true;
      if (fd_ < 0) return false;
      for (int tries = 0; tries < 3; ++tries) {
        const uint64_t seen = received_;
        if (!send_fire_locked()) return false;  // (the receiving thread sees the loss)
        const bool got = cv_.wait_for(lk, std::chrono::seconds(2), [&] { return stop_ || received_ > seen; });
        if (stop_) return false;
        if (!got) continue;
        if (static_cast<int64_t>(std::llround(latest_.ping_start_time * 1e9)) >= t_ns || tries == 2) break;
        ++stale_;
      }
      if (!fresh_) return false;
    } else if (!fresh_) {
      return false;
    }
    fresh_ = false;
    convert(latest_, latest_stamp_, out);
    return true;
  }

 private:
  void check_range(const PartLimits& lim) const {
    const bool lf = fire_.master_mode == 1;
    const double max = lf ? lim.max_lf : lim.max_hf;
    if (max <= 0)
      throw Error(std::string("oculus.mode: ") + (lf ? "low" : "high") + " frequency is not a mode of the " + lim.model);
    if (s_.max_range > max + 1e-9)
      throw Error("range: " + std::to_string(s_.max_range) + " m is above the " + lim.model + "'s " +
                  std::to_string(max) + " m in " + (lf ? "low" : "high") + " frequency mode (oculus.mode)");
  }

  void convert(const oculus::Ping& p, int64_t stamp, SonarPing& out) {
    const int nb = p.n_beams, nr = p.n_ranges, bytes = p.bytes_per_sample();
    const int type = bytes == 1 ? CV_8UC1 : bytes == 2 ? CV_16UC1 : CV_32SC1;
    out.image.create(nr, nb, type);
    if (bytes == 3) {  // 24-bit samples widen to 32
      auto* o = reinterpret_cast<uint32_t*>(out.image.data);
      for (int r = 0; r < nr; ++r)
        for (int b = 0; b < nb; ++b) o[r * nb + b] = p.sample(r, b);
    } else {
      std::memcpy(out.image.data, p.samples.data(), p.samples.size());
    }
    out.azimuths.resize(nb);
    for (int b = 0; b < nb; ++b) out.azimuths[b] = static_cast<float>(p.bearing_rad(b));
    out.ranges.resize(nr);
    for (int r = 0; r < nr; ++r) out.ranges[r] = static_cast<float>((r + 0.5) * p.range_resolution);
    out.range_resolution = p.range_resolution;
    out.beam_width = nb > 1 ? std::abs(out.azimuths[nb - 1] - out.azimuths[0]) / (nb - 1) : 0;
    out.stamp_ns = stamp;
    out.ping_id = p.ping_id;
    SonarSettings a = s_;
    a.beams = nb;
    a.bins = nr;
    a.min_range = 0;
    a.max_range = nr * p.range_resolution;
    a.gain_db = 20 * std::log10(std::max(p.fire.gain_percent, 1e-3) / 100.0);
    a.frequency = p.frequency;
    a.sound_speed = p.speed_of_sound_used;
    if (nb > 1) a.fov_h = std::abs(out.azimuths[nb - 1] - out.azimuths[0]) + out.beam_width;
    out.actual = a;
  }

  void set_health(SonarHealth::State st, std::string why) {
    std::lock_guard lk(m_);
    if (health_.state == st && health_.reason == why) return;
    health_ = {st, why};
    if (st == SonarHealth::Ok) ctx_.log().info("oculus {}:{}: pinging", address_, port_);
    else ctx_.log().warn("oculus {}:{}: {} (retrying every {}-{} s)", address_, port_, why, reconnect_min_, reconnect_max_);
  }

  bool wait(double s) {
    std::unique_lock lk(m_);
    cv_.wait_for(lk, std::chrono::duration<double>(s), [this] { return stop_.load(); });
    return !stop_;
  }

  // Connects with a timeout; -1 and the reason when it cannot.
  int connect_once(std::string& why) {
    int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) {
      why = std::string("socket: ") + std::strerror(errno);
      return -1;
    }
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(port_);
    inet_pton(AF_INET, address_.c_str(), &sa.sin_addr);
    int rc = ::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
    if (rc < 0 && errno == EINPROGRESS) {
      pollfd pf{fd, POLLOUT, 0};
      rc = ::poll(&pf, 1, 2000);
      int err = 0;
      socklen_t len = sizeof err;
      if (rc == 1) getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      if (rc != 1 || err) {
        why = "connect: " + std::string(rc == 0 ? "timed out after 2 s" : std::strerror(err ? err : errno));
        ::close(fd);
        return -1;
      }
    } else if (rc < 0) {
      why = std::string("connect: ") + std::strerror(errno);
      ::close(fd);
      return -1;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
  }

  // Sends the configuration as a SimpleFire (m_ held, so a tick and the thread never
  // interleave their bytes); false when there is no connection or the send fails.
  bool send_fire_locked() {
    if (fd_ < 0) return false;
    return send_all(fd_, oculus::encode_fire(fire_));
  }

  bool send_all(int fd, const std::vector<uint8_t>& b) {
    std::size_t at = 0;
    while (at < b.size()) {
      ssize_t n = ::send(fd, b.data() + at, b.size() - at, MSG_NOSIGNAL);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        pollfd pf{fd, POLLOUT, 0};
        ::poll(&pf, 1, 100);
        continue;
      }
      if (n <= 0) return false;
      at += static_cast<std::size_t>(n);
    }
    return true;
  }

  void run() {
    double backoff = reconnect_min_;
    bool ever = false;
    std::vector<uint8_t> buf(1 << 16), msg;
    while (!stop_) {
      std::string why;
      const int fd = connect_once(why);
      if (fd < 0) {
        // The reason stays the same over retries (the state does not flap); the retries are debug.
        if (!ever) set_health(SonarHealth::Waiting, "sonar " + address_ + ":" + std::to_string(port_) + " " + why);
        else if (health().state == SonarHealth::Ok) set_health(SonarHealth::Failed, "sonar " + address_ + ": " + why);
        ctx_.log().debug("oculus {}:{}: {}; retrying in {:.2f} s", address_, port_, why, backoff);
        if (!wait(backoff)) break;
        backoff = std::min(reconnect_max_, backoff * 2);
        continue;
      }
      {
        std::lock_guard lk(m_);
        fd_ = fd;
        refire_ = !lockstep_;  // lockstep: each tick fires
      }
      cv_.notify_all();
      framer_.clear();
      double last_data = steady_s(), last_fire = 0;
      std::string lost;
      while (!stop_ && lost.empty()) {
        bool fire = false;
        {
          std::lock_guard lk(m_);
          fire = refire_;
          refire_ = false;
        }
        // Outside lockstep the configuration is sent again after a second without pings, so
        // a sonar that restarted (or dropped it) gets it back.
        const double now = steady_s();
        if (!lockstep_ && now - last_data > 1.0 && now - last_fire > 1.0) fire = true;
        if (fire) {
          std::lock_guard lk(m_);
          if (!send_fire_locked()) lost = std::string("send: ") + std::strerror(errno);
          last_fire = now;
        }
        pollfd pf{fd, POLLIN, 0};
        const int rc = ::poll(&pf, 1, 20);
        if (rc > 0) {
          ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
          if (n == 0) lost = "the sonar closed the connection";
          else if (n < 0 && errno != EAGAIN && errno != EINTR) lost = std::string("recv: ") + std::strerror(errno);
          else if (n > 0) {
            last_data = steady_s();
            framer_.feed({buf.data(), static_cast<std::size_t>(n)});
            while (framer_.next(msg)) handle(msg, ever, backoff);
          }
        }
        if (!lockstep_ && steady_s() - last_data > kLostAfter)
          lost = "no data for " + std::to_string(static_cast<int>(kLostAfter)) + " s";
      }
      {
        std::lock_guard lk(m_);
        fd_ = -1;
      }
      ::close(fd);
      if (stop_) break;
      ++losses_;
      set_health(SonarHealth::Failed, "sonar " + address_ + ":" + std::to_string(port_) + " lost: " + lost);
      if (!wait(backoff)) break;
      backoff = std::min(reconnect_max_, backoff * 2);
    }
  }

  using Fire = oculus::Fire;

  void handle(const std::vector<uint8_t>& msg, bool& ever, double& backoff) {
    std::string why;
    auto h = oculus::decode_header(msg, &why);
    if (!h || h->msg_id != oculus::kSimplePingResult) return;  // status, logs, dummy: not pings
    auto p = oculus::decode_ping(msg, &why);
    if (!p) {
      ++malformed_;
      if (malformed_ <= 5 || malformed_ % 100 == 0)
        ctx_.log().warn("oculus {}: malformed ping dropped ({} so far): {}", address_, malformed_.load(), why);
      return;
    }
    const int64_t stamp = ctx_.clock().now_ns();
    {
      std::lock_guard lk(m_);
      if (fresh_) ++superseded_;
      latest_ = std::move(*p);
      latest_stamp_ = stamp;
      fresh_ = true;
      ++received_;
    }
    cv_.notify_all();
    if (!ever) ctx_.log().info("oculus {}: first ping {}: {} beams x {} ranges, {} bit, {:.2f} m, v{}", address_,
                               latest_.ping_id, latest_.n_beams, latest_.n_ranges, 8 * latest_.bytes_per_sample(),
                               latest_.n_ranges * latest_.range_resolution, latest_.version);
    ever = true;
    backoff = reconnect_min_;
    set_health(SonarHealth::Ok, "");
  }

  // The sonar's status datagrams, from its address only: the part number bounds the range.
  void listen_status() {
    int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return;
    int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    setsockopt(fd, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(status_port_);
    sa.sin_addr.s_addr = htonl(INADDR_ANY);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) < 0) {
      ctx_.log().warn("oculus: cannot listen for status on UDP {}: {} (range limits stay an unknown part's)",
                      status_port_, std::strerror(errno));
      ::close(fd);
      return;
    }
    in_addr want{};
    inet_pton(AF_INET, address_.c_str(), &want);
    std::vector<uint8_t> b(2048);
    while (!stop_) {
      pollfd pf{fd, POLLIN, 0};
      if (::poll(&pf, 1, 200) <= 0) continue;
      sockaddr_in from{};
      socklen_t fl = sizeof from;
      ssize_t n = ::recvfrom(fd, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&from), &fl);
      if (n <= 0 || from.sin_addr.s_addr != want.s_addr) continue;
      auto st = oculus::decode_status({b.data(), static_cast<std::size_t>(n)});
      if (!st) continue;
      if (st->part_number != part_) {
        part_ = st->part_number;
        const PartLimits lim = part_limits(part_);
        ctx_.log().info("oculus {}: {} (part {}), device {}", address_, lim.model, part_, st->device_id);
        try {
          check_range(lim);
        } catch (const Error& e) {
          set_health(SonarHealth::Failed, e.what());
        }
      }
    }
    ::close(fd);
  }

  static constexpr double kLostAfter = 3.0;    // [s] wall without any data: the connection is dead
  static constexpr double kConnectHold = 30.0; // [s] wall: lockstep waits this long for the first connection

  Context& ctx_;
  SonarSettings& s_;
  std::string address_;
  uint16_t port_ = oculus::kDataPort, status_port_ = oculus::kStatusPort;
  double reconnect_min_ = 0.5, reconnect_max_ = 5;
  bool lockstep_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_, status_thread_;
  oculus::Framer framer_;  // (thread_)
  int part_ = -1;          // (status_thread_) the part number heard, -1: none yet

  mutable std::mutex m_;
  std::condition_variable cv_;
  Fire fire_;              // (m_)
  bool refire_ = false;    // (m_)
  int fd_ = -1;            // (m_) connected socket, -1 when none
  SonarHealth health_{SonarHealth::Waiting, "connecting"};
  oculus::Ping latest_;    // (m_)
  int64_t latest_stamp_ = -1;
  bool fresh_ = false;     // latest_ not taken yet
  bool connected_once_ = false;  // (m_, lockstep)
  uint64_t received_ = 0, stale_ = 0;
  std::atomic<uint64_t> malformed_{0}, superseded_{0}, losses_{0};
};

std::unique_ptr<SonarBackend> create(Context& ctx, SonarSettings& s) {
  auto b = std::make_unique<OculusBackend>(ctx, s);
  b->set_ping_rate(ctx.params().get<double>("ping_rate"));
  return b;
}

const bool registered = SonarBackends::add(
    {"oculus", "Blueprint Subsea Oculus M-series over TCP (SimpleFire / SimplePingResult v1 and v2)",
     [](ParamSchema& s) {
       s.add_string("oculus.address", "", "oculus backend: the sonar's IPv4 address (opened by address)").read_only()
           .add_int("oculus.port", oculus::kDataPort, "", "oculus backend: TCP data port").range(1, 65535).read_only()
           .add_int("oculus.status_port", oculus::kStatusPort, "",
                    "oculus backend: UDP port of the sonar's status messages (0: do not listen)")
           .range(0, 65535).read_only()
           .add_string("oculus.mode", "high", "oculus backend: frequency mode, low (wide, long range) or high (narrow)")
           .choices({"low", "high"}).read_only()
           .add_int("oculus.version", 2, "", "oculus backend: SimpleFire message version (1 or 2)").range(1, 2).read_only()
           .add_double("oculus.gain_percent", 50, "%", "oculus backend: receiver gain demand").range(0, 100).read_only()
           .add_bool("oculus.gain_assist", false, "oculus backend: the sonar's gain assistance (fire flag 0x10)").read_only()
           .add_int("oculus.data_size", 8, "bit", "oculus backend: bits per sample the sonar sends (8 or 16)")
           .range(8, 16).read_only()
           .add_bool("oculus.send_gain", false, "oculus backend: ask for the per-row gain (fire flag 0x04)").read_only()
           .add_double("oculus.speed_of_sound", 0, "m/s", "oculus backend: speed of sound (0: the sonar's, from salinity)")
           .range(0, 1700).read_only()
           .add_double("oculus.salinity", 35, "ppt", "oculus backend: salinity for the sonar's speed of sound (0: fresh)")
           .range(0, 50).read_only()
           .add_int("oculus.gamma", 255, "", "oculus backend: gamma correction (255: 1.0, 127: 0.5)").range(0, 255).read_only()
           .add_int("oculus.network_speed", 255, "Mbit/s", "oculus backend: link speed cap (255: the link's)")
           .range(0, 255).read_only()
           .add_double("oculus.reconnect_min", 0.5, "s", "oculus backend: first reconnect delay (doubles per failure)")
           .range(0.05, 60).read_only()
           .add_double("oculus.reconnect_max", 5, "s", "oculus backend: longest reconnect delay").range(0.05, 600).read_only();
     },
     &create});

}  // namespace
}  // namespace dockline::sonar_driver
