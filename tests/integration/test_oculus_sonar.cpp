// The sonar driver's Oculus backend over real TCP on 127.0.0.1, in real processes with
// real DDS: against the simulator's Oculus server replaying pings captured from an
// Oculus (tests/data/oculus), against a sonar that vanishes and comes back, and against a
// hostile one (a test-owned TCP peer sending garbage, corrupt and cut messages). Each
// test case serves on its own port, so cases and parallel tests never meet.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/sonar_driver/oculus.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
using SonarImage = topics::m::SonarImage;
using Heartbeat = topics::m::Heartbeat;
namespace oc = dockline::oculus;

namespace {

int next_port() {
  static std::atomic<int> n{0};
  return 52300 + (getpid() % 200) * 4 + n++ % 4;
}

std::string capture(const std::string& name) { return source_dir() + "/tests/data/oculus/" + name; }

std::vector<uint8_t> read_bytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::unique_ptr<Child> run(const std::string& type, const std::string& name, const std::string& ns,
                           const std::vector<std::string>& params) {
  std::vector<std::string> argv{dockline_bin(), "run", type, "--name", name, "--ns", ns,
                                "--params-file", source_dir() + "/config/vehicle.yaml"};
  for (auto& p : params) argv.push_back("-p"), argv.push_back(p);
  return std::make_unique<Child>(argv, product_plugin_env());
}

std::unique_ptr<Child> replay_server(int port, const std::string& file = capture("three_pings_8bit.raw"),
                                     int status_port = 0) {
  auto c = run("sim::OculusServer", unique("oculus"), "sim",
               {"listen:=127.0.0.1", "port:=" + std::to_string(port), "source:=replay", "replay_file:=" + file,
                "status_port:=" + std::to_string(status_port)});
  REQUIRE(c->wait_for("serving an Oculus sonar", 20));
  return c;
}

std::unique_ptr<Child> driver(const std::string& ns, int port, std::vector<std::string> extra = {}) {
  std::vector<std::string> p{"backend:=oculus", "oculus.address:=127.0.0.1", "oculus.port:=" + std::to_string(port),
                             "oculus.status_port:=0", "range:=2.0", "oculus.reconnect_min:=0.1",
                             "oculus.reconnect_max:=0.5"};
  p.insert(p.end(), extra.begin(), extra.end());
  return run("sonar_driver::SonarDriver", "sonar_driver", ns, p);
}

struct Got {
  uint64_t ping_number;
  uint32_t beams, bins;
  uint8_t dtype, source;
  std::vector<float> az, ranges;
  std::vector<uint8_t> data;
  double max_range, sound_speed, frequency;
};

class Pings {
 public:
  explicit Pings(const std::string& ns)
      : exec_("pings", Runtime::get().clock()),
        sub_("/" + ns + "/sonar/image", topics::kSonarImage.qos, exec_, [this](const MsgPtr<SonarImage>& m) {
          Got g{m->ping_number, m->n_beams, m->n_bins, m->dtype, m->source,
                {m->beam_azimuths._buffer, m->beam_azimuths._buffer + m->beam_azimuths._length},
                {m->ranges._buffer, m->ranges._buffer + m->ranges._length},
                {m->data._buffer, m->data._buffer + m->data._length},
                m->max_range, m->sound_speed, m->frequency};
          std::lock_guard lk(m_);
          got_.push_back(std::move(g));
        }) {
    exec_.start_thread();
  }
  ~Pings() { exec_.stop(); }
  std::size_t count() {
    std::lock_guard lk(m_);
    return got_.size();
  }
  std::vector<Got> all() {
    std::lock_guard lk(m_);
    return got_;
  }

 private:
  Executor exec_;
  std::mutex m_;
  std::vector<Got> got_;
  Subscription<SonarImage> sub_;
};

// The driver's heartbeats: its states (with reasons) in order, and its dropped count.
class Health {
 public:
  explicit Health(std::string node)
      : node_(std::move(node)),
        exec_("health", Runtime::get().clock()),
        sub_(topics::kHeartbeat.name, topics::kHeartbeatReaderQos, exec_, [this](const MsgPtr<Heartbeat>& h) {
          if (get_string(h->node) != node_) return;
          std::lock_guard lk(m_);
          dropped_ = h->dropped;
          if (states_.empty() || states_.back().first != h->state || states_.back().second != get_string(h->reason))
            states_.emplace_back(h->state, std::string(get_string(h->reason)));
        }) {
    exec_.start_thread();
  }
  ~Health() { exec_.stop(); }
  bool seen(uint8_t s, const std::string& text) {
    std::lock_guard lk(m_);
    for (auto& [st, why] : states_)
      if (st == s && why.find(text) != std::string::npos) return true;
    return false;
  }
  bool now(uint8_t s) {
    std::lock_guard lk(m_);
    return !states_.empty() && states_.back().first == s;
  }
  uint64_t dropped() {
    std::lock_guard lk(m_);
    return dropped_;
  }

