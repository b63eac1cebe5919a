// bench transport: throughput and latency of our pub/sub, between two
// processes (inter) or between two components composed in one (intra).
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "cli.hpp"
#include "dockline/bringup/spawn.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"

namespace dockline::cli {

namespace {

using Blob = topics::m::Blob;
// Reliable and keep-all: every sample counts; a full writer history blocks the writer.
constexpr QosSpec kBenchQos{QosProfile::Command, 16};
constexpr uint64_t kEndSeq = UINT64_MAX;

struct Stats {
  uint64_t received = 0, bytes = 0, copied_bytes = 0;
  int64_t first_ns = 0, last_ns = 0;
  std::vector<double> lat_us;
  double pct(double p) {
    if (lat_us.empty()) return 0;
    std::sort(lat_us.begin(), lat_us.end());
    return lat_us[std::min(lat_us.size() - 1, static_cast<std::size_t>(p * static_cast<double>(lat_us.size())))];
  }
  double mbps() const {
    double s = static_cast<double>(last_ns - first_ns) * 1e-9;
    return s > 0 && received > 1 ? static_cast<double>(bytes) * (static_cast<double>(received - 1) / received) / s / 1e6 : 0;
  }
};

// A small pool: a message is reused once no subscriber holds it any more.
class Pool {
 public:
  Pool(std::size_t size, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      auto m = make_msg<Blob>();
      set_string(m->header.frame_id, "bench");
      auto* d = seq_resize(m->data, size);
      for (std::size_t k = 0; k < size; k += 4096) d[k] = static_cast<uint8_t>(k);
      msgs_.push_back(m);
    }
  }
  std::shared_ptr<Blob> next() {
    while (true) {
      for (auto& m : msgs_)
        if (m.use_count() == 1) return m;
      std::this_thread::yield();
    }
  }

 private:
  std::vector<std::shared_ptr<Blob>> msgs_;
};

// Publishes `count` samples at `rate` (0: as fast as the transport takes them); returns sent.
uint64_t publish_loop(Publisher<Blob>& pub, Pool& pool, double rate, double duration,
                      std::unordered_map<uint64_t, const void*>* sent_ptrs, std::mutex* m) {
  uint64_t seq = 0;
  int64_t start = Clock::steady_ns();
  int64_t end = start + static_cast<int64_t>(duration * 1e9);
  int64_t period = rate > 0 ? static_cast<int64_t>(1e9 / rate) : 0;
  while (true) {
    int64_t due = start + static_cast<int64_t>(seq) * period;
    if (due >= end || Clock::steady_ns() >= end) break;
    while (Clock::steady_ns() < due) {
      int64_t left = due - Clock::steady_ns();
      if (left > 200'000) std::this_thread::sleep_for(std::chrono::nanoseconds(left - 100'000));
    }
    auto msg = pool.next();
    msg->seq = seq;
    if (sent_ptrs) {
      std::lock_guard lk(*m);
      (*sent_ptrs)[seq] = msg.get();
    }
    msg->send_time_ns = Clock::steady_ns();
    pub.publish(msg);
    ++seq;
  }
  return seq;
}

// The result line of both modes (latencies given: `inter` has them from the subscriber).
void print_result(const char* mode, std::size_t size, uint64_t sent, const Stats& st, double p50, double p99,
                  const std::string& extra) {
  uint64_t lost = sent > st.received ? sent - st.received : 0;
  std::printf("bench-transport mode=%s size=%zu sent=%llu received=%llu lost=%llu MBps=%.1f p50_us=%.1f p99_us=%.1f%s\n",
              mode, size, (unsigned long long)sent, (unsigned long long)st.received, (unsigned long long)lost,
              st.mbps(), p50, p99, extra.c_str());
  std::fflush(stdout);
}

