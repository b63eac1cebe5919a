#pragma once
// dockline messages as Foxglove's well-known schemas, for recordings (`record --foxglove`)
// and the live bridge: each camera topic (Image_) also as a foxglove::RawImage, each sonar
// topic (SonarImage_) as a foxglove::RawImage of the rendered fan, the vehicle's navigation
// (NavState_) and the tracker's dock estimate (DockEstimate_) as foxglove::FrameTransform
// in the world frame (NED, as dockline's). The derived topic is the source's under
// /foxglove: /vehicle/camera/image -> /foxglove/vehicle/camera/image.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dockline/foxglove/images.hpp"
#include "dockline/reflect.hpp"

namespace dockline::foxglove {

struct DerivedChannel {
  std::string topic;        // ROS name, /foxglove/...
  std::string schema_name;  // foxglove::RawImage, foxglove::FrameTransform
  const std::string* schema_idl = nullptr;
};

// The /foxglove topic made from a source topic.
std::string derived_topic(const std::string& source_topic);

class Converter {
 public:
  // nullptr when the type has no Foxglove counterpart.
  static std::unique_ptr<Converter> make(const std::string& source_topic, const reflect::TypeInfo& type);

  const DerivedChannel& channel() const { return channel_; }
  // One sample (the C struct of the source type) as the derived message. False with `why`
  // empty: this sample has no Foxglove form (an invalid dock estimate), not an error;
  // false with `why` set: the sample is malformed (sizes that disagree, NaN poses).
  bool convert(const void* sample, std::vector<uint8_t>& out, std::string& why);
  // The same from the sample's CDR bytes (with their encapsulation header).
  bool convert_cdr(std::span<const uint8_t> cdr, std::vector<uint8_t>& out, std::string& why);

 private:
  enum class Kind { Camera, Sonar, Nav, DockEstimate };
  Converter(Kind k, const reflect::TypeInfo& t, DerivedChannel c, std::string child)
      : kind_(k), type_(t), channel_(std::move(c)), child_frame_(std::move(child)) {}
  Kind kind_;
  const reflect::TypeInfo& type_;
  DerivedChannel channel_;
  std::string child_frame_;
  FanRenderer fan_;
};

}  // namespace dockline::foxglove
