#pragma once
// One GigE Vision camera through Aravis: open by address, configure, stream into a
// fixed pool of buffers. Plain types only (no DDS); used from one thread at a time.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

// Aravis and GLib types, kept out of the users' includes.
typedef struct _ArvCamera ArvCamera;
typedef struct _ArvStream ArvStream;
typedef struct _ArvBuffer ArvBuffer;

namespace dockline::camera_driver {

// The camera answered but refuses a feature or value: fix the configuration.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The camera cannot be reached, is controlled by someone else, or stopped answering.
class ConnectError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CameraSettings {
  std::string address;           // IPv4 address of the camera (or a device id with allow_discovery)
  bool allow_discovery = false;  // ids other than an address make Aravis broadcast on every interface
  std::string pixel_format = "Mono8";
  int binning = 1;                 // [-] horizontal and vertical
  int width = 0, height = 0;       // [px] output (binned) pixels; 0 = as large as the sensor allows
  int offset_x = 0, offset_y = 0;  // [px] output (binned) pixels
  double exposure_us = 0;          // [us] 0 = keep the camera's setting
  double gain_db = 0;              // [dB] (raw units on cameras that only have GainRaw)
  double frame_rate = 4.0;         // [Hz] 0 = keep the camera's setting
  std::string trigger_mode = "Off";
  std::string trigger_source = "Software";  // TriggerSource with trigger_mode On
  int packet_size = 0;  // [B] 0 = negotiate
  bool packet_resend = true;
  bool socket_buffer_auto = true;
  int socket_buffer_size = 0;  // [B] 0 = Aravis's choice (auto mode)
  int buffers = 4;             // stream buffers in the pool
};

// What the camera runs with, read back after configuration.
struct AppliedSettings {
  std::string model;  // vendor and model
  std::string pixel_format;
  uint32_t pixel_format_code = 0;  // GenICam PFNC code
  int binning_x = 1, binning_y = 1;
  int offset_x = 0, offset_y = 0, width = 0, height = 0;  // [px] output pixels
  int sensor_width = 0, sensor_height = 0;                // [px] full sensor, unbinned
  double exposure_s = 0;                                  // [s]
  double gain = 0;                                        // [dB] (or raw, see gain_feature)
  std::string gain_feature;                               // "Gain" or "GainRaw"
  double frame_rate = 0;                                  // [Hz] 0 = unknown
  bool triggered = false;
  unsigned packet_size = 0;  // [B]
  std::size_t payload = 0;   // [B] per frame
};

// A received frame; valid until AravisCamera::release().
struct Frame {
  bool complete = false;  // status SUCCESS
  std::string status;     // Aravis buffer status when incomplete
  const uint8_t* data = nullptr;
  std::size_t size = 0;  // [B] image bytes (height * step)
  uint32_t width = 0, height = 0, step = 0;
  uint32_t pixel_format = 0;
  uint64_t frame_id = 0;  // camera block id
  int64_t camera_ns = 0;  // camera timestamp (0: the camera gives none)
  int64_t system_ns = 0;  // wall clock when Aravis completed the buffer
};

struct StreamStats {
  uint64_t completed = 0, failures = 0, underruns = 0;  // buffers
  uint64_t resent_packets = 0, missing_packets = 0, resend_requests = 0;
  StreamStats& operator+=(const StreamStats& o);
};

class AravisCamera {
 public:
  // Opens and configures the camera (features in a fixed order, see README) and
  // allocates the buffers; acquisition is not started yet. Throws ConnectError or
  // ConfigError naming the camera, the feature, the value and the camera's bounds.
  explicit AravisCamera(const CameraSettings& s);
  // Stops acquisition and frees the buffers; after mark_lost() it does not talk to the
  // camera first, after abandon() it leaks everything (no GVCP timeouts at all).
  ~AravisCamera();
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  void start();  // AcquisitionStart; throws ConnectError
  // Waits up to `timeout_s` for the next buffer (nullopt: none). Call release() after each frame.
  std::optional<Frame> next(double timeout_s);
  void release();
  StreamStats stats() const;
  // The device's GVCP heartbeat failed (Aravis's "control-lost" signal).
  bool control_lost() const;
  void mark_lost() { lost_ = true; }
  void abandon() {
    lost_ = true;
    abandoned_ = true;
  }

  // Run-time changes (between frames). Throw ConfigError (value refused) or ConnectError.
  void set_exposure_us(double us);
  void set_gain(double g);
  void set_frame_rate(double hz);
  // TriggerSoftware (trigger_mode On, trigger_source Software). Safe from another thread
  // than the one popping frames (Aravis serialises GVCP). Throws ConnectError.
  void software_trigger();
  // The region in output (binned) pixels.
  struct Region {
    int offset_x = 0, offset_y = 0, width = 0, height = 0;
    bool operator==(const Region&) const = default;
    bool contains(const Region& o) const {
      return o.offset_x >= offset_x && o.offset_y >= offset_y && o.offset_x + o.width <= offset_x + width &&
             o.offset_y + o.height <= offset_y + height;
    }
  };
  // The region configured at start (the largest the driver uses), and the one applied now.
  const Region& configured_region() const { return configured_; }
  Region region() const { return {applied_.offset_x, applied_.offset_y, applied_.width, applied_.height}; }
  // `want` made acceptable to the camera: widened (never cut) to the increments of Width,
  // Height, OffsetX and OffsetY and kept inside the configured region.
  Region snap(const Region& want) const;
  // Moves the camera's own window (GenICam order: acquisition stopped, offsets to 0, Width,
  // Height, then the offsets; acquisition started again); the pool's buffers, sized for the
  // configured region, fit every smaller one. Frames still queued from the old region are
  // dropped (returned, counted). Throws ConfigError (refused) or ConnectError.
  void set_region(const Region& r);
  uint64_t region_drops() const { return region_drops_; }
  struct Bounds {
    double exposure_us_min = 0, exposure_us_max = 0, gain_min = 0, gain_max = 0, frame_rate_min = 0, frame_rate_max = 0;
  };
  const Bounds& bounds() const { return bounds_; }
  const AppliedSettings& applied() const { return applied_; }
  const std::string& address() const { return s_.address; }

  // One GVCP read of the Version register (unicast to `address`:3956, no discovery):
  // nullopt when the camera answers within `timeout_s`, else why not.
  static std::optional<std::string> probe(const std::string& address, double timeout_s);
  // True when `s` is a dotted IPv4 address.
  static bool is_ipv4(const std::string& s);
  // sensor_msgs encoding of a GenICam pixel format ("" when not supported).
  static std::string encoding(uint32_t pixel_format);

 private:
  void open();
  void configure();
  void create_stream();
  void read_back();
  std::string where(const std::string& feature) const;

  CameraSettings s_;
  AppliedSettings applied_;
  Bounds bounds_;
  ArvCamera* camera_ = nullptr;
  ArvStream* stream_ = nullptr;
  ArvBuffer* held_ = nullptr;
  std::string exposure_feature_, rate_feature_;  // "" where the camera has none
  struct LostFlag;
  LostFlag* lost_flag_ = nullptr;  // owned by the signal handler (freed with the device)
  Region configured_;
  int inc_w_ = 1, inc_h_ = 1, inc_x_ = 1, inc_y_ = 1;  // increments of Width, Height, OffsetX, OffsetY
  int min_w_ = 1, min_h_ = 1;
  uint64_t region_drops_ = 0;
  bool started_ = false;
  bool lost_ = false;
  bool abandoned_ = false;
};

}  // namespace dockline::camera_driver
