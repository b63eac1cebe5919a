// Foxglove's schemas from dockline's messages (components/foxglove): the CDR of
// foxglove::RawImage and foxglove::FrameTransform read back through our own IDL parser and
// CDR decoder, the rendered sonar fan, and the dockline-to-Foxglove conversion.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "dockline/foxglove/convert.hpp"
#include "dockline/foxglove/images.hpp"
#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/introspection/omgidl.hpp"
#include "dockline/msgs.hpp"
#include "dockline/recorder/raw_cdr.hpp"
#include "dockline/reflect.hpp"
#include "test_support.hpp"

using namespace dockline;
namespace fx = dockline::foxglove;
namespace is = dockline::introspection;

namespace {
is::Value decode(const std::string& schema, const std::string& idl, const std::vector<uint8_t>& bytes) {
  is::TypeSet ts;
  const auto* t = is::parse_omgidl(ts, schema, idl);
  return is::decode(*t, bytes);
}
double num(const is::Value& v) {
  switch (v.kind) {
    case is::Value::Kind::Int: return static_cast<double>(v.i);
    case is::Value::Kind::UInt: return static_cast<double>(v.u);
    default: return v.f;
  }
}
const is::Value& at(const is::Value& v, const std::string& path) {
  const is::Value* cur = &v;
  std::size_t b = 0;
  while (b <= path.size()) {
    auto e = path.find('.', b);
    if (e == std::string::npos) e = path.size();
    cur = cur->field(path.substr(b, e - b));
    REQUIRE(cur);
    b = e + 1;
  }
  return *cur;
}
}  // namespace

TEST_CASE("a RawImage's CDR reads back with its own schema", "[foxglove]") {
  std::vector<uint8_t> px(3 * 8);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<uint8_t>(i * 7);
  fx::RawImage r;
  r.stamp_ns = 12'000'000'345;
  r.frame_id = "camera";
  r.width = 7;
  r.height = 3;
  r.encoding = "mono8";
  r.step = 8;  // one byte of padding per row
  r.data = px;
  auto bytes = fx::encode(r);
  // header, Time (8), "camera" (4 + 7), pad to 4, width, height, "mono8" (4 + 6), pad, step, data (4 + 24)
  CHECK(bytes[0] == 0x00);
  CHECK(bytes[1] == 0x01);
  auto v = decode(fx::kRawImage, fx::raw_image_idl(), bytes);
  CHECK(num(at(v, "timestamp.sec")) == 12);
  CHECK(num(at(v, "timestamp.nsec")) == 345);
  CHECK(at(v, "frame_id").s == "camera");
  CHECK(num(at(v, "width")) == 7);
  CHECK(num(at(v, "height")) == 3);
  CHECK(at(v, "encoding").s == "mono8");
  CHECK(num(at(v, "step")) == 8);
  const auto& d = at(v, "data");
  REQUIRE(d.items.size() == 24);
  CHECK(num(d.items[23]) == (23 * 7) % 256);

  r.height = 4;  // more rows than the data holds
  CHECK_THROWS_WITH(fx::encode(r), Catch::Contains("24 data bytes for 4 rows of 8"));
}

