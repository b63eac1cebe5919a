#include "aravis_camera.hpp"

#include <arpa/inet.h>
#include <arv.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>

namespace dockline::camera_driver {

struct AravisCamera::LostFlag {
  std::atomic<bool> lost{false};
};

namespace {

constexpr uint16_t kGvcpPort = 3956;

struct GErr {
  GError* e = nullptr;
  GErr() = default;
  GErr(const GErr&) = delete;
  GErr& operator=(const GErr&) = delete;
  ~GErr() { clear(); }
  void clear() {
    if (e) g_error_free(e);
    e = nullptr;
  }
  GError** out() {
    clear();
    return &e;
  }
  explicit operator bool() const { return e != nullptr; }
  std::string msg() const { return e ? e->message : ""; }
};

// Errors of the link (camera gone, not answering) as opposed to refused values.
bool is_link_error(const GError* e) {
  if (!e) return false;
  if (e->domain == ARV_DEVICE_ERROR &&
      (e->code == ARV_DEVICE_ERROR_TIMEOUT || e->code == ARV_DEVICE_ERROR_NOT_CONNECTED ||
       e->code == ARV_DEVICE_ERROR_TRANSFER_ERROR || e->code == ARV_DEVICE_ERROR_NOT_FOUND ||
       e->code == ARV_DEVICE_ERROR_NOT_CONTROLLER))
    return true;
  // GenICam nodes wrap the transport's error: "[Width] [WidthRegister] GigEVision write_register timeout"
  return std::strstr(e->message, "timeout") != nullptr;
}

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

const char* status_name(ArvBufferStatus s) {
  switch (s) {
    case ARV_BUFFER_STATUS_SUCCESS:
      return "success";
    case ARV_BUFFER_STATUS_CLEARED:
      return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT:
      return "timeout";
    case ARV_BUFFER_STATUS_MISSING_PACKETS:
      return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID:
      return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH:
      return "size mismatch";
    case ARV_BUFFER_STATUS_FILLING:
      return "filling";
    case ARV_BUFFER_STATUS_ABORTED:
      return "aborted";
    default:
      return "unknown";
  }
}

void on_control_lost(ArvDevice*, gpointer flag) { static_cast<std::atomic<bool>*>(flag)->store(true); }

}  // namespace

StreamStats& StreamStats::operator+=(const StreamStats& o) {
  completed += o.completed;
  failures += o.failures;
  underruns += o.underruns;
  resent_packets += o.resent_packets;
  missing_packets += o.missing_packets;
  resend_requests += o.resend_requests;
  return *this;
}

bool AravisCamera::is_ipv4(const std::string& s) {
  in_addr a;
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

std::string AravisCamera::encoding(uint32_t f) {
  switch (f) {
    case ARV_PIXEL_FORMAT_MONO_8:
      return "mono8";
    case ARV_PIXEL_FORMAT_MONO_16:
      return "mono16";
    case ARV_PIXEL_FORMAT_BAYER_RG_8:
      return "bayer_rggb8";
    case ARV_PIXEL_FORMAT_BAYER_BG_8:
      return "bayer_bggr8";
    case ARV_PIXEL_FORMAT_BAYER_GB_8:
      return "bayer_gbrg8";
    case ARV_PIXEL_FORMAT_BAYER_GR_8:
      return "bayer_grbg8";
    case ARV_PIXEL_FORMAT_RGB_8_PACKED:
      return "rgb8";
    case ARV_PIXEL_FORMAT_BGR_8_PACKED:
      return "bgr8";
    default:
      return "";
  }
}

std::optional<std::string> AravisCamera::probe(const std::string& address, double timeout_s) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(kGvcpPort);
  if (inet_pton(AF_INET, address.c_str(), &to.sin_addr) != 1) return "'" + address + "' is not an IPv4 address";
  int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("socket: ") + std::strerror(errno);
  struct Closer {
    int fd;
    ~Closer() { close(fd); }
  } closer{fd};
  // connect(): only the camera's answers arrive, and on a host without a GVCP server
  // the ICMP "port unreachable" comes back as ECONNREFUSED at once.
  if (connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0)
    return "no route to " + address + ": " + std::strerror(errno);
  static std::atomic<uint16_t> next_id{1};
  uint16_t id = next_id++;
  if (id == 0) id = next_id++;
  // GVCP READREG_CMD (0x0080), ack required, one register: 0x0000 (Version).
  const uint8_t cmd[12] = {0x42, 0x01, 0x00, 0x80, 0x00, 0x04, uint8_t(id >> 8), uint8_t(id & 0xff), 0, 0, 0, 0};
  if (send(fd, cmd, sizeof cmd, 0) != static_cast<ssize_t>(sizeof cmd))
    return "sending to " + address + ":3956 failed: " + std::strerror(errno);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd, POLLIN, 0};
    if (left.count() <= 0 || poll(&p, 1, static_cast<int>(left.count())) == 0)
      return "no answer on GVCP port " + address + ":3956 within " + num(timeout_s) + " s";
    uint8_t ack[64];
    ssize_t n = recv(fd, ack, sizeof ack, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == ECONNREFUSED) return "nothing listens on GVCP port " + address + ":3956";
      return "receiving from " + address + ":3956 failed: " + std::strerror(errno);
    }
    if (n >= 8 && ack[2] == 0x00 && ack[3] == 0x81 && ack[6] == cmd[6] && ack[7] == cmd[7]) return std::nullopt;
  }
}

