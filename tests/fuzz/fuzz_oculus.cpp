// libFuzzer target: the Oculus protocol as a sonar (or a hostile peer) sends it. The first
// byte picks the chunk size the framer is fed in; every message it frames is decoded as
// the kind its header names. Bad input must be refused, never read out of bounds.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dockline/sonar_driver/oculus.hpp"

namespace oc = dockline::oculus;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] * 37u;
  std::span<const uint8_t> in(data + 1, size - 1);
  oc::Framer f;
  std::vector<uint8_t> msg;
  std::string why;
  for (std::size_t at = 0; at < in.size(); at += chunk) {
    f.feed(in.subspan(at, std::min(chunk, in.size() - at)));
    while (f.next(msg)) {
      (void)oc::decode_header(msg, &why);
      (void)oc::decode_ping(msg, &why);
      (void)oc::decode_fire(msg, &why);
      (void)oc::decode_status(msg, &why);
    }
  }
  // Unframed too: a decoder handed any bytes at all.
  (void)oc::decode_ping(in, &why);
  (void)oc::decode_status(in, &why);
  return 0;
}
