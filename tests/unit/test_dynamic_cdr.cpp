// The dynamic CDR decoder on hand-built bytes: every expectation below is computed by hand
// from the XCDR rules (XTypes 1.3 §7.4), offsets counted from after the 4-byte header.
// And the TypeObject reader on the TypeObjects idlc generated for tests/foreign (read
// from the topic descriptors, no DDS traffic).
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_xqos.h>  // ddsi_typelib.h needs its QoS types first
#include <dds/ddsi/ddsi_typelib.h>

#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/introspection/dynamic_type.hpp"
#include "dockline/introspection/omgidl.hpp"
#include "dockline/introspection/ros2msg.hpp"
#include "dockline/introspection/type_object.hpp"
#include "foreign_types.h"

using namespace dockline::introspection;

namespace {

constexpr std::uint16_t kCdrBe = 0x0000, kCdrLe = 0x0001, kCdr2Le = 0x0007, kDCdr2Le = 0x0009, kPlCdr2Le = 0x000b;

// Little-endian bytes after an encapsulation header; padding is spelled out by the tests.
struct Bytes {
  std::vector<std::uint8_t> b;
  explicit Bytes(std::uint16_t enc) : b{static_cast<std::uint8_t>(enc >> 8), static_cast<std::uint8_t>(enc), 0, 0} {}
  std::size_t offset() const { return b.size() - 4; }
  Bytes& pad(std::size_t n) {
    b.insert(b.end(), n, 0);
    return *this;
  }
  template <typename T>
  Bytes& put(T v) {
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof v);
    b.insert(b.end(), raw, raw + sizeof v);
    return *this;
  }
  Bytes& str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
    return *this;
  }
};

DynMember member(std::string name, const DynType* t, std::uint32_t id = 0) {
  DynMember m;
  m.name = std::move(name);
  m.type = t;
  m.id = id;
  return m;
}

// struct Mixed { octet a; double b; short c; long d; };
const DynType* mixed(TypeSet& ts, Extensibility ext = Extensibility::Final) {
  DynType* t = ts.add(TypeKind::Struct, "test::Mixed");
  t->extensibility = ext;
  t->members = {member("a", ts.primitive(TypeKind::Byte)), member("b", ts.primitive(TypeKind::Float64)),
                member("c", ts.primitive(TypeKind::Int16)), member("d", ts.primitive(TypeKind::Int32))};
  return t;
}

const DynType* point(TypeSet& ts) {
  DynType* t = ts.add(TypeKind::Struct, "test::Point");
  t->members = {member("x", ts.primitive(TypeKind::Float64)), member("y", ts.primitive(TypeKind::Float64))};
  return t;
}

const DynType* color(TypeSet& ts) {
  DynType* t = ts.add(TypeKind::Enum, "test::Color");
  t->literals = {{"RED", 0}, {"GREEN", 1}, {"BLUE", 2}};
  return t;
}

const Value& at(const Value& v, const std::string& name) {
  const Value* f = v.field(name);
  REQUIRE(f != nullptr);
  return *f;
}

}  // namespace

TEST_CASE("XCDR1 aligns each primitive to its own size, doubles to 8", "[dynamic_cdr]") {
  TypeSet ts;
  // a at 0, pad 1..7, b at 8, c at 16, pad 18..19, d at 20: 24 bytes.
  Bytes d(kCdrLe);
  d.put<std::uint8_t>(7).pad(7).put(2.5).put<std::int16_t>(-3).pad(2).put<std::int32_t>(100000);
  REQUIRE(d.offset() == 24);
  Value v = decode(*mixed(ts), d.b);
  CHECK(at(v, "a").u == 7);
  CHECK(at(v, "b").f == 2.5);
  CHECK(at(v, "c").i == -3);
  CHECK(at(v, "d").i == 100000);
}

TEST_CASE("XCDR2 aligns 8-byte values to 4 only", "[dynamic_cdr]") {
  TypeSet ts;
  // a at 0, pad 1..3, b at 4, c at 12, pad 14..15, d at 16: 20 bytes.
  Bytes d(kCdr2Le);
  d.put<std::uint8_t>(7).pad(3).put(2.5).put<std::int16_t>(-3).pad(2).put<std::int32_t>(100000);
  REQUIRE(d.offset() == 20);
  Value v = decode(*mixed(ts), d.b);
  CHECK(at(v, "b").f == 2.5);
  CHECK(at(v, "d").i == 100000);
}