// The receiving side of `inter`: a separate process, prints one stats line.
int run_subscriber(const std::string& topic, double timeout) {
  init_runtime("bench sub");
  std::mutex m;
  std::condition_variable cv;
  Stats st;
  bool done = false;
  Executor exec("bench-sub", Runtime::get().clock());
  Subscription<Blob> sub(topic, kBenchQos, exec, [&](const MsgPtr<Blob>& b) {
    int64_t now = Clock::steady_ns();
    std::lock_guard lk(m);
    if (b->seq == kEndSeq) {
      done = true;
      cv.notify_all();
      return;
    }
    if (st.received == 0) st.first_ns = now;
    st.last_ns = now;
    st.received++;
    st.bytes += b->data._length;
    st.lat_us.push_back(static_cast<double>(now - b->send_time_ns) * 1e-3);
  });
  exec.start_thread();
  std::printf("ready\n");
  std::fflush(stdout);
  std::unique_lock lk(m);
  cv.wait_for(lk, std::chrono::duration<double>(timeout), [&] { return done; });
  lk.unlock();
  exec.stop();
  std::lock_guard lk2(m);
  std::printf("sub received=%llu bytes=%llu first_ns=%lld last_ns=%lld p50_us=%.3f p99_us=%.3f\n",
              (unsigned long long)st.received, (unsigned long long)st.bytes, (long long)st.first_ns,
              (long long)st.last_ns, st.pct(0.5), st.pct(0.99));
  return done ? 0 : 1;
}

// Cyclone's own ddsperf, pub and sub in two processes with the same configuration,
// as the reference for `inter`. Returns its sustained MB/s (0 if it could not run).
double run_ddsperf(std::size_t size, double rate, double duration) {
  bringup::SpawnOptions so;
  so.argv = {"ddsperf", "-D", std::to_string(static_cast<int>(duration + 3.999)), "-Qminmatch:1", "sub"};
  so.out = bringup::Stream::Pipe;
  so.err = bringup::Stream::ToStdout;
  const bringup::Child sub_proc = bringup::spawn(so);
  FILE* sub = fdopen(sub_proc.out_fd, "r");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  bringup::SpawnOptions po;
  po.argv = {"ddsperf", "-D", std::to_string(static_cast<int>(duration + 0.999)), "pub"};
  if (rate > 0) po.argv.push_back(fmt("%g", rate) + "Hz");
  po.argv.insert(po.argv.end(), {"size", std::to_string(size)});
  po.out = bringup::Stream::Null;
  po.err = bringup::Stream::ToStdout;
  const pid_t pub = bringup::spawn(po).pid;
  char line[512];
  double t0 = -1, t1 = -1;
  unsigned long long n0 = 0, n1 = 0;
  while (std::fgets(line, sizeof line, sub)) {
    int pid;
    double t;
    unsigned long long sz_seen, total;
    if (std::sscanf(line, "[%d] %lf size %llu total %llu", &pid, &t, &sz_seen, &total) != 4 || total == 0) continue;
    // First and last report with data: the rate between them is the sustained rate.
    if (t0 < 0) t0 = t, n0 = total;
    if (total > n1) t1 = t, n1 = total;
  }
  bringup::wait_child(pub);
  fclose(sub);
  bringup::wait_child(sub_proc.pid);
  if (t1 <= t0) return 0;
  return static_cast<double>(n1 - n0) * static_cast<double>(size) / (t1 - t0) / 1e6;
}

}  // namespace


