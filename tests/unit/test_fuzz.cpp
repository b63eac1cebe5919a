// Hostile input for the parsers a user or a peer feeds dockline (issue 16): launch files,
// scenario files, MCAP recordings and the Oculus sonar protocol, each mutated from a real
// file thousands of times with a fixed seed (byte flips, cuts, repeats, inserted bytes and
// YAML tokens). Every input either loads or is refused with dockline::Error and a message;
// no other exception, no crash, and every mutation family reaches both outcomes. Run it
// under valgrind to see invalid reads too (README "Fuzzing").
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "dockline/base/error.hpp"
#include "dockline/base/params.hpp"
#include "dockline/bringup/launch.hpp"
#include "dockline/recorder/mcap.hpp"
#include "dockline/sim/scenario.hpp"
#include "dockline/sonar_driver/oculus.hpp"
#include "test_support.hpp"

using namespace dockline;
using dockline::testing::TempDir;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// One mutation of `s`: what a cut cable, a bad editor or a hostile peer would make of it.
std::string mutate(const std::string& s, std::mt19937_64& rng, bool text) {
  static const char* tokens[] = {": [",  "{",     "}",       "\t",  "- ",     "&a ", "*a",     "!!binary ", "1e999",
                                 "nan",  "-inf",  "\"",      "'",   "\n  - ", "~",   "? ",     "%YAML 1.1\n",
                                 "<<: ", "$(var ", "$(find ", ")",   "\xff\xfe", "\0", "999999999999999999999"};
  std::string m = s;
  std::uniform_int_distribution<int> kind(0, text ? 5 : 4);
  const int edits = std::uniform_int_distribution<int>(1, 4)(rng);
  for (int e = 0; e < edits && !m.empty(); ++e) {
    std::uniform_int_distribution<std::size_t> at(0, m.size() - 1);
    switch (kind(rng)) {
      case 0:  // flip bits of one byte
        m[at(rng)] ^= static_cast<char>(1 << std::uniform_int_distribution<int>(0, 7)(rng));
        break;
      case 1:  // cut the tail
        m.resize(at(rng));
        break;
      case 2: {  // repeat a span
        const std::size_t a = at(rng), n = std::min<std::size_t>(m.size() - a, 1 + rng() % 64);
        m.insert(a, m.substr(a, n));
        break;
      }
      case 3: {  // insert random bytes
        std::string junk(1 + rng() % 16, '\0');
        for (auto& c : junk) c = static_cast<char>(rng());
        m.insert(at(rng), junk);
        break;
      }
      case 4:  // set a byte to an extreme
        m[at(rng)] = (rng() & 1) ? '\xff' : '\0';
        break;
      default: {  // a YAML token
        const char* t = tokens[rng() % (sizeof tokens / sizeof tokens[0])];
        m.insert(at(rng), std::string(t, std::max<std::size_t>(1, std::char_traits<char>::length(t))));
        break;
      }
    }
  }
  return m;
}

struct Outcomes {
  int loaded = 0, refused = 0;
};

// Runs `load` on `runs` mutations of `original`; fails on anything but success or
// dockline::Error with a message.
template <class Load>
Outcomes fuzz(const std::string& what, const std::string& original, int runs, uint64_t seed, bool text, Load load) {
  std::mt19937_64 rng(seed);
  Outcomes o;
  try {
    load(original);  // the file itself is good: refusals below are the mutations'
  } catch (const std::exception& e) {
    FAIL(what << ": the unmutated input is refused: " << e.what());
  }
  for (int i = 0; i < runs; ++i) {
    const std::string m = mutate(original, rng, text);
    try {
      load(m);
      ++o.loaded;
    } catch (const Error& e) {
      ++o.refused;
      if (std::string(e.what()).empty()) FAIL(what << " mutation " << i << ": refused without a message");
    } catch (const std::exception& e) {
      // Kept for the reproduction: the input that escaped.
      const std::string keep = std::filesystem::temp_directory_path().string() + "/dockline-fuzz-failure.bin";
      spit(keep, m);
      FAIL(what << " mutation " << i << " (seed " << seed << "): escaped as a non-dockline exception: " << e.what()
                << " (input kept in " << keep << ")");
    } catch (...) {
      FAIL(what << " mutation " << i << " (seed " << seed << "): escaped as a non-exception");
    }
  }
  INFO(what << ": " << o.loaded << " loaded, " << o.refused << " refused of " << runs);
  CHECK(o.refused > 0);
  return o;
}

}  // namespace

TEST_CASE("mutated launch files load or are refused with dockline's error, never anything else", "[fuzz][launch]") {
  TempDir d;
  const std::string src = testing::source_dir();
  const std::vector<std::pair<std::string, std::map<std::string, std::string>>> files = {
      {"/bringup/camera_only.launch.yaml", {{"camera", "127.0.0.1"}}},
      {"/bringup/sonar_only.launch.yaml", {{"sonar", "127.0.0.1"}}},
      {"/bringup/dock.launch.yaml", {}}};
  for (const auto& [f, args] : files) {
    const std::string original = slurp(src + f);
    const std::string path = d.path() + "/fuzz.launch.yaml";
    auto o = fuzz(f, original, 400, 20261220, true, [&](const std::string& m) {
      spit(path, m);
      bringup::load_launch(path, {args, false});
    });
    CHECK(o.loaded > 0);  // the mutations are not all fatal: the loader's accepting paths ran too
  }
}