TEST_CASE("big-endian data decodes to the same values", "[dynamic_cdr]") {
  TypeSet ts;
  std::vector<std::uint8_t> d = {0x00, 0x00, 0x00, 0x00,                          // CDR_BE
                                 0x07, 0, 0, 0, 0, 0, 0, 0,                       // a, pad
                                 0x40, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 2.5
                                 0xff, 0xfd, 0, 0,                                // -3, pad
                                 0x00, 0x01, 0x86, 0xa0};                         // 100000
  (void)kCdrBe;
  Value v = decode(*mixed(ts), d);
  CHECK(at(v, "b").f == 2.5);
  CHECK(at(v, "c").i == -3);
  CHECK(at(v, "d").i == 100000);
}

TEST_CASE("strings carry their length with the NUL, sequences their element count", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* t = ts.add(TypeKind::Struct, "test::Text");
  t->members = {member("s", ts.string()), member("q", ts.sequence(ts.primitive(TypeKind::Int32))),
                member("empty", ts.string())};
  // s: length 6 at 0, "hello\0" at 4..9, pad 10..11; q: count 3 at 12, 16, 20, 24; empty: 0 at 28.
  Bytes d(kCdrLe);
  d.str("hello").pad(2).put<std::uint32_t>(3).put<std::int32_t>(-1).put<std::int32_t>(0).put<std::int32_t>(7);
  d.put<std::uint32_t>(1).put<std::uint8_t>(0);
  Value v = decode(*t, d.b);
  CHECK(at(v, "s").s == "hello");
  REQUIRE(at(v, "q").items.size() == 3);
  CHECK(at(v, "q").items[0].i == -1);
  CHECK(at(v, "q").items[2].i == 7);
  CHECK(at(v, "q").is_sequence);
  CHECK(at(v, "empty").s.empty());
}

TEST_CASE("nested structs, fixed arrays and enums", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* t = ts.add(TypeKind::Struct, "test::Outer");
  t->members = {member("tag", ts.primitive(TypeKind::Char8)), member("p", point(ts)),
                member("grid", ts.array(ts.primitive(TypeKind::Int16), {2, 2})), member("c", color(ts)),
                member("c2", color(ts))};
  // tag at 0, pad to 8, p.x at 8, p.y at 16, grid at 24..31, c at 32, c2 at 36.
  Bytes d(kCdrLe);
  d.put<char>('Z').pad(7).put(1.25).put(-0.5);
  for (std::int16_t g : {1, 2, 3, 4}) d.put(g);
  d.put<std::int32_t>(2).put<std::int32_t>(7);
  Value v = decode(*t, d.b);
  CHECK(at(v, "tag").s == "Z");
  CHECK(at(at(v, "p"), "x").f == 1.25);
  CHECK(at(at(v, "p"), "y").f == -0.5);
  const Value& g = at(v, "grid");
  REQUIRE(g.items.size() == 2);
  CHECK(g.items[1].items[0].i == 3);
  CHECK_FALSE(g.is_sequence);
  CHECK(at(v, "c").s == "BLUE");
  CHECK(at(v, "c2").s == "7");  // a value the enum does not name stays visible
}

TEST_CASE("an enum with bit_bound 8 is held in one byte", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* e = ts.add(TypeKind::Enum, "test::Small");
  e->bit_bound = 8;
  e->literals = {{"A", 0}, {"B", 1}};
  DynType* t = ts.add(TypeKind::Struct, "test::S");
  t->members = {member("e", e), member("n", ts.primitive(TypeKind::UInt8))};
  Bytes d(kCdr2Le);
  d.put<std::uint8_t>(1).put<std::uint8_t>(9);
  Value v = decode(*t, d.b);
  CHECK(at(v, "e").s == "B");
  CHECK(at(v, "n").u == 9);
}

