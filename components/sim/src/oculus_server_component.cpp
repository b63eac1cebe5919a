// sim::OculusServer: an Oculus M-series sonar on a TCP port of 127.0.0.1, speaking
// Blueprint's protocol (components/sonar_driver/include/dockline/sonar_driver/oculus.hpp),
// so that SIL runs the driver's real `oculus` backend and its TCP path, as sim::SimCamera
// does for the camera. Two sources:
//   render  pings of the SIL world: the FLS model of the simulator's sonar backend, from
//           the latest /sim/ground_truth and the sonar mount, at the range, gain and data
//           size of the client's SimpleFire message, answered as SimplePingResult v1 or v2
//           (the fire's version); v2's pingStartTime is the rendering's simulated time [s].
//   replay  the pings of a capture (a file of raw Oculus messages, as in tests/data/oculus),
//           sent unchanged but for the ping id, which keeps counting over loops.
// Outside lockstep it pings at the fire's PingRate (capped by the range's travel time and
// render_rate) until the client goes; in lockstep it answers each SimpleFire with one ping,
// rendered from ground truth newer than the previous ping's (the driver fires again for
// a ping older than its tick). One client at a time, as the sonar. With status_port it
// sends its status message to listen:status_port once a second (unicast, never broadcast).
#include <arpa/inet.h>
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
#include <fstream>
#include <mutex>
#include <thread>

#include "dockline/core/component.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/sim/scenario.hpp"
#include "dockline/sonar_driver/oculus.hpp"
#include "dockline/topics.hpp"
#include "sonar_sim_backend.hpp"
#include "truth_component.hpp"

namespace dockline::sim {

namespace m = topics::m;

namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<std::vector<uint8_t>> load_capture(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("replay_file: cannot read '" + file + "'");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  oculus::Framer f;
  f.feed(bytes);
  std::vector<std::vector<uint8_t>> pings;
  std::vector<uint8_t> msg;
  std::size_t bad = 0;
  while (f.next(msg)) {
    if (oculus::decode_ping(msg)) pings.push_back(msg);
    else ++bad;
  }
  if (pings.empty())
    throw Error("replay_file: '" + file + "' holds no SimplePingResult (" + std::to_string(bytes.size()) + " bytes, " +
                std::to_string(bad) + " other messages)");
  return pings;
}

}  // namespace

class OculusServer : public Component {
 public:
  static ParamSchema schema() {
    ParamSchema s;
    declare_vehicle_mounts(s);  // config/vehicle.yaml: renders from where the sonar sits
    return s
        .add_string("listen", "", "IPv4 address to serve on (127.0.0.1 in SIL; empty: not serving)").read_only()
        .add_int("port", oculus::kDataPort, "", "TCP data port").range(1, 65535).read_only()
        .add_int("status_port", 0, "", "UDP port the status message goes to, on the listen address (0: none)")
        .range(0, 65535).read_only()
        .add_string("source", "render", "render (the SIL world) or replay (replay_file)").choices({"render", "replay"})
        .read_only()
        .add_string("replay_file", "", "file of raw Oculus messages (source replay)").read_only()
        .add_string("scenario", "", "the scenario file the simulator runs (source render)").read_only()
        .add_int("beams", 512, "", "beams rendered across 130 degrees (source render)").range(16, 1024).read_only()
        .add_int("bins", 500, "", "range rows rendered (source render)").range(16, 4096).read_only()
        .add_double("render_rate", 20, "Hz", "most pings per wall second outside lockstep").range(0.1, 100).read_only()
        .add_int("part_number", 0, "", "part number in the status message (0: undefined, LF to 120 m, HF to 40 m)")
        .range(0, 65535).read_only()
        .add_int("seed", 0, "", "noise seed (0: the scenario's)").range(0, 1e15).read_only();
  }