AravisCamera::AravisCamera(const CameraSettings& s) : s_(s) {
  try {
    open();
    configure();
    read_back();
    create_stream();
    configured_ = region();
    auto inc = [&](const char* f) {
      gint64 i = arv_camera_get_integer_increment(camera_, f, nullptr);
      return static_cast<int>(std::max<gint64>(1, i));
    };
    inc_w_ = inc("Width"), inc_h_ = inc("Height");
    inc_x_ = arv_camera_is_feature_available(camera_, "OffsetX", nullptr) ? inc("OffsetX") : 0;
    inc_y_ = arv_camera_is_feature_available(camera_, "OffsetY", nullptr) ? inc("OffsetY") : 0;
    if (applied_.pixel_format.rfind("Bayer", 0) == 0) {  // whole 2x2 cells, so the mosaic keeps its phase
      for (int* i : {&inc_w_, &inc_h_}) *i = std::lcm(*i, 2);
      for (int* i : {&inc_x_, &inc_y_})
        if (*i) *i = std::lcm(*i, 2);
    }
    gint lo = 1, hi = 1;
    arv_camera_get_width_bounds(camera_, &lo, &hi, nullptr);
    min_w_ = std::max(1, lo);
    arv_camera_get_height_bounds(camera_, &lo, &hi, nullptr);
    min_h_ = std::max(1, lo);
  } catch (...) {
    lost_ = true;  // nothing was started; free without further requests
    if (stream_) g_object_unref(stream_);
    if (camera_) g_object_unref(camera_);
    stream_ = nullptr;
    camera_ = nullptr;
    throw;
  }
}

AravisCamera::~AravisCamera() {
  // Every request to a camera that is gone costs Aravis 5 x 500 ms of GVCP retries:
  // a lost camera is not asked to stop, an abandoned one is not even released.
  if (abandoned_) return;
  if (started_ && !lost_) {
    GErr e;
    arv_camera_stop_acquisition(camera_, e.out());
  }
  if (held_) g_object_unref(held_);
  if (stream_) g_object_unref(stream_);  // frees the buffers still queued
  if (camera_) g_object_unref(camera_);  // also frees lost_flag_ (signal handler data)
}

std::string AravisCamera::where(const std::string& feature) const { return "camera " + s_.address + ": " + feature; }