TEST_CASE("XCDR2 appendable structs start with a DHEADER and unknown appended bytes are skipped", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* inner = ts.add(TypeKind::Struct, "test::Inner");
  inner->extensibility = Extensibility::Appendable;
  inner->members = {member("a", ts.primitive(TypeKind::Int32)), member("b", ts.string())};
  DynType* outer = ts.add(TypeKind::Struct, "test::Outer");
  outer->members = {member("inner", inner), member("after", ts.primitive(TypeKind::Int32))};
  // DHEADER 15 at 0; a at 4; b: length 3 at 8, "hi\0" at 12..14; then 4 bytes a newer writer
  // appended (15..18); pad 19; after at 20.
  Bytes d(kDCdr2Le);
  d.put<std::uint32_t>(15).put<std::int32_t>(-8).str("hi").put<std::uint32_t>(0xdeadbeef).pad(1);
  REQUIRE(d.offset() == 20);
  d.put<std::int32_t>(77);
  Value v = decode(*outer, d.b);
  CHECK(at(at(v, "inner"), "a").i == -8);
  CHECK(at(at(v, "inner"), "b").s == "hi");
  CHECK(at(v, "after").i == 77);
}

TEST_CASE("XCDR2 sequences of strings have a DHEADER, sequences of primitives none", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* t = ts.add(TypeKind::Struct, "test::Tags");
  t->members = {member("tags", ts.sequence(ts.string())), member("n", ts.sequence(ts.primitive(TypeKind::UInt16)))};
  // tags: DHEADER at 0, count 2 at 4, "x": len 2 at 8, bytes 12..13, pad 14..15, "yz": len 3 at 16,
  // bytes 20..22 → DHEADER = 23 - 4 = 19; n: pad 23, count 1 at 24, value at 28.
  Bytes d(kCdr2Le);
  d.put<std::uint32_t>(19).put<std::uint32_t>(2).str("x").pad(2).str("yz").pad(1);
  d.put<std::uint32_t>(1).put<std::uint16_t>(513);
  Value v = decode(*t, d.b);
  REQUIRE(at(v, "tags").items.size() == 2);
  CHECK(at(v, "tags").items[1].s == "yz");
  CHECK(at(v, "n").items.at(0).u == 513);
}

TEST_CASE("XCDR2 mutable structs: members by EMHEADER id, in any order, unknown ones skipped", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* t = ts.add(TypeKind::Struct, "test::Config");
  t->extensibility = Extensibility::Mutable;
  t->members = {member("gain", ts.primitive(TypeKind::Int32), 7), member("mode", ts.string(), 3),
                member("missing", ts.primitive(TypeKind::Float64), 5)};
  // DHEADER at 0; mode: EMHEADER LC 4 id 3 at 4, NEXTINT 8 at 8, string len 4 "abc\0" at 12..19;
  // unknown id 99 LC 2 (4 bytes) at 20, value at 24; gain LC 2 id 7 at 28, value at 32. End 36.
  Bytes d(kPlCdr2Le);
  d.put<std::uint32_t>(32);
  d.put<std::uint32_t>((4u << 28) | 3).put<std::uint32_t>(8).str("abc");
  d.put<std::uint32_t>((2u << 28) | 99).put<std::int32_t>(1234);
  d.put<std::uint32_t>((2u << 28) | 7).put<std::int32_t>(-12);
  Value v = decode(*t, d.b);
  CHECK(at(v, "gain").i == -12);
  CHECK(at(v, "mode").s == "abc");
  CHECK(at(v, "missing").kind == Value::Kind::Null);
  CHECK(v.fields[0].first == "gain");  // printed in declaration order
}

TEST_CASE("XCDR2 optional members carry a presence flag", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* t = ts.add(TypeKind::Struct, "test::Opt");
  t->extensibility = Extensibility::Appendable;
  DynMember a = member("a", ts.primitive(TypeKind::Int32));
  a.optional = true;
  DynMember b = member("b", ts.primitive(TypeKind::Int32));
  b.optional = true;
  t->members = {a, b};
  // DHEADER 8 at 0; a absent: flag 0 at 4; b present: flag 1 at 5, pad 6..7, value at 8..11.
  Bytes d(kDCdr2Le);
  d.put<std::uint32_t>(8).put<std::uint8_t>(0).put<std::uint8_t>(1).pad(2).put<std::int32_t>(42);
  Value v = decode(*t, d.b);
  CHECK(at(v, "a").kind == Value::Kind::Null);
  CHECK(at(v, "b").i == 42);
}