  explicit OculusServer(Context& ctx) : ctx_(ctx) {
    auto& p = ctx.params();
    listen_ = p.get<std::string>("listen");
    if (listen_.empty()) {
      ctx.log().info("not serving (listen is empty)");
      return;
    }
    in_addr a{};
    if (inet_pton(AF_INET, listen_.c_str(), &a) != 1) throw Error("listen: '" + listen_ + "' is not an IPv4 address");
    port_ = static_cast<uint16_t>(p.get<int64_t>("port"));
    status_port_ = static_cast<uint16_t>(p.get<int64_t>("status_port"));
    render_rate_ = p.get<double>("render_rate");
    part_ = static_cast<uint16_t>(p.get<int64_t>("part_number"));
    replay_ = p.get<std::string>("source") == "replay";
    lockstep_ = lockstep::enabled();
    if (replay_) {
      if (p.get<std::string>("replay_file").empty()) throw Error("source replay needs the parameter 'replay_file'");
      capture_ = load_capture(p.get<std::string>("replay_file"));
    } else {
      if (p.get<std::string>("scenario").empty()) throw Error("source render needs the parameter 'scenario'");
      sc_ = load_scenario(p.get<std::string>("scenario"));
      mount_ = vehicle_mounts(p).sonar;
      const auto seed = static_cast<uint64_t>(p.get<int64_t>("seed"));
      seed_ = seed ? seed : sonar_seed(sc_);
      ctx.subscribe(topics::kGroundTruth, [this](const MsgPtr<m::GroundTruth>& g) {
        {
          std::lock_guard lk(m_);
          truth_ = g;
          ++truth_seq_;
        }
        cv_.notify_all();
      });
    }
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    int one = 1;
    setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(port_);
    sa.sin_addr = a;
    if (listen_fd_ < 0 || ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) < 0 ||
        ::listen(listen_fd_, 1) < 0) {
      const std::string e = std::strerror(errno);
      if (listen_fd_ >= 0) ::close(listen_fd_);
      throw Error("cannot serve the Oculus protocol on " + listen_ + ":" + std::to_string(port_) + ": " + e +
                  " (is another sonar serving there?)");
    }
    thread_ = std::thread([this] { serve(); });
    if (status_port_) status_thread_ = std::thread([this] { send_status(); });
    ctx.log().info("serving an Oculus sonar on {}:{} ({}{})", listen_, port_,
                   replay_ ? "replaying " + std::to_string(capture_.size()) + " captured pings" : "rendering the SIL world",
                   lockstep_ ? ", one ping per SimpleFire (lockstep)" : "");
  }

  ~OculusServer() override {
    stop_ = true;
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (status_thread_.joinable()) status_thread_.join();
    if (listen_fd_ >= 0) ::close(listen_fd_);
  }

 private:
  void serve() {
    while (!stop_) {
      pollfd pf{listen_fd_, POLLIN, 0};
      if (::poll(&pf, 1, 200) <= 0) continue;
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) continue;
      int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      ctx_.log().info("client connected");
      const std::string why = session(fd);
      ::close(fd);
      ctx_.log().info("client gone: {}", why);
    }
  }

  bool send_all(int fd, const std::vector<uint8_t>& b) {
    std::size_t at = 0;
    while (at < b.size() && !stop_) {
      ssize_t n = ::send(fd, b.data() + at, b.size() - at, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      at += static_cast<std::size_t>(n);
    }
    return true;
  }

  // One client: reads fire messages, sends pings; returns why it ended.
  std::string session(int fd) {
    oculus::Framer framer;
    std::vector<uint8_t> buf(4096), msg;
    std::optional<oculus::Fire> fire;
    int pending = 0;  // lockstep: fires not answered yet
    double next_ping = 0;
    while (!stop_) {
      pollfd pf{fd, POLLIN, 0};
      const int rc = ::poll(&pf, 1, 5);
      if (rc > 0) {
        ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
        if (n == 0) return "closed by the client";
        if (n < 0 && errno != EINTR) return std::string("recv: ") + std::strerror(errno);
        if (n > 0) framer.feed({buf.data(), static_cast<std::size_t>(n)});
        while (framer.next(msg)) {
          std::string why;
          auto f = oculus::decode_fire(msg, &why);
          if (!f) {
            ++bad_fires_;
            ctx_.log().warn("message ignored: {}", why);
            continue;
          }
          if (!fire || f->range != fire->range || f->ping_rate != fire->ping_rate || f->flags != fire->flags)
            ctx_.log().info("fire v{}: mode {}, range {} m, gain {} %, rate setting {}, flags 0x{:02x}", f->version,
                            f->master_mode, f->range, f->gain_percent, f->ping_rate, f->flags);
          fire = *f;
          ++pending;
        }
      }
      if (!fire || fire->ping_rate == oculus::kRateStandby) continue;
      if (lockstep_) {
        if (pending == 0) continue;
        pending = 0;  // fires that came together get one ping
      } else {
        const double now = steady_s();
        if (now < next_ping) continue;
        double rate = std::min(oculus::ping_rate_hz(fire->ping_rate), render_rate_);
        if (!replay_) rate = std::min(rate, sc_.sound_speed / (2 * std::max(fire->range, 1.0)));
        next_ping = std::max(next_ping + 1.0 / rate, now);
      }
      std::vector<uint8_t> out;
      if (!(replay_ ? replay_ping(out) : render_ping(*fire, out))) continue;
      if (!send_all(fd, out)) return std::string("send: ") + std::strerror(errno);
    }
    return "server stopping";
  }

  bool replay_ping(std::vector<uint8_t>& out) {
    out = capture_[replayed_ % capture_.size()];
    // The ping id keeps counting over loops (at its offset in the v1 or v2 layout).
    auto h = oculus::decode_header(out);
    const std::size_t at = h && h->version == 2 ? oculus::kFireV2Size : oculus::kFireV1Size;
    uint32_t id;
    std::memcpy(&id, capture_[0].data() + at, 4);
    id += static_cast<uint32_t>(replayed_);
    std::memcpy(out.data() + at, &id, 4);
    ++replayed_;
    return true;
  }

  bool render_ping(const oculus::Fire& fire, std::vector<uint8_t>& out) {
    std::shared_ptr<const m::GroundTruth> g;
    {
      std::unique_lock lk(m_);
      if (lockstep_)  // a rendering newer than the last one served (this step's, or the driver fires again)
        cv_.wait_for(lk, std::chrono::seconds(2), [this] { return stop_ || truth_seq_ > served_seq_; });
      g = truth_;
      served_seq_ = truth_seq_;
    }
    if (!g) return false;
    const double range = fire.flags & oculus::kRangeInMetres ? fire.range : 120.0 * fire.range / 100.0;
    const int bins = static_cast<int>(ctx_.params().get<int64_t>("bins"));
    const double res = range / bins;
    if (!backend_ || range != range_ || fire.gain_percent != gain_) {
      sonar_driver::SonarSettings s;
      s.beams = static_cast<int>(ctx_.params().get<int64_t>("beams"));
      s.bins = bins;
      s.min_range = res / 2;       // row i is at (i + 0.5) x rangeResolution
      s.max_range = range - res / 2;
      s.gain_db = 20 * std::log10(std::max(fire.gain_percent, 1e-3) / 50.0);  // 50 %: the model's 0 dB
      s.sound_speed = sc_.sound_speed;
      backend_ = std::make_unique<SonarSimBackend>(s, sc_, mount_, seed_);
      range_ = range, gain_ = fire.gain_percent;
    }
    backend_->set_poses(poses_from_truth(*g));
    // The noise follows the simulated time, so a ping rendered again is the same ping.
    const int64_t t_ns = g->header.stamp_ns;
    const uint64_t n = lockstep_ ? static_cast<uint64_t>(std::max<int64_t>(0, t_ns / 1000000)) : rendered_;
    sonar_driver::SonarPing sp;
    if (!backend_->ping(n, t_ns, sp)) return false;
    oculus::Ping p;
    p.version = fire.version;
    p.fire = fire;
    p.header.src = 0x5344;  // "DS"
    p.ping_id = static_cast<uint32_t>(++rendered_);
    p.frequency = 750e3;
    p.temperature = 15.0;  // the scenarios give no water temperature
    p.pressure = 1.0;
    p.speed_of_sound_used = sc_.sound_speed;
    p.ping_start_time = fire.version == 2 ? static_cast<double>(t_ns) * 1e-9 : static_cast<double>(t_ns / 1000000);
    p.range_resolution = res;
    p.n_beams = static_cast<uint16_t>(sp.image.cols);
    p.n_ranges = static_cast<uint16_t>(sp.image.rows);
    p.bearings.resize(p.n_beams);
    for (int b = 0; b < p.n_beams; ++b)
      p.bearings[b] = static_cast<int16_t>(std::lround(sp.azimuths[b] * 18000.0 / M_PI));
    const bool wide = fire.flags & oculus::kData16Bit;
    p.data_size = wide ? oculus::kData16 : oculus::kData8;
    const std::size_t cells = sp.image.total();
    p.samples.resize(cells * (wide ? 2 : 1));
    for (std::size_t i = 0; i < cells; ++i) {
      const uint8_t v = sp.image.data[i];
      if (wide) {
        const uint16_t w = static_cast<uint16_t>(v << 8 | v);
        std::memcpy(&p.samples[2 * i], &w, 2);
      } else {
        p.samples[i] = v;
      }
    }
    if (fire.flags & oculus::kSendGain) p.gains.assign(p.n_ranges, 1.0f);
    out = oculus::encode_ping(p);
    return true;
  }

  void send_status() {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return;
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(status_port_);
    inet_pton(AF_INET, listen_.c_str(), &to.sin_addr);
    oculus::Status st;
    st.device_id = 0x5344;
    st.part_number = part_;
    st.ip = to.sin_addr.s_addr;
    st.mask = htonl(0xff000000u);
    st.temperature[0] = 15.0;
    const auto b = oculus::encode_status(st);
    while (!stop_) {
      ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
      std::unique_lock lk(m_);
      cv_.wait_for(lk, std::chrono::seconds(1), [this] { return stop_.load(); });
    }
    ::close(fd);
  }

  Context& ctx_;
  std::string listen_;
  uint16_t port_ = oculus::kDataPort, status_port_ = 0, part_ = 0;
  double render_rate_ = 20;
  bool replay_ = false, lockstep_ = false;
  int listen_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_, status_thread_;
  std::vector<std::vector<uint8_t>> capture_;
  uint64_t replayed_ = 0, rendered_ = 0;
  std::atomic<uint64_t> bad_fires_{0};
  Scenario sc_;
  SensorMount mount_;
  uint64_t seed_ = 0;
  std::unique_ptr<SonarSimBackend> backend_;  // (thread_) rebuilt when the fire's range or gain changes
  double range_ = 0, gain_ = 0;
  std::mutex m_;
  std::condition_variable cv_;
  std::shared_ptr<const m::GroundTruth> truth_;  // (m_)
  uint64_t truth_seq_ = 0, served_seq_ = 0;      // (m_)
};

}  // namespace dockline::sim

DOCKLINE_REGISTER_COMPONENT(dockline::sim::OculusServer, "sim::OculusServer",
                            "an Oculus M-series sonar on 127.0.0.1 serving pings of the SIL world (or a capture)")