void AravisCamera::open() {
  GErr e;
  if (is_ipv4(s_.address)) {
    // Open by address without any discovery: the interface is the one the kernel
    // routes to the camera (connect() on a UDP socket sends nothing).
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(kGvcpPort);
    inet_pton(AF_INET, s_.address.c_str(), &to.sin_addr);
    sockaddr_in local{};
    socklen_t len = sizeof local;
    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    bool routed = fd >= 0 && connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0;
    int err = errno;
    if (fd >= 0) close(fd);
    if (!routed) throw ConnectError("camera " + s_.address + ": no route: " + std::strerror(err));
    char ifname[INET_ADDRSTRLEN];
    inet_ntop(AF_INET, &local.sin_addr, ifname, sizeof ifname);
    GInetAddress* iface = g_inet_address_new_from_string(ifname);
    GInetAddress* dev_addr = g_inet_address_new_from_string(s_.address.c_str());
    ArvDevice* device = arv_gv_device_new(iface, dev_addr, e.out());
    g_object_unref(iface);
    g_object_unref(dev_addr);
    if (!device) throw ConnectError("camera " + s_.address + ": cannot open: " + e.msg());
    camera_ = arv_camera_new_with_device(device, e.out());
    g_object_unref(device);  // the camera holds its own reference
  } else {
    // A device id: Aravis looks it up with broadcast discovery (allowed by the caller).
    camera_ = arv_camera_new(s_.address.c_str(), e.out());
  }
  if (!camera_) throw ConnectError("camera " + s_.address + ": cannot open: " + e.msg());
  ArvDevice* device = arv_camera_get_device(camera_);
  if (ARV_IS_GV_DEVICE(device) && !arv_gv_device_is_controller(ARV_GV_DEVICE(device)))
    throw ConnectError("camera " + s_.address + ": controlled by another application (control privilege refused)");
  // The flag lives as long as the device (whose heartbeat thread sets it), also when abandoned.
  lost_flag_ = new LostFlag;
  g_object_set_data_full(G_OBJECT(device), "dockline-lost-flag", lost_flag_,
                         [](gpointer p) { delete static_cast<LostFlag*>(p); });
  g_signal_connect(device, "control-lost", G_CALLBACK(on_control_lost), &lost_flag_->lost);
  const char* vendor = arv_camera_get_vendor_name(camera_, e.out());
  std::string v = vendor ? vendor : "";
  const char* model = arv_camera_get_model_name(camera_, e.out());
  applied_.model = v + (model ? std::string(v.empty() ? "" : " ") + model : "");
}