TEST_CASE("unions decode the discriminator and the selected case, or the default", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* u = ts.add(TypeKind::Union, "test::Choice");
  u->discriminator = ts.primitive(TypeKind::Int32);
  DynMember n = member("number", ts.primitive(TypeKind::Int32), 1);
  n.labels = {1};
  DynMember s = member("text", ts.string(), 2);
  s.labels = {2, 3};
  DynMember o = member("other", ts.primitive(TypeKind::Float64), 3);
  o.is_default = true;
  u->members = {n, s, o};
  Bytes d1(kCdrLe);
  d1.put<std::int32_t>(3).str("yes");
  Value v1 = decode(*u, d1.b);
  CHECK(at(v1, "_d").i == 3);
  CHECK(at(v1, "text").s == "yes");
  Bytes d2(kCdrLe);
  d2.put<std::int32_t>(9).pad(4).put(0.25);  // XCDR1: the double aligns to 8
  Value v2 = decode(*u, d2.b);
  CHECK(at(v2, "other").f == 0.25);
  CHECK(v2.field("number") == nullptr);
}

TEST_CASE("truncated data is an error naming the member and the offset, not a crash", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* t = ts.add(TypeKind::Struct, "test::T");
  t->members = {member("p", point(ts)), member("q", ts.sequence(ts.primitive(TypeKind::Int32)))};
  Bytes d(kCdrLe);
  d.put(1.0).put<std::uint32_t>(0);  // p.y is 4 bytes short
  try {
    decode(*t, d.b);
    FAIL("no error");
  } catch (const DecodeError& e) {
    std::string m = e.what();
    CHECK(m.find("test::T.p.y") != std::string::npos);
    CHECK(m.find("byte 12") != std::string::npos);
  }
  Bytes huge(kCdrLe);
  huge.put(1.0).put(2.0).put<std::uint32_t>(0x40000000);  // a billion elements in 0 bytes
  CHECK_THROWS_AS(decode(*t, huge.b), DecodeError);
  std::vector<std::uint8_t> bad = {0x12, 0x34, 0, 0, 1, 2, 3, 4};
  CHECK_THROWS_WITH(decode(*t, bad), Catch::Contains("unknown encapsulation 0x1234"));
}

TEST_CASE("YAML and JSON print like dockline's reflection", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* t = ts.add(TypeKind::Struct, "test::Show");
  t->members = {member("id", ts.primitive(TypeKind::Int32)),       member("label", ts.string()),
                member("where", point(ts)),                          member("counts", ts.sequence(ts.primitive(TypeKind::Int32))),
                member("path", ts.sequence(point(ts))),              member("level", ts.primitive(TypeKind::Float32)),
                member("c", color(ts))};
  Bytes d(kCdrLe);
  d.put<std::int32_t>(5).str("it's").pad(3);               // label ends at 13 → pad to 16
  d.put(1.5).put(-2.0);                                     // where at 16
  d.put<std::uint32_t>(2).put<std::int32_t>(1).put<std::int32_t>(2);  // counts at 32
  d.put<std::uint32_t>(1).put(0.0).put(1e-3);               // path: count at 44, point at 48 (8-aligned)
  d.put(0.1f).put<std::int32_t>(1);                         // level at 64, c at 68
  Value v = decode(*t, d.b);
  CHECK(to_yaml(v) ==
        "id: 5\n"
        "label: 'it''s'\n"
        "where:\n"
        "  x: 1.5\n"
        "  y: -2.0\n"
        "counts:\n"
        "- 1\n"
        "- 2\n"
        "path:\n"
        "- x: 0.0\n"
        "  y: 0.001\n"
        "level: 0.1\n"
        "c: GREEN\n");
  CHECK(to_json(v) ==
        R"({"id":5,"label":"it's","where":{"x":1.5,"y":-2.0},"counts":[1,2],"path":[{"x":0.0,"y":0.001}],)"
        R"("level":0.1,"c":"GREEN"})");
  CHECK(to_yaml(v, 1).find("counts: '[2 elements]'\n") != std::string::npos);
}

TEST_CASE("unsupported kinds are named with their member path", "[dynamic_cdr]") {
  TypeSet ts;
  DynType* inner = ts.add(TypeKind::Struct, "test::Inner");
  inner->members = {member("table", ts.add(TypeKind::Map))};
  DynType* t = ts.add(TypeKind::Struct, "test::Top");
  t->members = {member("ok", ts.primitive(TypeKind::Int32)), member("inner", inner)};
  auto why = unsupported_part(*t);
  REQUIRE(why);
  CHECK(*why == "test::Top.inner.table: map types are not supported");
  CHECK_FALSE(unsupported_part(*point(ts)));
}

