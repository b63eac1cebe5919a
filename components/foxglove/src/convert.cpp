#include "dockline/foxglove/convert.hpp"

#include <cmath>
#include <cstring>

#include "dockline/msgs.hpp"

namespace dockline::foxglove {

namespace m {
using Image = dockline_msgs_msg_dds__Image_;
using SonarImage = dockline_msgs_msg_dds__SonarImage_;
using NavState = dockline_msgs_msg_dds__NavState_;
using DockEstimate = dockline_msgs_msg_dds__DockEstimate_;
}  // namespace m

namespace {
std::string str(const char* s) { return s ? s : ""; }

// The vehicle's (or the dock's) namespace: the first segment of the source topic.
std::string ns_of(const std::string& topic) {
  auto b = topic.find_first_not_of('/');
  if (b == std::string::npos) return "";
  auto e = topic.find('/', b);
  return e == std::string::npos ? "" : topic.substr(b, e - b);
}
}  // namespace

std::string derived_topic(const std::string& source_topic) {
  return "/foxglove" + (source_topic.starts_with('/') ? source_topic : "/" + source_topic);
}

std::unique_ptr<Converter> Converter::make(const std::string& topic, const reflect::TypeInfo& t) {
  const std::string name = t.dds_name, ns = ns_of(topic), base = ns.empty() ? "" : ns + "/";
  DerivedChannel image{derived_topic(topic), kRawImage, &raw_image_idl()};
  DerivedChannel tf{derived_topic(topic), kFrameTransform, &frame_transform_idl()};
  if (name == "dockline_msgs::msg::dds_::Image_") return std::unique_ptr<Converter>(new Converter(Kind::Camera, t, image, ""));
  if (name == "dockline_msgs::msg::dds_::SonarImage_") return std::unique_ptr<Converter>(new Converter(Kind::Sonar, t, image, ""));
  if (name == "dockline_msgs::msg::dds_::NavState_")
    return std::unique_ptr<Converter>(new Converter(Kind::Nav, t, tf, ns.empty() ? "vehicle" : ns));
  if (name == "dockline_msgs::msg::dds_::DockEstimate_")
    return std::unique_ptr<Converter>(new Converter(Kind::DockEstimate, t, tf, base + "dock_estimate"));
  return nullptr;
}

bool Converter::convert_cdr(std::span<const uint8_t> cdr, std::vector<uint8_t>& out, std::string& why) {
  why.clear();
  std::shared_ptr<void> s;
  try {
    s = reflect::deserialize(type_, cdr);
  } catch (const std::exception& e) {
    why = e.what();
    return false;
  }
  return convert(s.get(), out, why);
}

bool Converter::convert(const void* sample, std::vector<uint8_t>& out, std::string& why) {
  why.clear();
  try {
    switch (kind_) {
      case Kind::Camera: {
        const auto& im = *static_cast<const m::Image*>(sample);
        RawImage r;
        r.stamp_ns = im.header.stamp_ns;
        r.frame_id = str(im.header.frame_id);
        r.width = im.width;
        r.height = im.height;
        r.encoding = str(im.encoding);
        r.step = im.step;
        r.data = {im.data._buffer, im.data._length};
        out = encode(r);
        return true;
      }
      case Kind::Sonar: {
        const auto& p = *static_cast<const m::SonarImage*>(sample);
        SampleType st;
        switch (p.dtype) {
          case dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8: st = SampleType::U8; break;
          case dockline_msgs_msg_dds__SonarImage__DTYPE_UINT16: st = SampleType::U16; break;
          case dockline_msgs_msg_dds__SonarImage__DTYPE_UINT32: st = SampleType::U32; break;
          case dockline_msgs_msg_dds__SonarImage__DTYPE_FLOAT32: st = SampleType::F32; break;
          default: why = "sonar dtype " + std::to_string(p.dtype) + " unknown"; return false;
        }
        if (p.beam_azimuths._length != p.n_beams || p.ranges._length != p.n_bins) {
          why = "sonar image with " + std::to_string(p.beam_azimuths._length) + " azimuths for " +
                std::to_string(p.n_beams) + " beams, " + std::to_string(p.ranges._length) + " ranges for " +
                std::to_string(p.n_bins) + " bins";
          return false;
        }
        if (!fan_.render({p.beam_azimuths._buffer, p.beam_azimuths._length}, {p.ranges._buffer, p.ranges._length},
                         {p.data._buffer, p.data._length}, st, why))
          return false;
        RawImage r;
        r.stamp_ns = p.header.stamp_ns;
        r.frame_id = str(p.header.frame_id);
        r.width = fan_.width();
        r.height = fan_.height();
        r.encoding = "mono8";
        r.step = fan_.width();
        r.data = fan_.pixels();
        out = encode(r);
        return true;
      }
      case Kind::Nav: {
        const auto& n = *static_cast<const m::NavState*>(sample);
        FrameTransform f;
        f.stamp_ns = n.header.stamp_ns;
        f.parent_frame_id = str(n.header.frame_id).empty() ? "ned" : str(n.header.frame_id);
        f.child_frame_id = child_frame_;
        f.translation[0] = n.north, f.translation[1] = n.east, f.translation[2] = n.down;
        if (!std::isfinite(n.north) || !std::isfinite(n.east) || !std::isfinite(n.down) || !std::isfinite(n.roll) ||
            !std::isfinite(n.pitch) || !std::isfinite(n.yaw)) {
          why = "navigation state not finite";
          return false;
        }
        quaternion_from_rpy(n.roll, n.pitch, n.yaw, f.rotation);
        out = encode(f);
        return true;
      }
      case Kind::DockEstimate: {
        const auto& d = *static_cast<const m::DockEstimate*>(sample);
        if (!d.valid) return false;  // no estimate to show: not an error
        FrameTransform f;
        f.stamp_ns = d.header.stamp_ns;
        f.parent_frame_id = str(d.header.frame_id).empty() ? "ned" : str(d.header.frame_id);
        f.child_frame_id = child_frame_;
        std::memcpy(f.translation, d.position, sizeof f.translation);
        out = encode(f);
        return true;
      }
    }
  } catch (const std::exception& e) {
    why = e.what();
  }
  return false;
}

}  // namespace dockline::foxglove