void AravisCamera::configure() {
  GErr e;
  auto has = [&](const char* f) {
    GErr x;
    return arv_camera_is_feature_available(camera_, f, x.out()) && !x;
  };
  auto fail = [&](const std::string& feature, const std::string& what) -> std::runtime_error {
    if (is_link_error(e.e)) return ConnectError(where(feature) + ": " + what + ": " + e.msg());
    return ConfigError(where(feature) + ": " + what + (e ? ": " + e.msg() : ""));
  };
  auto require = [&](const char* f, const std::string& why) {
    if (!has(f)) throw ConfigError(where(f) + ": the camera has no such feature (needed for " + why + ")");
  };
  auto set_enum = [&](const char* f, const std::string& value) {
    e.clear();
    if (!arv_camera_is_enumeration_entry_available(camera_, f, value.c_str(), e.out())) {
      if (is_link_error(e.e)) throw fail(f, "reading failed");
      guint n = 0;
      GErr x;
      const char** entries = arv_camera_dup_available_enumerations_as_strings(camera_, f, &n, x.out());
      std::string list;
      for (guint i = 0; entries && i < n; ++i) list += (i ? ", " : "") + std::string(entries[i]);
      g_free(entries);
      e.clear();
      throw ConfigError(where(f) + ": value '" + value + "' is not supported by the camera (available: " + list + ")");
    }
    arv_camera_set_string(camera_, f, value.c_str(), e.out());
    if (e) throw fail(f, "setting '" + value + "' failed");
    const char* now = arv_camera_get_string(camera_, f, e.out());
    if (e) throw fail(f, "reading back failed");
    if (!now || value != now)
      throw ConfigError(where(f) + ": set to '" + value + "' but the camera reports '" + (now ? now : "") + "'");
  };
  auto set_int = [&](const char* f, int64_t v) {
    gint64 lo = 0, hi = 0;
    arv_camera_get_integer_bounds(camera_, f, &lo, &hi, e.out());
    if (e) throw fail(f, "reading its bounds failed");
    gint64 inc = arv_camera_get_integer_increment(camera_, f, e.out());
    if (e || inc < 1) inc = 1;
    e.clear();
    if (v < lo || v > hi || (v - lo) % inc != 0)
      throw ConfigError(where(f) + ": value " + std::to_string(v) + " is outside the camera's bounds [" +
                        std::to_string(lo) + ", " + std::to_string(hi) + "]" +
                        (inc > 1 ? " in steps of " + std::to_string(inc) : std::string()));
    arv_camera_set_integer(camera_, f, v, e.out());
    if (e) throw fail(f, "setting " + std::to_string(v) + " failed");
    gint64 now = arv_camera_get_integer(camera_, f, e.out());
    if (e) throw fail(f, "reading back failed");
    if (now != v)
      throw ConfigError(where(f) + ": set to " + std::to_string(v) + " but the camera reports " + std::to_string(now));
  };
  auto set_float = [&](const char* f, double v, const char* unit) {
    double lo = 0, hi = 0;
    arv_camera_get_float_bounds(camera_, f, &lo, &hi, e.out());
    if (e) throw fail(f, "reading its bounds failed");
    if (v < lo || v > hi)
      throw ConfigError(where(f) + ": value " + num(v) + " " + unit + " is outside the camera's bounds [" + num(lo) +
                        ", " + num(hi) + "] " + unit);
    arv_camera_set_float(camera_, f, v, e.out());
    if (e) throw fail(f, "setting " + num(v) + " failed");
  };
  auto set_off = [&](const char* f) {  // auto modes off, where the camera has them
    if (has(f) && arv_camera_is_enumeration_entry_available(camera_, f, "Off", nullptr)) set_enum(f, "Off");
  };

  // 1. PixelFormat
  require("PixelFormat", "pixel_format");
  set_enum("PixelFormat", s_.pixel_format);
  // 2. Binning (changes the bounds of the region)
  for (const char* f : {"BinningHorizontal", "BinningVertical"}) {
    if (!has(f)) {
      if (s_.binning != 1) require(f, "binning " + std::to_string(s_.binning));
      continue;
    }
    set_int(f, s_.binning);
  }
  // 3. Region: offsets to 0 first (so every size is allowed), then the size, then the offsets.
  const bool has_ox = has("OffsetX"), has_oy = has("OffsetY");
  if (has_ox) set_int("OffsetX", 0);
  if (has_oy) set_int("OffsetY", 0);
  require("Width", "width");
  require("Height", "height");
  auto full = [&](const char* f, int offset) {
    gint64 lo = 0, hi = 0;
    arv_camera_get_integer_bounds(camera_, f, &lo, &hi, e.out());
    if (e) throw fail(f, "reading its bounds failed");
    gint64 inc = arv_camera_get_integer_increment(camera_, f, nullptr);
    if (inc < 1) inc = 1;
    gint64 v = hi - offset;
    return v - (v - lo) % inc;
  };
  set_int("Width", s_.width > 0 ? s_.width : full("Width", s_.offset_x));
  set_int("Height", s_.height > 0 ? s_.height : full("Height", s_.offset_y));
  if (s_.offset_x != 0) {
    if (!has_ox) require("OffsetX", "offset_x");
    set_int("OffsetX", s_.offset_x);
  }
  if (s_.offset_y != 0) {
    if (!has_oy) require("OffsetY", "offset_y");
    set_int("OffsetY", s_.offset_y);
  }
  // 4. ExposureTime (ExposureTimeAbs on older GigE cameras)
  const char* exposure = has("ExposureTime") ? "ExposureTime" : has("ExposureTimeAbs") ? "ExposureTimeAbs" : nullptr;
  if (s_.exposure_us > 0) {
    if (!exposure) require("ExposureTime", "exposure_us");
    set_off("ExposureAuto");
    set_float(exposure, s_.exposure_us, "us");
  }
  // 5. Gain (GainRaw, in raw units, where the camera has no Gain in dB)
  set_off("GainAuto");
  if (has("Gain")) {
    set_float("Gain", s_.gain_db, "dB");
    applied_.gain_feature = "Gain";
  } else if (has("GainRaw")) {
    if (std::fabs(s_.gain_db - std::round(s_.gain_db)) > 1e-9)
      throw ConfigError(where("GainRaw") + ": value " + num(s_.gain_db) +
                        " is not an integer (this camera's gain is in raw units, not dB)");
    set_int("GainRaw", static_cast<int64_t>(std::llround(s_.gain_db)));
    applied_.gain_feature = "GainRaw";
  } else if (s_.gain_db != 0) {
    require("Gain", "gain_db");
  }
  // 6. AcquisitionFrameRate (enabled first where the camera needs that)
  const char* rate = has("AcquisitionFrameRate")      ? "AcquisitionFrameRate"
                     : has("AcquisitionFrameRateAbs") ? "AcquisitionFrameRateAbs"
                                                      : nullptr;
  if (s_.frame_rate > 0) {
    if (has("AcquisitionFrameRateEnable")) {
      arv_camera_set_boolean(camera_, "AcquisitionFrameRateEnable", TRUE, e.out());
      if (e) throw fail("AcquisitionFrameRateEnable", "setting true failed");
    }
    if (!rate) require("AcquisitionFrameRate", "frame_rate (0 keeps the camera's own rate)");
    set_float(rate, s_.frame_rate, "Hz");
  }
  // 7. TriggerMode (of the FrameStart trigger), its source first
  if (has("TriggerSelector") &&
      arv_camera_is_enumeration_entry_available(camera_, "TriggerSelector", "FrameStart", nullptr))
    set_enum("TriggerSelector", "FrameStart");
  if (s_.trigger_mode == "On") {
    if (!has("TriggerSource")) require("TriggerSource", "trigger_source " + s_.trigger_source);
    set_enum("TriggerSource", s_.trigger_source);
  }
  if (has("TriggerMode"))
    set_enum("TriggerMode", s_.trigger_mode);
  else if (s_.trigger_mode != "Off")
    require("TriggerMode", "trigger_mode " + s_.trigger_mode);
  applied_.triggered = s_.trigger_mode == "On";
  if (has("AcquisitionMode")) set_enum("AcquisitionMode", "Continuous");

  // Bounds for run-time changes.
  exposure_feature_ = exposure ? exposure : "";
  rate_feature_ = rate ? rate : "";
  if (exposure)
    arv_camera_get_float_bounds(camera_, exposure, &bounds_.exposure_us_min, &bounds_.exposure_us_max, nullptr);
  if (applied_.gain_feature == "Gain") {
    arv_camera_get_float_bounds(camera_, "Gain", &bounds_.gain_min, &bounds_.gain_max, nullptr);
  } else if (applied_.gain_feature == "GainRaw") {
    gint64 lo = 0, hi = 0;
    arv_camera_get_integer_bounds(camera_, "GainRaw", &lo, &hi, nullptr);
    bounds_.gain_min = static_cast<double>(lo);
    bounds_.gain_max = static_cast<double>(hi);
  }
  if (rate) arv_camera_get_float_bounds(camera_, rate, &bounds_.frame_rate_min, &bounds_.frame_rate_max, nullptr);

  // GigE Vision transport: packet size.
  if (arv_camera_is_gv_device(camera_)) {
    if (s_.packet_size == 0) {
      guint ps = arv_camera_gv_auto_packet_size(camera_, e.out());
      if (e && is_link_error(e.e)) throw fail("GevSCPSPacketSize", "negotiating the packet size failed");
      (void)ps;  // a camera without test packets keeps its packet size
      e.clear();
    } else {
      arv_camera_gv_set_packet_size_adjustment(camera_, ARV_GV_PACKET_SIZE_ADJUSTMENT_NEVER);
      set_int("GevSCPSPacketSize", s_.packet_size);
    }
  }
}