TEST_CASE("mutated scenario files load or are refused with dockline's error", "[fuzz][scenario]") {
  TempDir d;
  const std::string src = testing::source_dir();
  for (const char* f : {"/config/scenarios/default.yaml", "/config/scenarios/sea.yaml"}) {
    const std::string original = slurp(src + f);
    const std::string path = d.path() + "/fuzz.yaml";
    auto o = fuzz(f, original, 400, 42, true, [&](const std::string& m) {
      spit(path, m);
      (void)sim::load_scenario(path);
    });
    CHECK(o.loaded > 0);
  }
}

TEST_CASE("mutated parameter files load or are refused with dockline's error", "[fuzz][params]") {
  TempDir d;
  const std::string src = testing::source_dir();
  for (const char* f : {"/config/camera_driver.yaml", "/config/guidance.yaml", "/config/vehicle.yaml"}) {
    const std::string original = slurp(src + f);
    const std::string path = d.path() + "/fuzz.yaml";
    auto o = fuzz(f, original, 400, 99, true, [&](const std::string& m) {
      spit(path, m);
      (void)load_param_file(path, "/vehicle/camera_driver");
      (void)load_param_file(path, "/vehicle/guidance");
    });
    CHECK(o.loaded > 0);
  }
}

TEST_CASE("mutated MCAP files open and read, or are refused with FormatError", "[fuzz][mcap]") {
  TempDir d;
  for (auto compression : {recorder::mcap::Compression::None, recorder::mcap::Compression::Zstd}) {
    const std::string good = d.path() + "/good.mcap";
    {
      recorder::mcap::WriterOptions o;
      o.compression = compression;
      o.chunk_size = 600;  // several chunks
      recorder::mcap::Writer w(good, o);
      const uint16_t s = w.add_schema("pkg::A_", "omgidl", "module pkg { struct A_ { long x; }; };");
      const uint16_t a = w.add_channel(s, "/a", "cdr", {{"k", "v"}});
      const uint16_t b = w.add_channel(0, "/b", "json");
      for (uint32_t i = 0; i < 60; ++i) {
        std::vector<uint8_t> data(8 + i % 13, static_cast<uint8_t>(i));
        w.write(i % 3 ? a : b, i, 1000 + i * 10, 1000 + i * 10, data);
      }
      w.close();
    }
    const std::string original = slurp(good);
    const std::string path = d.path() + "/fuzz.mcap";
    uint64_t read = 0;
    auto o = fuzz("mcap", original, 800, 7 + static_cast<int>(compression), false, [&](const std::string& m) {
      spit(path, m);
      recorder::mcap::Reader r(path);
      r.for_each([&](const recorder::mcap::MessageView& v) {
        read += v.data.size();
        return true;
      });
    });
    CHECK(o.loaded > 0);
    CHECK(read > 0);
  }
}

TEST_CASE("mutated Oculus streams are framed and decoded or dropped, never read out of bounds", "[fuzz][oculus]") {
  const std::string capture = slurp(testing::source_dir() + "/tests/data/oculus/" + "three_pings_8bit.raw");
  std::mt19937_64 rng(1234);
  int decoded = 0, refused = 0;
  for (int i = 0; i < 600; ++i) {
    const std::string m = mutate(capture, rng, false);
    oculus::Framer f;
    f.feed({reinterpret_cast<const uint8_t*>(m.data()), m.size()});
    std::vector<uint8_t> msg;
    while (f.next(msg)) {
      std::string why;
      if (oculus::decode_ping(msg, &why)) ++decoded;
      else {
        ++refused;
        REQUIRE_FALSE(why.empty());
      }
    }
  }
  INFO(decoded << " pings decoded, " << refused << " refused");
  CHECK(decoded > 0);
  CHECK(refused > 0);
}

TEST_CASE("every input in the fuzz corpora (the libFuzzer findings among them) loads or is refused cleanly",
          "[fuzz][regression]") {
  // tests/fuzz/corpus: tools/fuzz.sh's seeds, and each input it ever found a fault with
  // (regression-*): a std::length_error in the MCAP reader, a stack-use-after-scope in
  // the parameter-file loader, a std::ios_base::failure from a launch file naming a
  // directory as its parameter file.
  namespace fs = std::filesystem;
  const fs::path root = fs::path(testing::source_dir()) / "tests/fuzz/corpus";
  int files = 0;
  for (const auto& e : fs::directory_iterator(root / "mcap")) {
    ++files;
    INFO(e.path());
    try {
      recorder::mcap::Reader r(e.path().string());
      r.for_each([](const recorder::mcap::MessageView&) { return true; });
    } catch (const Error&) {
    }
  }
  for (const auto& e : fs::directory_iterator(root / "launch")) {
    ++files;
    INFO(e.path());
    bringup::LoadOptions o;
    o.check_components = false;
    try {
      (void)bringup::load_launch(e.path().string(), o);
    } catch (const Error&) {
    }
  }
  for (const auto& e : fs::directory_iterator(root / "yaml")) {
    ++files;
    INFO(e.path());
    try {
      (void)sim::load_scenario(e.path().string());
    } catch (const Error&) {
    }
    try {
      (void)load_param_file(e.path().string(), "/vehicle/camera_driver");
    } catch (const Error&) {
    }
  }
  for (const auto& e : fs::directory_iterator(root / "oculus")) {
    ++files;
    const std::string bytes = slurp(e.path().string());
    oculus::Framer f;
    f.feed({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()});
    std::vector<uint8_t> msg;
    int pings = 0;
    while (f.next(msg))
      if (oculus::decode_ping(msg)) ++pings;
    CHECK(pings > 0);  // the seeds are whole pings
  }
  CHECK(files >= 8);
}