TEST_CASE("a FrameTransform carries the pose of ZYX Euler angles", "[foxglove]") {
  double q[4];
  fx::quaternion_from_rpy(0, 0, M_PI / 2, q);  // heading east: 90 deg about z (down)
  CHECK(q[0] == Approx(0).margin(1e-12));
  CHECK(q[1] == Approx(0).margin(1e-12));
  CHECK(q[2] == Approx(std::sqrt(0.5)));
  CHECK(q[3] == Approx(std::sqrt(0.5)));
  fx::quaternion_from_rpy(0.3, -0.2, 1.1, q);
  CHECK(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] == Approx(1.0));
  // Rotating body x (forward) by q gives the heading's direction pitched up by 0.2 rad.
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double fwd[3] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
  CHECK(fwd[0] == Approx(std::cos(-0.2) * std::cos(1.1)));
  CHECK(fwd[1] == Approx(std::cos(-0.2) * std::sin(1.1)));
  CHECK(fwd[2] == Approx(-std::sin(-0.2)));

  fx::FrameTransform f;
  f.stamp_ns = 1'500'000'000;
  f.parent_frame_id = "ned";
  f.child_frame_id = "vehicle";
  f.translation[0] = 1.5, f.translation[1] = -2.0, f.translation[2] = 3.25;
  std::memcpy(f.rotation, q, sizeof q);
  auto v = decode(fx::kFrameTransform, fx::frame_transform_idl(), fx::encode(f));
  CHECK(num(at(v, "timestamp.sec")) == 1);
  CHECK(num(at(v, "timestamp.nsec")) == 500'000'000);
  CHECK(at(v, "parent_frame_id").s == "ned");
  CHECK(at(v, "child_frame_id").s == "vehicle");
  CHECK(num(at(v, "translation.z")) == 3.25);
  CHECK(num(at(v, "rotation.w")) == w);
}

TEST_CASE("the sonar fan puts each beam where its azimuth points", "[foxglove]") {
  // 3 beams (-30, 0, +30 deg, given out of order), 10 bins of 1 m from 0.5 to 9.5 m.
  std::vector<float> az = {0.0f, static_cast<float>(-M_PI / 6), static_cast<float>(M_PI / 6)};
  std::vector<float> rg;
  for (int i = 0; i < 10; ++i) rg.push_back(0.5f + i);
  std::vector<uint8_t> data(10 * 3, 0);
  for (int b = 0; b < 10; ++b) {
    data[b * 3 + 0] = 200;  // the centre beam (index 0 here)
    data[b * 3 + 2] = 100;  // starboard
  }
  fx::FanRenderer fan(100);
  std::string why;
  REQUIRE(fan.render(az, rg, data, fx::SampleType::U8, why));
  REQUIRE(fan.height() == 100);
  // The fan spans +-(30 + 15) deg: width 2 * 100 * sin(45 deg) rounded up to even.
  CHECK(fan.width() == 142);
  const auto& p = fan.pixels();
  auto px = [&](double fwd_m, double stb_m) {
    const double s = 100 / 10.0;
    int u = static_cast<int>(fan.width() / 2.0 + stb_m * s), v = static_cast<int>(100 - fwd_m * s);
    return p[static_cast<std::size_t>(v) * fan.width() + u];
  };
  CHECK(px(5.0, 0.0) == 200);                                  // straight ahead: the centre beam
  CHECK(px(5.0 * std::cos(M_PI / 6), 5.0 * std::sin(M_PI / 6)) == 100);  // 30 deg to starboard
  CHECK(px(5.0 * std::cos(M_PI / 6), -5.0 * std::sin(M_PI / 6)) == 0);   // port beam is dark
  CHECK(px(1.0, 4.0) == 0);                                    // outside the fan
  CHECK(p[0] == 0);

  // uint16 samples are scaled to the ping's largest value.
  std::vector<uint8_t> d16(10 * 3 * 2, 0);
  d16[2 * 3 * 5] = 0x00, d16[2 * 3 * 5 + 1] = 0x10;  // bin 5, centre beam: 4096, the largest
  REQUIRE(fan.render(az, rg, d16, fx::SampleType::U16, why));
  CHECK(px(5.5, 0.0) == 255);

  // Sizes that disagree are refused with the numbers.
  CHECK_FALSE(fan.render(az, rg, std::vector<uint8_t>(29), fx::SampleType::U8, why));
  CHECK(why == "29 data bytes for 10 bins x 3 beams of 1 bytes");
  std::vector<float> bad = {0.5f, 0.4f};
  CHECK_FALSE(fan.render(az, bad, std::vector<uint8_t>(6), fx::SampleType::U8, why));
  CHECK_THAT(why, Catch::Contains("increasing"));
}