void AravisCamera::read_back() {
  GErr e;
  const char* pf = arv_camera_get_pixel_format_as_string(camera_, e.out());
  applied_.pixel_format = pf ? pf : "";
  applied_.pixel_format_code = static_cast<uint32_t>(arv_camera_get_pixel_format(camera_, e.out()));
  if (arv_camera_is_binning_available(camera_, nullptr)) {
    arv_camera_get_binning(camera_, &applied_.binning_x, &applied_.binning_y, e.out());
  }
  arv_camera_get_region(camera_, &applied_.offset_x, &applied_.offset_y, &applied_.width, &applied_.height, e.out());
  if (e && is_link_error(e.e)) throw ConnectError(where("region") + ": reading back failed: " + e.msg());
  arv_camera_get_sensor_size(camera_, &applied_.sensor_width, &applied_.sensor_height, e.out());
  if (e || applied_.sensor_width <= 0) {
    // No SensorWidth/Height: the largest region at binning 1 is the best guess.
    gint lo, hi;
    arv_camera_get_width_bounds(camera_, &lo, &hi, nullptr);
    applied_.sensor_width = hi * applied_.binning_x;
    arv_camera_get_height_bounds(camera_, &lo, &hi, nullptr);
    applied_.sensor_height = hi * applied_.binning_y;
  }
  e.clear();
  if (!exposure_feature_.empty())
    applied_.exposure_s = arv_camera_get_float(camera_, exposure_feature_.c_str(), e.out()) * 1e-6;
  if (applied_.gain_feature == "Gain") applied_.gain = arv_camera_get_float(camera_, "Gain", e.out());
  if (applied_.gain_feature == "GainRaw")
    applied_.gain = static_cast<double>(arv_camera_get_integer(camera_, "GainRaw", e.out()));
  if (!rate_feature_.empty()) applied_.frame_rate = arv_camera_get_float(camera_, rate_feature_.c_str(), e.out());
  if (arv_camera_is_gv_device(camera_)) applied_.packet_size = arv_camera_gv_get_packet_size(camera_, e.out());
  applied_.payload = arv_camera_get_payload(camera_, e.out());
  if (e && is_link_error(e.e)) throw ConnectError("camera " + s_.address + ": reading back failed: " + e.msg());
}