 private:
  std::string node_;
  Executor exec_;
  std::mutex m_;
  std::vector<std::pair<uint8_t, std::string>> states_;
  uint64_t dropped_ = 0;
  Subscription<Heartbeat> sub_;
};

constexpr uint8_t kConfiguring = dockline_msgs_msg_dds__Heartbeat__STATE_CONFIGURING;
constexpr uint8_t kActive = dockline_msgs_msg_dds__Heartbeat__STATE_ACTIVE;
constexpr uint8_t kError = dockline_msgs_msg_dds__Heartbeat__STATE_ERROR;

// A TCP listener on 127.0.0.1:port that hands each accepted connection to `session`.
class Peer {
 public:
  Peer(int port, std::function<void(int fd)> session) : session_(std::move(session)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(static_cast<uint16_t>(port));
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0);
    REQUIRE(::listen(fd_, 1) == 0);
    thread_ = std::thread([this] {
      while (!stop_) {
        pollfd pf{fd_, POLLIN, 0};
        if (::poll(&pf, 1, 100) <= 0) continue;
        int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (c < 0) continue;
        ++sessions_;
        session_(c);
        ::close(c);
      }
    });
  }
  ~Peer() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  int sessions() const { return sessions_; }

 private:
  int fd_ = -1;
  std::function<void(int)> session_;
  std::atomic<bool> stop_{false};
  std::atomic<int> sessions_{0};
  std::thread thread_;
};

void send_bytes(int fd, const std::vector<uint8_t>& b) {
  std::size_t at = 0;
  while (at < b.size()) {
    ssize_t n = ::send(fd, b.data() + at, b.size() - at, MSG_NOSIGNAL);
    if (n <= 0) return;
    at += static_cast<std::size_t>(n);
  }
}

}  // namespace

