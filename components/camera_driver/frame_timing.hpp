#pragma once
// Frame counting and time stamping of camera frames: plain logic, no DDS, no Aravis.
#include <cstdint>
#include <cstdlib>
#include <optional>

namespace dockline::camera_driver {

// Turns the camera's frame (block) ids into one increasing count that survives
// wrap-around and reconnects. GigE Vision 1.x block ids are 16 bit and skip 0
// (65535 is followed by 1; Aravis's fake camera starts at 65400 to show it).
class FrameCounter {
 public:
  // Returns the count of a frame with camera id `id`; gaps mean lost frames.
  uint64_t next(uint64_t id) {
    if (!last_) {
      count_ = count_ ? count_ + 1 : id;
    } else if (id > *last_) {
      count_ += id - *last_;
    } else if (*last_ <= 0xffff && id<*last_&& * last_ - id> 0x8000) {
      count_ += id + 0xffff - *last_;  // 16-bit wrap, 0 skipped
    } else {
      count_ += 1;  // out of order or a camera restart: keep counting up
    }
    last_ = id;
    return count_;
  }
  // The camera's ids restart after a reconnect; the count goes on from where it was.
  void reconnected() { last_.reset(); }

 private:
  std::optional<uint64_t> last_;
  uint64_t count_ = 0;
};

// Maps camera timestamps to the component's clock: offset = arrival - camera time,
// estimated from the first frame and then filtered. Arrival is late by a varying
// transfer time, so the filter follows the lower envelope: a smaller offset is taken
// at once, a larger one only slowly (to follow the drift between the two clocks).
// A jump larger than `reset_ns` (camera clock reset, reconnect, sim restart) restarts it.
class ClockOffsetFilter {
 public:
  explicit ClockOffsetFilter(double rise_gain = 0.01, int64_t reset_ns = 1'000'000'000)
      : rise_gain_(rise_gain), reset_ns_(reset_ns) {}
  // Returns the camera time `camera_ns` on the component clock.
  int64_t map(int64_t camera_ns, int64_t arrival_ns) {
    const int64_t o = arrival_ns - camera_ns;
    if (!offset_ || std::llabs(o - *offset_) > reset_ns_) {
      offset_ = o;
    } else if (o < *offset_) {
      offset_ = o;
    } else {
      *offset_ += static_cast<int64_t>(rise_gain_ * static_cast<double>(o - *offset_));
    }
    return camera_ns + *offset_;
  }
  void reset() { offset_.reset(); }
  std::optional<int64_t> offset_ns() const { return offset_; }

 private:
  double rise_gain_;
  int64_t reset_ns_;
  std::optional<int64_t> offset_;
};

}  // namespace dockline::camera_driver