void AravisCamera::create_stream() {
  GErr e;
  stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, e.out());
  if (!stream_) {
    if (e.e && e.e->domain == ARV_DEVICE_ERROR && e.e->code == ARV_DEVICE_ERROR_NO_STREAM_CHANNEL)
      throw ConfigError("camera " + s_.address + ": no stream channel: " + e.msg());
    throw ConnectError("camera " + s_.address + ": creating the stream failed: " + e.msg());
  }
  if (ARV_IS_GV_STREAM(stream_)) {
    g_object_set(stream_, "packet-resend",
                 s_.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER,
                 "socket-buffer",
                 s_.socket_buffer_auto ? ARV_GV_STREAM_SOCKET_BUFFER_AUTO : ARV_GV_STREAM_SOCKET_BUFFER_FIXED, nullptr);
    if (s_.socket_buffer_size > 0) g_object_set(stream_, "socket-buffer-size", s_.socket_buffer_size, nullptr);
  }
  if (applied_.payload == 0) throw ConfigError("camera " + s_.address + ": PayloadSize is 0");
  // The pool: allocated once, the stream owns the buffers it holds (and frees them).
  for (int i = 0; i < s_.buffers; ++i) arv_stream_push_buffer(stream_, arv_buffer_new_allocate(applied_.payload));
}

AravisCamera::Region AravisCamera::snap(const Region& want) const {
  const Region& c = configured_;
  // A camera without OffsetX/OffsetY keeps the configured edge on that axis.
  auto axis = [](int lo, int size, int want_lo, int want_size, int inc_off, int inc_size, int min_size, int& out_lo,
                 int& out_size) {
    out_lo = lo, out_size = size;
    if (inc_off == 0) return;  // no offset feature: the configured window on this axis
    int a = std::clamp(want_lo, lo, lo + size);
    const int b = std::clamp(want_lo + want_size, lo, lo + size);
    a = lo + (a - lo) / inc_off * inc_off;                        // down to the offset's step
    int n = std::max(b - a, min_size);
    n = std::min(size, (n + inc_size - 1) / inc_size * inc_size);  // up to the size's step
    if (a + n > lo + size) a = lo + (size - n) / inc_off * inc_off;
    out_lo = a, out_size = n;
  };
  Region r;
  axis(c.offset_x, c.width, want.offset_x, want.width, inc_x_, inc_w_, min_w_, r.offset_x, r.width);
  axis(c.offset_y, c.height, want.offset_y, want.height, inc_y_, inc_h_, min_h_, r.offset_y, r.height);
  return r;
}