TEST_CASE("dockline's camera, sonar, navigation and dock estimate have Foxglove forms", "[foxglove]") {
  const auto* img_t = reflect::find_type("Image");
  const auto* nav_t = reflect::find_type("NavState");
  const auto* est_t = reflect::find_type("DockEstimate");
  REQUIRE(img_t);
  CHECK(fx::Converter::make("/vehicle/camera/info", *reflect::find_type("CameraInfo")) == nullptr);

  auto cam = fx::Converter::make("/vehicle/camera/image", *img_t);
  REQUIRE(cam);
  CHECK(cam->channel().topic == "/foxglove/vehicle/camera/image");
  CHECK(cam->channel().schema_name == "foxglove::RawImage");
  auto s = reflect::make_sample(*img_t);
  auto* im = static_cast<dockline_msgs_msg_dds__Image_*>(s.get());
  im->header.stamp_ns = 42;
  im->header.frame_id = dds_string_dup("camera_optical");
  im->encoding = dds_string_dup("bayer_rggb8");
  im->width = 4, im->height = 2, im->step = 4;
  im->data._buffer = static_cast<uint8_t*>(dds_alloc(8));
  im->data._length = im->data._maximum = 8;
  im->data._release = true;
  for (int i = 0; i < 8; ++i) im->data._buffer[i] = static_cast<uint8_t>(10 + i);
  std::vector<uint8_t> out;
  std::string why;
  // From the C struct and from its CDR bytes: the same message.
  REQUIRE(cam->convert(im, out, why));
  auto v = decode(fx::kRawImage, fx::raw_image_idl(), out);
  CHECK(at(v, "encoding").s == "bayer_rggb8");
  CHECK(at(v, "frame_id").s == "camera_optical");
  CHECK(num(at(v, "data").items[7]) == 17);
  std::vector<uint8_t> again;
  REQUIRE(cam->convert_cdr(recorder::serialize_sample(img_t->desc, im), again, why));
  CHECK(again == out);
  // Bytes that are not an Image_: refused with the reason.
  CHECK_FALSE(cam->convert_cdr(std::vector<uint8_t>{0, 1, 0, 0, 1, 2}, again, why));
  CHECK_FALSE(why.empty());

  auto nav = fx::Converter::make("/auv2/nav/state", *nav_t);
  REQUIRE(nav);
  auto ns = reflect::make_sample(*nav_t);
  auto* n = static_cast<dockline_msgs_msg_dds__NavState_*>(ns.get());
  n->north = 3, n->east = -4, n->down = 2.5, n->yaw = M_PI / 2;
  REQUIRE(nav->convert(n, out, why));
  v = decode(fx::kFrameTransform, fx::frame_transform_idl(), out);
  CHECK(at(v, "parent_frame_id").s == "ned");  // frame_id empty: dockline's world frame
  CHECK(at(v, "child_frame_id").s == "auv2");
  CHECK(num(at(v, "translation.y")) == -4);
  CHECK(num(at(v, "rotation.z")) == Approx(std::sqrt(0.5)));
  n->north = std::nan("");
  CHECK_FALSE(nav->convert(n, out, why));
  CHECK(why == "navigation state not finite");

  auto est = fx::Converter::make("/auv2/dock/estimate", *est_t);
  auto es = reflect::make_sample(*est_t);
  auto* e = static_cast<dockline_msgs_msg_dds__DockEstimate_*>(es.get());
  CHECK_FALSE(est->convert(e, out, why));  // not valid: nothing to show, and no error
  CHECK(why.empty());
  e->valid = true;
  e->position[0] = 1, e->position[1] = 2, e->position[2] = 3;
  REQUIRE(est->convert(e, out, why));
  v = decode(fx::kFrameTransform, fx::frame_transform_idl(), out);
  CHECK(at(v, "child_frame_id").s == "auv2/dock_estimate");
  CHECK(num(at(v, "translation.z")) == 3);
}