TEST_CASE("mutated samples decode or are refused with DecodeError, never read past their end", "[dynamic_cdr][fuzz]") {
  // Issue 16: the samples above (XCDR1 strings and sequences, XCDR2 appendable and mutable
  // structs), each mutated a thousand times with a fixed seed.
  TypeSet ts;
  DynType* text = ts.add(TypeKind::Struct, "test::Text");
  text->members = {member("s", ts.string()), member("q", ts.sequence(ts.primitive(TypeKind::Int32))),
                   member("p", point(ts))};
  Bytes a(kCdrLe);
  a.str("hello").pad(2).put<std::uint32_t>(3).put<std::int32_t>(-1).put<std::int32_t>(0).put<std::int32_t>(7);
  a.pad(4).put(1.5).put(-2.5);
  DynType* inner = ts.add(TypeKind::Struct, "test::Inner");
  inner->extensibility = Extensibility::Appendable;
  inner->members = {member("a", ts.primitive(TypeKind::Int32)), member("b", ts.string())};
  DynType* outer = ts.add(TypeKind::Struct, "test::Outer");
  outer->members = {member("inner", inner), member("after", ts.primitive(TypeKind::Int32)),
                    member("tags", ts.sequence(ts.string()))};
  Bytes b(kDCdr2Le);
  b.put<std::uint32_t>(11).put<std::int32_t>(-8).str("hi").pad(1).put<std::int32_t>(77);
  b.put<std::uint32_t>(19).put<std::uint32_t>(2).str("x").pad(2).str("yz");
  DynType* cfg = ts.add(TypeKind::Struct, "test::Config");
  cfg->extensibility = Extensibility::Mutable;
  cfg->members = {member("gain", ts.primitive(TypeKind::Int32), 7), member("mode", ts.string(), 3),
                  member("missing", ts.primitive(TypeKind::Float64), 5)};
  Bytes c(kPlCdr2Le);
  c.put<std::uint32_t>(32);
  c.put<std::uint32_t>((4u << 28) | 3).put<std::uint32_t>(8).str("abc");
  c.put<std::uint32_t>((2u << 28) | 99).put<std::int32_t>(1234);
  c.put<std::uint32_t>((2u << 28) | 7).put<std::int32_t>(-12);
  const std::vector<std::pair<const DynType*, std::vector<std::uint8_t>>> corpus = {{text, a.b}, {outer, b.b}, {cfg, c.b}};
  std::uint64_t x = 0x9e3779b97f4a7c15ull;  // xorshift: the same mutations every run
  auto next = [&] { return x ^= x << 13, x ^= x >> 7, x ^= x << 17; };
  for (const auto& [type, good] : corpus) {
    REQUIRE_NOTHROW(decode(*type, good));
    int decoded = 0, refused = 0;
    for (int i = 0; i < 1000; ++i) {
      std::vector<std::uint8_t> m = good;
      for (int e = 0, n = 1 + static_cast<int>(next() % 3); e < n && !m.empty(); ++e) {
        const std::size_t at = next() % m.size();
        switch (next() % 4) {
          case 0: m[at] ^= static_cast<std::uint8_t>(1u << (next() % 8)); break;
          case 1: m.resize(at); break;
          case 2: m[at] = (next() & 1) ? 0xff : 0x7f; break;  // lengths and counts gone wild
          default: m.insert(m.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(next())); break;
        }
      }
      try {
        Value v = decode(*type, m);
        (void)to_yaml(v);
        (void)to_json(v);
        ++decoded;
      } catch (const DecodeError& e) {
        ++refused;
        REQUIRE(std::string(e.what()).size() > 0);
      } catch (const std::exception& e) {
        FAIL(type->name << " mutation " << i << ": escaped as " << e.what());
      }
    }
    INFO(type->name << ": " << decoded << " decoded, " << refused << " refused");
    CHECK(decoded > 0);
    CHECK(refused > 0);
  }
}