void AravisCamera::set_region(const Region& want) {
  const Region r = snap(want);
  if (r == region()) return;
  GErr e;
  auto set = [&](const char* f, int v) {
    e.clear();
    arv_camera_set_integer(camera_, f, v, e.out());
    if (e) {
      if (is_link_error(e.e)) throw ConnectError(where(f) + ": setting " + std::to_string(v) + " failed: " + e.msg());
      throw ConfigError(where(f) + ": setting " + std::to_string(v) + " failed: " + e.msg());
    }
  };
  if (started_) {
    arv_camera_stop_acquisition(camera_, e.out());
    if (e && is_link_error(e.e)) throw ConnectError(where("AcquisitionStop") + ": " + e.msg());
  }
  if (inc_x_) set("OffsetX", 0);
  if (inc_y_) set("OffsetY", 0);
  set("Width", r.width);
  set("Height", r.height);
  if (inc_x_) set("OffsetX", r.offset_x);
  if (inc_y_) set("OffsetY", r.offset_y);
  read_back();
  // Frames of the old region still queued go back to the pool.
  while (ArvBuffer* b = arv_stream_try_pop_buffer(stream_)) {
    arv_stream_push_buffer(stream_, b);
    ++region_drops_;
  }
  if (started_) {
    e.clear();
    arv_camera_start_acquisition(camera_, e.out());
    if (e) {
      if (is_link_error(e.e)) throw ConnectError(where("AcquisitionStart") + ": " + e.msg());
      throw ConfigError(where("AcquisitionStart") + ": " + e.msg());
    }
  }
}

void AravisCamera::start() {
  GErr e;
  arv_camera_start_acquisition(camera_, e.out());
  if (e) {
    if (is_link_error(e.e)) throw ConnectError(where("AcquisitionStart") + ": " + e.msg());
    throw ConfigError(where("AcquisitionStart") + ": " + e.msg());
  }
  started_ = true;
}

std::optional<Frame> AravisCamera::next(double timeout_s) {
  release();
  ArvBuffer* b = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(timeout_s * 1e6));
  if (!b) return std::nullopt;
  held_ = b;
  Frame f;
  f.frame_id = arv_buffer_get_frame_id(b);
  f.camera_ns = static_cast<int64_t>(arv_buffer_get_timestamp(b));
  f.system_ns = static_cast<int64_t>(arv_buffer_get_system_timestamp(b));
  ArvBufferStatus st = arv_buffer_get_status(b);
  if (st != ARV_BUFFER_STATUS_SUCCESS) {
    f.status = status_name(st);
    return f;
  }
  ArvBufferPayloadType pt = arv_buffer_get_payload_type(b);
  if (pt != ARV_BUFFER_PAYLOAD_TYPE_IMAGE && pt != ARV_BUFFER_PAYLOAD_TYPE_EXTENDED_CHUNK_DATA) {
    f.status = "payload type " + std::to_string(static_cast<int>(pt)) + " is not an image";
    return f;
  }
  std::size_t size = 0;
  const void* data = arv_buffer_get_image_data(b, &size);
  f.pixel_format = static_cast<uint32_t>(arv_buffer_get_image_pixel_format(b));
  f.width = static_cast<uint32_t>(arv_buffer_get_image_width(b));
  f.height = static_cast<uint32_t>(arv_buffer_get_image_height(b));
  gint xpad = 0, ypad = 0;
  arv_buffer_get_image_padding(b, &xpad, &ypad);
  const uint32_t bits = ARV_PIXEL_FORMAT_BIT_PER_PIXEL(f.pixel_format);
  f.step = f.width * bits / 8 + static_cast<uint32_t>(std::max(xpad, 0));
  const std::size_t need = static_cast<std::size_t>(f.step) * f.height;
  if (!data || bits % 8 != 0 || size < need) {
    f.status = "image of " + std::to_string(size) + " bytes, expected " + std::to_string(need);
    return f;
  }
  f.data = static_cast<const uint8_t*>(data);
  f.size = need;
  f.complete = true;
  return f;
}