int cmd_bench(Args a) {
  if (a.rest().empty()) throw Error("usage: dockline bench transport ...");
  std::string what = a.rest()[0];
  a.rest().erase(a.rest().begin());
  if (what == "transport-sub") {
    auto topic = a.option("--topic");
    double timeout = a.number("--timeout", 60, 1, 3600);
    if (!topic) throw Error("--topic needed");
    return run_subscriber(*topic, timeout);
  }
  if (what == "sim") return bench_sim(a);
  if (what == "perception") return bench_perception(a);
  if (what == "record") return bench_record(a);
  if (what == "camera") return bench_camera(a);
  if (what != "transport") throw Error("unknown benchmark '" + what + "' (transport, sim, perception, record, camera)");
  auto size = static_cast<std::size_t>(a.number("--size", 1024, 1, 256e6));
  double rate = a.number("--rate", 100, 0, 1e6);
  double duration = a.number("--duration", 5, 0.1, 3600);
  std::string mode = a.option("--mode").value_or("inter");
  bool ddsperf = a.flag("--ddsperf");
  a.no_more_options();
  if (mode != "inter" && mode != "intra") throw Error("--mode must be inter or intra, got '" + mode + "'");
  // A topic of this run's own: benchmarks side by side never hear each other.
  const std::string topic = topic_in("", topics::kBenchBlob) + "_" + std::to_string(getpid());
  Pool pool(size, 4);

  if (mode == "intra") {
    init_runtime("bench");
    std::mutex m;
    std::unordered_map<uint64_t, const void*> sent_ptrs;
    Stats st;
    Executor exec("bench-sub", Runtime::get().clock());
    Subscription<Blob> sub(topic, kBenchQos, exec, [&](const MsgPtr<Blob>& b) {
      int64_t now = Clock::steady_ns();
      std::lock_guard lk(m);
      if (st.received == 0) st.first_ns = now;
      st.last_ns = now;
      st.received++;
      st.bytes += b->data._length;
      st.lat_us.push_back(static_cast<double>(now - b->send_time_ns) * 1e-3);
      // Zero copy means the subscriber sees the very object that was published.
      auto it = sent_ptrs.find(b->seq);
      if (it == sent_ptrs.end() || it->second != b.get()) st.copied_bytes += b->data._length;
    });
    Publisher<Blob> pub(topic, kBenchQos);
    exec.start_thread();
    uint64_t sent = publish_loop(pub, pool, rate, duration, &sent_ptrs, &m);
    // Let the subscriber drain what is queued.
    for (int i = 0; i < 200; ++i) {
      {
        std::lock_guard lk(m);
        if (st.received >= sent) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    exec.stop();
    std::lock_guard lk(m);
    print_result("intra", size, sent, st, st.pct(0.50), st.pct(0.99), " copied_bytes=" + std::to_string(st.copied_bytes));
    return 0;
  }

  // inter: the subscriber is another process (this binary, `bench transport-sub`).
  bringup::SpawnOptions so;
  so.argv = {self_exe(), "bench", "transport-sub", "--topic", topic, "--timeout", fmt("%g", duration + 60)};
  so.out = bringup::Stream::Pipe;
  const bringup::Child child = bringup::spawn(so);
  FILE* in = fdopen(child.out_fd, "r");
  init_runtime("bench");
  Publisher<Blob> pub(topic, kBenchQos);
  char line[512];
  if (!std::fgets(line, sizeof line, in) || std::strncmp(line, "ready", 5) != 0)
    throw Error("benchmark subscriber did not start");
  if (!pub.wait_for_readers(1, 30)) throw Error("benchmark subscriber not matched within 30 s");
  uint64_t sent = publish_loop(pub, pool, rate, duration, nullptr, nullptr);
  // Reliable: the end marker arrives after every sample before it.
  auto end = make_msg<Blob>();
  end->seq = kEndSeq;
  set_string(end->header.frame_id, "bench");
  pub.publish(std::shared_ptr<const Blob>(end));
  Stats st;
  unsigned long long rec = 0, bytes = 0;
  long long first = 0, last = 0;
  double p50 = 0, p99 = 0;
  bool got = false;
  while (std::fgets(line, sizeof line, in)) {
    if (std::sscanf(line, "sub received=%llu bytes=%llu first_ns=%lld last_ns=%lld p50_us=%lf p99_us=%lf", &rec,
                    &bytes, &first, &last, &p50, &p99) == 6)
      got = true;
  }
  bringup::wait_child(child.pid);
  fclose(in);
  if (!got) throw Error("benchmark subscriber gave no result");
  st.received = rec;
  st.bytes = bytes;
  st.first_ns = first;
  st.last_ns = last;
  std::string extra;
  if (ddsperf) {
    double ref = run_ddsperf(size, rate, duration);
    extra = " ddsperf_MBps=" + fmt("%.1f", ref) + " ratio=" + fmt("%.2f", ref > 0 ? st.mbps() / ref : 0.0);
  }
  print_result("inter", size, sent, st, p50, p99, extra);
  return sent > rec ? 1 : 0;
}

}  // namespace dockline::cli