namespace {

// The types idlc described in a topic descriptor, read back through build_type.
struct IdlcTypes {
  ddsi_typeinfo_t* info = nullptr;
  ddsi_typemap_t* map = nullptr;
  std::shared_ptr<TypeSet> types;
  explicit IdlcTypes(const dds_topic_descriptor_t& d) {
    ddsi_sertype_cdr_data_t ti{d.type_information.sz, d.type_information.data};
    ddsi_sertype_cdr_data_t tm{d.type_mapping.sz, d.type_mapping.data};
    info = ddsi_typeinfo_deser(&ti);
    map = ddsi_typemap_deser(&tm);
    REQUIRE(info);
    REQUIRE(map);
    // Both wrappers hold exactly one XTypes struct (ddsi_xt_impl.h).
    const auto& pairs = reinterpret_cast<const DDS_XTypes_TypeMapping*>(map)->identifier_object_pair_complete;
    auto lookup = [&](const DDS_XTypes_TypeIdentifier& id) -> const DDS_XTypes_TypeObject* {
      for (std::uint32_t i = 0; i < pairs._length; ++i) {
        const auto& p = pairs._buffer[i];
        if (p.type_identifier._d == id._d &&
            std::memcmp(p.type_identifier._u.equivalence_hash, id._u.equivalence_hash, 14) == 0)
          return &p.type_object;
      }
      return nullptr;
    };
    types = build_type(*reinterpret_cast<const DDS_XTypes_TypeIdentifier*>(ddsi_typeinfo_complete_typeid(info)), lookup);
  }
  ~IdlcTypes() {
    dds_free_typeinfo(info);
    ddsi_typemap_fini(map);
    dds_free(map);
  }
  const DynType& root() const { return *types->root; }
};

const DynMember& mem(const DynType& t, const std::string& name) {
  for (const DynMember& m : t.members)
    if (m.name == name) return m;
  FAIL("no member " << name);
  throw;
}

}  // namespace

TEST_CASE("TypeObjects of a final struct: nested struct, alias resolved, array, enum", "[type_object]") {
  IdlcTypes r(foreign_Reading_desc);
  const DynType& t = r.root();
  CHECK(t.name == "foreign::Reading");
  CHECK(t.kind == TypeKind::Struct);
  CHECK(t.extensibility == Extensibility::Final);
  REQUIRE(t.members.size() == 10);
  CHECK(t.members[0].name == "id");
  CHECK(mem(t, "label").type->kind == TypeKind::String8);
  CHECK(mem(t, "where").type->name == "foreign::Point");
  const DynType* grid = mem(t, "grid").type;
  CHECK(grid->kind == TypeKind::Array);
  CHECK(grid->dims == std::vector<std::uint32_t>{3});
  CHECK(grid->element->kind == TypeKind::Int16);
  const DynType* color = mem(t, "color").type;
  REQUIRE(color->kind == TypeKind::Enum);
  REQUIRE(color->literals.size() == 3);
  CHECK(color->literals[2].name == "BLUE");
  CHECK(color->literals[2].value == 2);
  const DynType* aliased = mem(t, "aliased").type;  // typedef sequence<long> LongSeq
  CHECK(aliased->kind == TypeKind::Sequence);
  CHECK(aliased->element->kind == TypeKind::Int32);
  CHECK(mem(t, "path").type->element == mem(t, "where").type);  // one description per type
  CHECK_FALSE(unsupported_part(t));
}

TEST_CASE("TypeObjects of an appendable struct: bounded string, optional member, union cases", "[type_object]") {
  IdlcTypes s(foreign_Status_desc);
  const DynType& t = s.root();
  CHECK(t.extensibility == Extensibility::Appendable);
  CHECK(mem(t, "name").type->bound == 16);
  CHECK(mem(t, "extra").optional);
  CHECK_FALSE(mem(t, "level").optional);
  const DynType* u = mem(t, "choice").type;
  REQUIRE(u->kind == TypeKind::Union);
  CHECK(u->discriminator->kind == TypeKind::Int32);
  CHECK(mem(*u, "number").labels == std::vector<std::int64_t>{1});
  CHECK(mem(*u, "text").labels == std::vector<std::int64_t>{2});
  CHECK(mem(*u, "other").is_default);
}

TEST_CASE("TypeObjects of a mutable struct: member ids and a bitmask", "[type_object]") {
  IdlcTypes c(foreign_Config_desc);
  const DynType& t = c.root();
  CHECK(t.extensibility == Extensibility::Mutable);
  CHECK(mem(t, "gain").id == 7);
  CHECK(mem(t, "mode").id == 3);
  CHECK(mem(t, "origin").id == 20);
  const DynType* flags = mem(t, "flags").type;
  REQUIRE(flags->kind == TypeKind::Bitmask);
  CHECK(flags->bit_bound == 8);
  REQUIRE(flags->literals.size() == 3);
  CHECK(flags->literals[2].name == "EXEC");
  CHECK(flags->literals[2].value == 2);
}