void AravisCamera::release() {
  if (held_) arv_stream_push_buffer(stream_, held_);
  held_ = nullptr;
}

StreamStats AravisCamera::stats() const {
  StreamStats s;
  if (!stream_) return s;
  guint64 c = 0, f = 0, u = 0;
  arv_stream_get_statistics(stream_, &c, &f, &u);
  s.completed = c;
  s.failures = f;
  s.underruns = u;
  if (ARV_IS_GV_STREAM(stream_)) {
    guint64 r = 0, m = 0;
    arv_gv_stream_get_statistics(ARV_GV_STREAM(stream_), &r, &m);
    s.resent_packets = r;
    s.missing_packets = m;
    s.resend_requests = arv_stream_get_info_uint64_by_name(stream_, "n_resend_requests");
  }
  return s;
}

bool AravisCamera::control_lost() const { return lost_flag_ && lost_flag_->lost.load(); }

void AravisCamera::set_exposure_us(double us) {
  GErr e;
  if (exposure_feature_.empty()) throw ConfigError(where("ExposureTime") + ": the camera has no such feature");
  if (us < bounds_.exposure_us_min || us > bounds_.exposure_us_max)
    throw ConfigError(where("ExposureTime") + ": value " + num(us) + " us is outside the camera's bounds [" +
                      num(bounds_.exposure_us_min) + ", " + num(bounds_.exposure_us_max) + "] us");
  arv_camera_set_float(camera_, exposure_feature_.c_str(), us, e.out());
  if (e) {
    if (is_link_error(e.e)) throw ConnectError(where("ExposureTime") + ": " + e.msg());
    throw ConfigError(where("ExposureTime") + ": setting " + num(us) + " failed: " + e.msg());
  }
  applied_.exposure_s = arv_camera_get_float(camera_, exposure_feature_.c_str(), nullptr) * 1e-6;
}

void AravisCamera::set_gain(double g) {
  GErr e;
  const std::string f = applied_.gain_feature.empty() ? "Gain" : applied_.gain_feature;
  if (applied_.gain_feature.empty() || g < bounds_.gain_min || g > bounds_.gain_max)
    throw ConfigError(where(f) + ": value " + num(g) + " is outside the camera's bounds [" + num(bounds_.gain_min) +
                      ", " + num(bounds_.gain_max) + "]");
  if (f == "Gain")
    arv_camera_set_float(camera_, "Gain", g, e.out());
  else
    arv_camera_set_integer(camera_, "GainRaw", static_cast<int64_t>(std::llround(g)), e.out());
  if (e) {
    if (is_link_error(e.e)) throw ConnectError(where(f) + ": " + e.msg());
    throw ConfigError(where(f) + ": setting " + num(g) + " failed: " + e.msg());
  }
  applied_.gain = f == "Gain" ? arv_camera_get_float(camera_, "Gain", nullptr)
                              : static_cast<double>(arv_camera_get_integer(camera_, "GainRaw", nullptr));
}

void AravisCamera::software_trigger() {
  GErr e;
  arv_camera_software_trigger(camera_, e.out());
  if (e) throw ConnectError(where("TriggerSoftware") + ": " + e.msg());
}

void AravisCamera::set_frame_rate(double hz) {
  GErr e;
  if (rate_feature_.empty()) throw ConfigError(where("AcquisitionFrameRate") + ": the camera has no such feature");
  if (hz < bounds_.frame_rate_min || hz > bounds_.frame_rate_max)
    throw ConfigError(where("AcquisitionFrameRate") + ": value " + num(hz) + " Hz is outside the camera's bounds [" +
                      num(bounds_.frame_rate_min) + ", " + num(bounds_.frame_rate_max) + "] Hz");
  arv_camera_set_float(camera_, rate_feature_.c_str(), hz, e.out());
  if (e) {
    if (is_link_error(e.e)) throw ConnectError(where("AcquisitionFrameRate") + ": " + e.msg());
    throw ConfigError(where("AcquisitionFrameRate") + ": setting " + num(hz) + " failed: " + e.msg());
  }
  applied_.frame_rate = arv_camera_get_float(camera_, rate_feature_.c_str(), nullptr);
}

}  // namespace dockline::camera_driver