TEST_CASE("captured Oculus pings replayed over TCP arrive as sonar/image with the sonar's own fields", "[oculus]") {
  const int port = next_port(), status = next_port();
  const std::string ns = unique("fls");
  Pings pings(ns);
  Health health("/" + ns + "/sonar_driver");
  auto srv = replay_server(port, capture("three_pings_8bit.raw"), status);
  auto drv = driver(ns, port, {"oculus.status_port:=" + std::to_string(status)});
  REQUIRE(wait_until([&] { return pings.count() >= 6; }, 30));
  CHECK(health.now(kActive));
  CHECK(drv->wait_for("unknown part (part 0)", 10));  // its UDP status was heard (unicast, from its address)
  // The captured pings, decoded here, and what the driver published of them.
  oc::Framer f;
  f.feed(read_bytes(capture("three_pings_8bit.raw")));
  std::vector<oc::Ping> want;
  std::vector<uint8_t> msg;
  while (f.next(msg)) want.push_back(*oc::decode_ping(msg));
  REQUIRE(want.size() == 3);
  const auto got = pings.all();
  for (std::size_t i = 0; i < got.size(); ++i) {
    const Got& g = got[i];
    INFO("ping " << g.ping_number);
    CHECK(g.ping_number >= 415323);
    if (i > 0) CHECK(g.ping_number > got[i - 1].ping_number);  // the sonar's counter (the replay keeps counting)
    const oc::Ping& w = want[(g.ping_number - 415323) % 3];
    CHECK(g.beams == 256);
    CHECK(g.bins == 703);
    CHECK(g.dtype == dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8);
    CHECK(g.source == dockline_msgs_msg_dds__SonarImage__SOURCE_LIVE);
    REQUIRE(g.az.size() == 256);
    REQUIRE(g.ranges.size() == 703);
    CHECK(g.data == w.samples);  // image size = beams x ranges, the sonar's bytes
    for (int b = 0; b < 256; ++b) CHECK(g.az[b] == Approx(w.bearings[b] * M_PI / 18000).margin(1e-6));
    for (int b = 1; b < 256; ++b) CHECK(g.az[b] > g.az[b - 1]);
    CHECK(g.ranges[0] == Approx(0.5 * w.range_resolution));
    CHECK(g.ranges[702] == Approx(702.5 * w.range_resolution));
    CHECK(g.max_range == Approx(2.0).epsilon(1e-3));
    CHECK(g.sound_speed == Approx(1490.6586).epsilon(1e-6));
    CHECK(g.frequency == Approx(2.0988806e6).epsilon(1e-6));
  }
  // dockline snapshot draws the fan of one of them.
  TempDir dir;
  const std::string png = dir.path() + "/fan.png";
  Child snap({dockline_bin(), "snapshot", "/" + ns + "/sonar/image", "-o", png, "--wait", "20"});
  REQUIRE(snap.wait_exit(30) == 0);
  cv::Mat fan = cv::imread(png, cv::IMREAD_COLOR);
  REQUIRE(!fan.empty());
  CHECK(fan.cols == 1000);
  // Inside the fan the echoes span many colours; the corners outside it are background.
  cv::Mat grey;
  cv::cvtColor(fan, grey, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, sd;
  cv::meanStdDev(grey(cv::Rect(400, fan.rows / 2, 200, fan.rows / 4)), mean, sd);
  CHECK(sd[0] > 10);
  CHECK(grey.at<uint8_t>(fan.rows - 5, 5) == 20);
}

TEST_CASE("a sonar that vanishes puts the driver in ERROR, and it reconnects with back-off when the sonar returns",
          "[oculus]") {
  const int port = next_port();
  const std::string ns = unique("fls");
  Pings pings(ns);
  Health health("/" + ns + "/sonar_driver");
  auto drv = driver(ns, port);
  // No sonar yet: CONFIGURING, naming the address.
  REQUIRE(wait_until([&] { return health.seen(kConfiguring, "127.0.0.1:" + std::to_string(port)); }, 20));
  auto srv = replay_server(port);
  REQUIRE(wait_until([&] { return pings.count() >= 3 && health.now(kActive); }, 30));
  srv->signal(SIGKILL);
  srv->wait_exit(10);
  REQUIRE(wait_until([&] { return health.seen(kError, "lost"); }, 20));
  const std::size_t before = pings.count();
  CHECK(drv->running());  // the process rides it out
  srv = replay_server(port);
  REQUIRE(wait_until([&] { return pings.count() >= before + 3 && health.now(kActive); }, 30));
  CHECK(drv->running());
}

TEST_CASE("garbage, corrupt and cut messages from a sonar are dropped and counted, never a crash", "[oculus]") {
  const int port = next_port();
  const std::string ns = unique("fls");
  const auto good = read_bytes(capture("one_ping_8bit.raw"));
  std::atomic<int> round{0};
  Peer peer(port, [&](int fd) {
    // Wait for the driver's SimpleFire, then misbehave.
    std::vector<uint8_t> buf(512);
    pollfd pf{fd, POLLIN, 0};
    if (::poll(&pf, 1, 5000) <= 0 || ::recv(fd, buf.data(), buf.size(), 0) <= 0) return;
    CHECK(oc::decode_fire({buf.data(), oc::kFireV2Size}));
    const int r = round++;
    std::vector<uint8_t> junk(3000);
    for (std::size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<uint8_t>(i * 31);
    send_bytes(fd, junk);
    auto bad_size = good;  // imageSize that disagrees with beams x ranges (framing intact)
    bad_size[114] ^= 0x01;
    send_bytes(fd, bad_size);
    auto bad_beams = good;  // bearings past the end
    bad_beams[108] = 0xff, bad_beams[109] = 0xff;
    send_bytes(fd, bad_beams);
    for (int i = 0; i < 3; ++i) send_bytes(fd, good);
    if (r == 0) {
      // Cut inside a message: the connection drops mid-ping.
      send_bytes(fd, std::vector<uint8_t>(good.begin(), good.begin() + 5000));
      return;
    }
    for (int i = 0; i < 20; ++i) {
      send_bytes(fd, good);
      usleep(100000);
    }
  });
  Pings pings(ns);
  Health health("/" + ns + "/sonar_driver");
  auto drv = driver(ns, port);
  // The good pings of the first connection, the loss, and those of the second.
  REQUIRE(wait_until([&] { return round >= 2 && pings.count() >= 2; }, 30));
  CHECK(health.seen(kError, "lost"));
  REQUIRE(wait_until([&] { return health.dropped() >= 4; }, 20));  // 2 malformed per connection
  for (const Got& g : pings.all()) CHECK(g.data.size() == 256u * 703u);
  CHECK(drv->running());
  CHECK(drv->wait_for("malformed ping dropped", 5));
}

TEST_CASE("the Oculus backend refuses bad settings with errors naming the setting", "[oculus]") {
  struct Case {
    std::vector<std::string> params;
    std::string error;
  } cases[] = {
      {{"backend:=oculus"}, "oculus.address"},
      {{"backend:=oculus", "oculus.address:=sonar.local"}, "is not an IPv4 address"},
      {{"backend:=oculus", "oculus.address:=127.0.0.1", "range:=60.0", "oculus.mode:=high"},
       "range: 60"},
      {{"backend:=oculus", "oculus.address:=127.0.0.1", "range:=30.0", "oculus.data_size:=12"}, "oculus.data_size"},
  };
  for (auto& c : cases) {
    INFO(c.error);
    auto d = run("sonar_driver::SonarDriver", "sonar_driver", unique("fls"), c.params);
    auto code = d->wait_exit(20);
    REQUIRE(code);
    CHECK(*code != 0);
    CHECK(d->output().find(c.error) != std::string::npos);
  }
}

TEST_CASE("bringup/sonar_only.launch.yaml runs the driver on an Oculus at an address, topics under /vehicle",
          "[oculus][launch]") {
  const int port = next_port();
  auto srv = replay_server(port);
  Pings pings("vehicle");
  Child l({dockline_bin(), "launch", source_dir() + "/bringup/sonar_only.launch.yaml", "sonar:=127.0.0.1",
           "port:=" + std::to_string(port), "range:=2.0"},
          product_plugin_env());
  REQUIRE(wait_until([&] { return pings.count() >= 3; }, 40));
  CHECK(pings.all().front().beams == 256);
  l.signal(SIGINT);
  CHECK(l.wait_exit(20));
}