TEST_CASE("a TypeObject that never arrived is an error naming where it was needed", "[type_object]") {
  const auto& d = foreign_Reading_desc;
  ddsi_sertype_cdr_data_t ti{d.type_information.sz, d.type_information.data};
  ddsi_typeinfo_t* info = ddsi_typeinfo_deser(&ti);
  REQUIRE(info);
  auto none = [](const DDS_XTypes_TypeIdentifier&) -> const DDS_XTypes_TypeObject* { return nullptr; };
  CHECK_THROWS_WITH(build_type(*reinterpret_cast<const DDS_XTypes_TypeIdentifier*>(ddsi_typeinfo_complete_typeid(info)), none),
                    Catch::Contains("did not arrive"));
  dds_free_typeinfo(info);
}

// ROS 2 .msg schemas (rosbag2's ros2msg): the types they describe, and clear errors.
TEST_CASE("ros2msg schemas become types: nesting, arrays, bounds, constants, and errors with the line", "[ros2msg]") {
  const std::string sep = "\n================================================================================\n";
  TypeSet ts;
  Ros2Msg m = parse_ros2msg(ts, "pkg/msg/Outer",
                            "int32 X=5  # a constant\nstring S = \"a#b\"\nInner[<=3] inners\nbuiltin_interfaces/Time t\n"
                            "char c\nbyte b\nfloat64[4] f 1.0\nstring<=8 name" +
                                sep + "MSG: pkg/Inner\n# comment only\nuint8[] data\nstd_msgs/Header h" + sep +
                                "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n");
  REQUIRE(m.root);
  CHECK(m.root->name == "pkg::msg::Outer");
  REQUIRE(m.root->members.size() == 6);
  CHECK(m.root->members[0].name == "inners");
  CHECK(m.root->members[0].type->kind == TypeKind::Sequence);
  CHECK(m.root->members[0].type->bound == 3);
  const DynType* inner = m.root->members[0].type->element;
  CHECK(inner->name == "pkg::msg::Inner");
  CHECK(inner->members.at(1).type->name == "std_msgs::msg::Header");
  CHECK(m.root->members[1].type->members.at(1).name == "nanosec");  // builtin Time without a definition
  CHECK(m.root->members[2].type->kind == TypeKind::UInt8);          // char is uint8 in ROS 2
  CHECK(m.root->members[3].type->kind == TypeKind::Byte);
  CHECK(m.root->members[4].type->kind == TypeKind::Array);
  CHECK(m.root->members[4].type->dims == std::vector<std::uint32_t>{4});
  CHECK(m.root->members[5].type->bound == 8);
  REQUIRE(m.constants.size() == 2);
  CHECK(m.constants[0].value == "5");
  CHECK(m.constants[1].name == "S");
  CHECK(m.constants[1].value == "a#b");
  CHECK_FALSE(unsupported_part(*m.root));
  // An empty message is one uint8 on the wire.
  TypeSet e;
  auto empty = parse_ros2msg(e, "std_msgs/msg/Empty", "# nothing\n");
  REQUIRE(empty.root->members.size() == 1);
  CHECK(empty.root->members[0].name == "structure_needs_at_least_one_member");
  // Errors name the schema, the line and what.
  auto error_of = [](const std::string& name, const std::string& text) {
    TypeSet t;
    try {
      parse_ros2msg(t, name, text);
    } catch (const TypeError& err) {
      return std::string(err.what());
    }
    return std::string("accepted");
  };
  CHECK(error_of("pkg/msg/A", "int32 a\nMissing m\n") ==
        "ros2msg schema 'pkg/msg/A': line 2: unknown type 'Missing' (no MSG: pkg/Missing section in the schema)");
  CHECK(error_of("pkg/msg/A", "int32[x] a\n") == "ros2msg schema 'pkg/msg/A': line 1: bad array length in 'int32[x]'");
  CHECK(error_of("pkg/msg/A", "int32[<=0] a\n") == "ros2msg schema 'pkg/msg/A': line 1: bad sequence bound in 'int32[<=0]'");
  CHECK(error_of("pkg/msg/A", "int32\n") == "ros2msg schema 'pkg/msg/A': line 1: 'int32': a field needs a type and a name");
  CHECK(error_of("pkg/msg/A", "int32[2] X=1\n") == "ros2msg schema 'pkg/msg/A': line 1: constant X: constants cannot be arrays");
  CHECK(error_of("pkg/msg/A", "int32 a" + sep + "int32 b\n") ==
        "ros2msg schema 'pkg/msg/A': line 3: expected 'MSG: pkg/Type' after a separator, found 'int32 b'");
  CHECK(error_of("pkg/msg/A", "B b" + sep + "MSG: pkg/B\nA a" + sep + "MSG: pkg/A\nint8 x") ==
        "ros2msg schema 'pkg/msg/A': type pkg/A is defined twice");
  CHECK(error_of("pkg/msg/A", "B b" + sep + "MSG: pkg/B\nA a\n") == "ros2msg schema 'pkg/msg/A': type pkg/A contains itself");
  CHECK(error_of("A", "int8 x") == "ros2msg schema 'A': the name should be pkg/msg/Type");
  TypeSet w;
  auto ws = parse_ros2msg(w, "pkg/msg/W", "wstring w\n");
  CHECK(unsupported_part(*ws.root).value_or("") == "pkg::msg::W.w: wstring is not supported");
}

