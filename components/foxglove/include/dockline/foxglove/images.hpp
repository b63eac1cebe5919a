#pragma once
// Foxglove's well-known message schemas (foxglove::RawImage, foxglove::FrameTransform) as
// OMG IDL and their CDR encoding, so that Foxglove's Image and 3D panels show dockline's
// camera frames, sonar fans and poses. Plain types only (no DDS): the field lists are
// Foxglove's published schemas (github.com/foxglove/foxglove-sdk, schemas/omgidl/foxglove),
// checked against @foxglove/schemas' own IDL by the npm test (tests/npm/check_mcap.mjs).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace dockline::foxglove {

// Schema names as the panels look them up, and self-contained IDL for MCAP's `omgidl`
// schemas and the WebSocket protocol's `schemaEncoding: omgidl`.
inline constexpr const char* kRawImage = "foxglove::RawImage";
inline constexpr const char* kFrameTransform = "foxglove::FrameTransform";
const std::string& raw_image_idl();
const std::string& frame_transform_idl();

struct RawImage {
  int64_t stamp_ns = 0;
  std::string frame_id;
  uint32_t width = 0, height = 0;
  std::string encoding;  // mono8, mono16, rgb8, bgr8, bayer_rggb8, ... (sensor_msgs names)
  uint32_t step = 0;     // bytes per row
  std::span<const uint8_t> data;  // height * step bytes (not owned)
};

struct FrameTransform {
  int64_t stamp_ns = 0;
  std::string parent_frame_id, child_frame_id;
  double translation[3] = {0, 0, 0};
  double rotation[4] = {0, 0, 0, 1};  // x y z w
};

// XCDR1 little-endian with the 4-byte encapsulation header (what MCAP's `cdr` and the
// WebSocket protocol's `cdr` encoding carry). Throws std::invalid_argument when the image's
// data is shorter than height * step.
std::vector<uint8_t> encode(const RawImage& m);
std::vector<uint8_t> encode(const FrameTransform& m);

// Unit quaternion (x y z w) of ZYX Euler angles (roll about x, then pitch, then yaw).
void quaternion_from_rpy(double roll, double pitch, double yaw, double q[4]);

// A forward-looking sonar's polar image drawn as the fan a pilot sees: the apex at the
// bottom centre, forward up, starboard right, `height` pixels from the apex to the farthest
// range, mono8, nearest bin and beam, black outside the fan. `data` holds n_bins x n_beams
// values, beam fastest (dockline's SonarImage_ layout), little-endian; azimuths (rad,
// positive to starboard, any order, not necessarily even) and ranges (m, increasing) as
// in SonarImage_. Values wider than 8 bits are scaled so that the ping's largest is 255.
// The pixel-to-sample table is kept while the geometry stays the same.
enum class SampleType { U8, U16, U32, F32 };

class FanRenderer {
 public:
  explicit FanRenderer(uint32_t height = 512) : height_(height) {}
  // false (and `why`) when the sizes do not agree or the geometry is degenerate.
  bool render(std::span<const float> azimuths, std::span<const float> ranges, std::span<const uint8_t> data,
              SampleType type, std::string& why);
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  const std::vector<uint8_t>& pixels() const { return pixels_; }

 private:
  bool rebuild(std::span<const float> azimuths, std::span<const float> ranges, std::string& why);
  uint32_t height_, width_ = 0;
  std::vector<float> az_, rg_;         // geometry of the table
  std::vector<int32_t> lut_;           // per pixel: sample index (bin * n_beams + beam) or -1
  std::vector<uint8_t> pixels_;
};

}  // namespace dockline::foxglove
