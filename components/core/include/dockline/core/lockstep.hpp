#pragma once
// Lockstep simulated time (SIL), after PX4 SITL's and Gazebo's lockstep: the world
// advances only when every process in the loop has finished with what the previous step
// produced, so a mission runs as fast as the machine allows and the same seed gives the
// same run.
//
// The world (Master) runs each step of simulated time t in rounds. It writes the step's
// sensor samples (round 0), then probes every process: "run round r of step t". A process
// (its Agent, started by the Runtime) sets its clock to t and has each of its executors
// run, in a fixed order, the samples written before round r (their DDS source timestamp
// is t + round, see write_tag), then the timers due. It answers once everything it wrote
// is on its way to the readers and every Hold is released. Rounds go on until one passes
// in which no process wrote anything; then the world steps its physics.
// Samples written outside the loop (a CLI command, a heartbeat) carry the wall clock's
// timestamp and are handled when they arrive, as without lockstep.
//
// A process takes part when $DOCKLINE_LOCKSTEP=1 and its runtime follows the simulator's
// clock (launch files: `lockstep:=true`). A process that stops answering is named by the
// world after its deadline and left out until it answers again.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace dockline {

class Executor;

namespace lockstep {

// Source timestamps at or above this are the wall clock's (about 3 years of simulated time).
constexpr int64_t kWallTagMin = 100'000'000'000'000'000;

// $DOCKLINE_LOCKSTEP=1 (read once).
bool requested();
// This process takes part: requested() and the runtime follows the simulator's clock.
bool enabled();
// The tag of a sample written now: t + round during a round of the step at t (or t during
// the world's own writes of the step), -1 outside a round and on an Untagged thread.
int64_t write_tag();
// While one lives, what this thread writes is outside every round (the heartbeat thread:
// health says the process is alive, it is not part of the step).
class Untagged {
 public:
  Untagged();
  ~Untagged();
  Untagged(const Untagged&) = delete;
  Untagged& operator=(const Untagged&) = delete;

 private:
  bool before_;
};
inline bool is_round_tag(int64_t ts) { return ts >= 0 && ts < kWallTagMin; }

// Keeps the current round of this process open while work started in it completes on
// another thread (a camera frame on its way over GigE): the process answers the round
// only when every hold is released. Outside lockstep a Hold does nothing.
class Hold {
 public:
  Hold() = default;
  explicit Hold(std::string what);
  ~Hold() { release(); }
  Hold(Hold&& o) noexcept : active_(o.active_) { o.active_ = false; }
  Hold& operator=(Hold&& o) noexcept;
  Hold(const Hold&) = delete;
  Hold& operator=(const Hold&) = delete;
  void release();
  bool held() const { return active_; }

 private:
  bool active_ = false;
};

// Blocks until this process has run round 1 of a step at or after t_ns (the samples the
// world wrote for that step handled, the timers due run), the timeout passes (false) or
// the process is not in lockstep (true at once).
bool wait_step_handled(int64_t t_ns, double timeout_s);

// The world's side. One per loop.
class Master {
 public:
  struct Options {
    std::vector<std::string> processes;  // process names that must answer (the world's own included)
    double deadline_s = 20;             // wall time a process may take for one round
    double roll_call_s = 120;           // wall time to wait for every process at the start
    double settle_s = 1.0;              // then wall time for DDS discovery to match every reader and writer
    // Called with a line naming what went wrong (a process missing its deadline, or back).
    std::function<void(const std::string&)> on_problem;
  };
  explicit Master(Options o);
  ~Master();
  Master(const Master&) = delete;
  Master& operator=(const Master&) = delete;

  // Waits until every process has answered (or roll_call_s passed: the missing ones are named).
  void roll_call();
  // The world's samples of the step at t_ns: begin before writing them (they are tagged
  // with the step), end after.
  void begin_writes(int64_t t_ns);
  void end_writes();
  // Runs the rounds of the step at t_ns until one passes in which no process wrote a
  // sample (the next would have nothing to handle; timers all run in the first round);
  // returns the number of rounds. Returns early when stop() is called.
  int run_step(int64_t t_ns);
  void stop();

  struct Stats {
    uint64_t steps = 0, rounds = 0;
    double wait_s = 0;  // wall time spent waiting for answers
    // Per process: wall time from a probe's arrival to its answer, summed over rounds
    // (where the time goes: rendering, transfer, detection, ...).
    std::vector<std::pair<std::string, double>> busy_s;
  };
  Stats stats() const;
  // Processes that missed their deadline and have not answered since.
  std::vector<std::string> missing() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

namespace detail {
// Called by the runtime: executors that take part, and each tagged sample written.
void register_executor(Executor* e);
void unregister_executor(Executor* e);
void note_written();
// The process answers roll calls only once its components exist (the component host
// calls it); a process that never calls it is ready once its runtime is.
void set_ready();
void require_ready_call();
// Started by Runtime::init when enabled(); stopped by Runtime's destructor.
void start_agent();
void stop_agent();
}  // namespace detail

}  // namespace lockstep
}  // namespace dockline