// OMG IDL schemas of other writers (MCAP omgidl): the types they describe, and clear errors.
TEST_CASE("omgidl schemas become types: modules, scoped names, constants, enums, typedefs, and errors with the line", "[omgidl]") {
  TypeSet ts;
  const DynType* t = parse_omgidl(ts, "a::b::S",
                                  "#include \"x.idl\"\n// comment\nmodule a {\n  const long N = 2 * (3 + 1);\n"
                                  "  enum E { X, @value(7) Y, Z };\n  typedef float F[N - 6];\n  struct P { double v; };\n"
                                  "  module b {\n    /* block */ @mutable struct S : ::a::P {\n      @key @id(10) uint32 id;\n"
                                  "      sequence<P, N> ps; string<5> s, t; E e; F f; unsigned long long u; long double ld;\n"
                                  "      octet m[2][3];\n    };\n  };\n};\n");
  REQUIRE(t);
  CHECK(ts.root == t);
  CHECK(t->name == "a::b::S");
  CHECK(t->extensibility == Extensibility::Mutable);
  REQUIRE(t->base);
  CHECK(t->base->name == "a::P");
  CHECK(t->base->extensibility == Extensibility::Final);  // no annotation: final, as Foxglove reads it
  REQUIRE(t->members.size() == 9);
  CHECK(t->members[0].key);
  CHECK(t->members[0].id == 10);
  CHECK(t->members[1].id == 11);
  CHECK(t->members[1].type->bound == 8);
  CHECK(t->members[1].type->element->name == "a::P");
  CHECK(t->members[3].name == "t");
  CHECK(t->members[3].type->bound == 5);
  REQUIRE(t->members[4].type->literals.size() == 3);
  CHECK(t->members[4].type->literals[2].value == 8);
  CHECK(t->members[5].type->dims == std::vector<std::uint32_t>{2});
  CHECK(t->members[6].type->kind == TypeKind::UInt64);
  CHECK(unsupported_part(*t).value_or("") == "a::b::S.ld: long double (float128) is not supported");
  CHECK(t->members[8].type->dims == std::vector<std::uint32_t>{2, 3});
  auto error_of = [](const std::string& root, const std::string& text) {
    TypeSet s;
    try {
      parse_omgidl(s, root, text);
    } catch (const TypeError& err) {
      return std::string(err.what());
    }
    return std::string("accepted");
  };
  CHECK(error_of("m::A", "module m {\n struct A { Missing x; };\n};") == "omgidl schema 'm::A': line 2: unknown type 'Missing'");
  CHECK(error_of("m::A", "module m { struct A { long x } };") == "omgidl schema 'm::A': line 1: expected ';', found '}'");
  CHECK(error_of("m::A", "module m { struct A { long x[0]; }; };") ==
        "omgidl schema 'm::A': line 1: an array length must be positive, not 0");
  CHECK(error_of("m::A", "module m { struct A { long x[K]; }; };") == "omgidl schema 'm::A': line 1: unknown constant 'K'");
  CHECK(error_of("m::A", "module m { union U switch (long) { case 1: long a; }; };") ==
        "omgidl schema 'm::A': line 1: union types are not supported");
  CHECK(error_of("m::B", "module m { struct A { long x; }; };") == "omgidl schema 'm::B': the schema does not define m::B");
  CHECK(error_of("m::A", "module m { struct A { long x; };\n/* open") == "omgidl schema 'm::A': line 2: unterminated comment");
}
