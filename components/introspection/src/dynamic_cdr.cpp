// The CDR decoder. Rules from the OMG XTypes 1.3 specification, §7.4 (data representation):
// XCDR1 aligns primitives to their size, XCDR2 to at most 4 bytes; XCDR2 puts a DHEADER (byte
// length) before appendable and mutable aggregates and before collections of non-primitive
// elements, and an EMHEADER before each member of a mutable type; XCDR1 writes mutable
// types as parameter lists. Alignment counts from the byte after the encapsulation header.
#include "dockline/introspection/dynamic_cdr.hpp"

#include <bit>
#include <cstring>
#include <map>

namespace dockline::introspection {

const Value* Value::field(const std::string& name) const {
  for (const auto& [n, v] : fields)
    if (n == name) return &v;
  return nullptr;
}

namespace {

constexpr int kMaxDepth = 100;                // deeper nesting is taken as corrupt data
constexpr std::uint32_t kPidExtended = 0x3f01, kPidListEnd = 0x3f02, kPidMask = 0x3fff;

template <typename T>
T byteswap(T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof v);
  return v;
}

class Decoder {
 public:
  Decoder(std::span<const std::uint8_t> body, bool big_endian, int version, const std::string& root)
      : p_(body.data()), limit_(body.size()), swap_(big_endian != (std::endian::native == std::endian::big)),
        v2_(version == 2), path_(root) {}

  Value value(const DynType& t, int depth) {
    if (depth > kMaxDepth) fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    Value v;
    switch (t.kind) {
      case TypeKind::Boolean: v.kind = Value::Kind::Bool; v.b = read<std::uint8_t>() != 0; break;
      case TypeKind::Byte:
      case TypeKind::UInt8: v.kind = Value::Kind::UInt; v.u = read<std::uint8_t>(); break;
      case TypeKind::Int8: v.kind = Value::Kind::Int; v.i = read<std::int8_t>(); break;
      case TypeKind::Int16: v.kind = Value::Kind::Int; v.i = read<std::int16_t>(); break;
      case TypeKind::UInt16: v.kind = Value::Kind::UInt; v.u = read<std::uint16_t>(); break;
      case TypeKind::Int32: v.kind = Value::Kind::Int; v.i = read<std::int32_t>(); break;
      case TypeKind::UInt32: v.kind = Value::Kind::UInt; v.u = read<std::uint32_t>(); break;
      case TypeKind::Int64: v.kind = Value::Kind::Int; v.i = read<std::int64_t>(); break;
      case TypeKind::UInt64: v.kind = Value::Kind::UInt; v.u = read<std::uint64_t>(); break;
      case TypeKind::Float32: v.kind = Value::Kind::Float32; v.f = read<float>(); break;
      case TypeKind::Float64: v.kind = Value::Kind::Float64; v.f = read<double>(); break;
      case TypeKind::Char8: v.kind = Value::Kind::String; v.s = std::string(1, static_cast<char>(read<std::uint8_t>())); break;
      case TypeKind::String8: v.kind = Value::Kind::String; v.s = string(t); break;
      case TypeKind::Enum: {
        std::int64_t n = enum_value(t);
        v.kind = Value::Kind::Enum;
        v.s = std::to_string(n);
        for (const EnumLiteral& l : t.literals)
          if (l.value == n) v.s = l.name;
        break;
      }
      case TypeKind::Bitmask: v = bitmask(t); break;
      case TypeKind::Struct: v = structure(t, depth); break;
      case TypeKind::Union: v = union_(t, depth); break;
      case TypeKind::Sequence: v = sequence(t, depth); break;
      case TypeKind::Array: v = array(t, depth); break;
      default:
        throw TypeError(path_ + ": " + kind_name(t.kind) + " is not supported");
    }
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw DecodeError(path_ + " (byte " + std::to_string(pos_ + 4) + "): " + what);
  }

  void align(std::size_t n) {
    if (v2_ && n > 4) n = 4;
    pos_ = (pos_ + n - 1) / n * n;
  }
  void need(std::size_t n) const {
    if (pos_ > limit_ || limit_ - pos_ < n)
      fail("data ends after " + std::to_string(limit_ + 4) + " bytes, " + std::to_string(n) + " more needed");
  }
  template <typename T>
  T read() {
    align(sizeof(T));
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + pos_, sizeof v);
    pos_ += sizeof v;
    return swap_ ? byteswap(v) : v;
  }
  std::uint32_t peek_u32() {
    need(4);
    std::uint32_t v;
    std::memcpy(&v, p_ + pos_, sizeof v);
    return swap_ ? byteswap(v) : v;
  }

  // Narrows the readable range to [pos, pos + n) until the returned guard goes.
  class Bound {
   public:
    Bound(Decoder& d, std::size_t end) : d_(&d), saved_(d.limit_), end(end) { d.limit_ = end; }
    Bound(Bound&& o) noexcept : d_(o.d_), saved_(o.saved_), end(o.end) { o.d_ = nullptr; }
    Bound(const Bound&) = delete;
    Bound& operator=(const Bound&) = delete;
    Bound& operator=(Bound&&) = delete;
    ~Bound() {
      if (d_) d_->limit_ = saved_;
    }

   private:
    Decoder* d_;
    std::size_t saved_;

   public:
    std::size_t end;
  };
  Bound bound(std::size_t n) {
    need(n);
    return Bound(*this, pos_ + n);
  }
  // Reads a DHEADER and bounds what follows by it.
  Bound dheader() {
    std::uint32_t n = read<std::uint32_t>();
    return bound(n);
  }

  struct PathPart {
    Decoder& d;
    std::size_t len;
    ~PathPart() { d.path_.resize(len); }
  };
  PathPart enter(const std::string& part) {
    std::size_t len = path_.size();
    path_ += part;
    return PathPart{*this, len};  // a prvalue: no copy whose destructor would cut the path early
  }

  std::string string(const DynType& t) {
    std::uint32_t n = read<std::uint32_t>();
    if (n == 0) return {};  // XCDR1 writers may send an empty string as length 0
    need(n);
    if (p_[pos_ + n - 1] != 0) fail("string of " + std::to_string(n) + " bytes is not NUL-terminated");
    if (t.bound && n - 1 > t.bound) fail("string longer than its bound " + std::to_string(t.bound));
    std::string s(reinterpret_cast<const char*>(p_ + pos_), n - 1);
    pos_ += n;
    return s;
  }

  // Enums are held in 1, 2 or 4 bytes by their bit bound (XTypes §7.3.1.2.1.6).
  std::int64_t enum_value(const DynType& t) {
    if (t.bit_bound <= 8) return read<std::int8_t>();
    if (t.bit_bound <= 16) return read<std::int16_t>();
    return read<std::int32_t>();
  }

  Value bitmask(const DynType& t) {
    std::uint64_t bits;
    if (t.bit_bound <= 8) bits = read<std::uint8_t>();
    else if (t.bit_bound <= 16) bits = read<std::uint16_t>();
    else if (t.bit_bound <= 32) bits = read<std::uint32_t>();
    else bits = read<std::uint64_t>();
    Value v;
    v.kind = Value::Kind::Enum;
    std::uint64_t named = 0;
    for (const EnumLiteral& l : t.literals) {
      if (l.value < 0 || l.value > 63) continue;
      std::uint64_t bit = std::uint64_t{1} << l.value;
      named |= bit;
      if (bits & bit) v.s += (v.s.empty() ? "" : "|") + l.name;
    }
    if (std::uint64_t rest = bits & ~named; rest || v.s.empty())
      v.s += (v.s.empty() ? "" : "|") + std::to_string(rest);
    return v;
  }

  // The integral value of a union discriminator.
  std::int64_t discriminator(const DynType& t, Value& shown) {
    switch (t.kind) {
      case TypeKind::Boolean:
      case TypeKind::Byte:
      case TypeKind::UInt8:
      case TypeKind::Int8:
      case TypeKind::Int16:
      case TypeKind::UInt16:
      case TypeKind::Int32:
      case TypeKind::UInt32:
      case TypeKind::Int64:
      case TypeKind::UInt64:
        shown = value(t, 0);
        return shown.kind == Value::Kind::Bool ? shown.b : shown.kind == Value::Kind::Int ? shown.i
                                                                                          : static_cast<std::int64_t>(shown.u);
      case TypeKind::Char8: {
        auto c = read<std::uint8_t>();
        shown.kind = Value::Kind::String;
        shown.s = std::string(1, static_cast<char>(c));
        return c;
      }
      case TypeKind::Enum: {
        std::int64_t n = enum_value(t);
        shown.kind = Value::Kind::Enum;
        shown.s = std::to_string(n);
        for (const EnumLiteral& l : t.literals)
          if (l.value == n) shown.s = l.name;
        return n;
      }
      default:
        throw TypeError(path_ + ": union discriminator of kind " + kind_name(t.kind) + " is not supported");
    }
  }

  static void members_of(const DynType& t, std::vector<const DynMember*>& out) {
    if (t.base) members_of(*t.base, out);
    for (const DynMember& m : t.members) out.push_back(&m);
  }

  Value member(const DynMember& m, int depth) {
    auto pp = enter("." + m.name);
    return value(*m.type, depth + 1);
  }

  Value structure(const DynType& t, int depth) {
    std::vector<const DynMember*> ms;
    members_of(t, ms);
    Value v;
    v.kind = Value::Kind::Struct;
    if (t.extensibility == Extensibility::Mutable) {
      mutable_members(ms, v, depth);
      return v;
    }
    std::optional<Bound> dh;
    if (v2_ && t.extensibility == Extensibility::Appendable) dh.emplace(dheader());
    for (const DynMember* m : ms) {
      // An appendable type may have been written by an older version with fewer members.
      if (dh && pos_ >= dh->end) {
        v.fields.emplace_back(m->name, Value{});
        continue;
      }
      if (!m->optional) {
        v.fields.emplace_back(m->name, member(*m, depth));
        continue;
      }
      if (v2_) {
        bool present = read<std::uint8_t>() != 0;
        v.fields.emplace_back(m->name, present ? member(*m, depth) : Value{});
        continue;
      }
      // XCDR1 optional members carry a parameter header; length 0 means absent.
      align(4);
      std::uint32_t pid = read<std::uint16_t>();
      std::uint32_t len = read<std::uint16_t>();
      if ((pid & kPidMask) == kPidExtended) {
        read<std::uint32_t>();
        len = read<std::uint32_t>();
      }
      if (len == 0) {
        v.fields.emplace_back(m->name, Value{});
        continue;
      }
      std::size_t start = pos_;
      {
        auto b = bound(len);
        v.fields.emplace_back(m->name, member(*m, depth));
      }
      pos_ = start + len;
    }
    if (dh) pos_ = dh->end;  // skip members a newer writer appended
    return v;
  }

  void mutable_members(const std::vector<const DynMember*>& ms, Value& v, int depth) {
    std::map<std::uint32_t, Value> got;
    auto take = [&](std::uint32_t id, bool must_understand, std::size_t start, std::size_t size) {
      const DynMember* m = nullptr;
      for (const DynMember* c : ms)
        if (c->id == id) m = c;
      if (!m && must_understand) fail("unknown must-understand member id " + std::to_string(id));
      pos_ = start;
      if (m) {
        auto b = bound(size);
        got[id] = member(*m, depth);
      }
      pos_ = start + size;
    };
    if (v2_) {
      auto dh = dheader();
      while (pos_ < dh.end) {
        std::uint32_t em = read<std::uint32_t>();
        bool mu = (em >> 31) != 0;
        std::uint32_t lc = (em >> 28) & 7, id = em & 0x0fffffff;
        std::size_t start, size;
        if (lc < 4) {  // 1, 2, 4 or 8 bytes, no NEXTINT
          start = pos_;
          size = std::size_t{1} << lc;
        } else if (lc == 4) {
          size = read<std::uint32_t>();
          start = pos_;
        } else {  // NEXTINT is the member's own first word: its DHEADER or length
          start = pos_;
          std::uint64_t n = peek_u32();
          size = static_cast<std::size_t>(4 + n * (lc == 5 ? 1 : lc == 6 ? 4 : 8));
        }
        if (start > dh.end || dh.end - start < size) fail("member " + std::to_string(id) + " overruns its struct");
        take(id, mu, start, size);
      }
      pos_ = dh.end;
    } else {
      while (pos_ < limit_) {
        align(4);
        if (limit_ - pos_ < 4) break;
        std::uint32_t pid = read<std::uint16_t>();
        std::uint32_t len = read<std::uint16_t>();
        if ((pid & kPidMask) == kPidListEnd) break;
        std::uint32_t id = pid & kPidMask;
        if (id == kPidExtended) {
          id = read<std::uint32_t>();
          len = read<std::uint32_t>();
        }
        need(len);
        take(id, (pid & 0x4000) != 0, pos_, len);
      }
    }
    for (const DynMember* m : ms) {
      auto it = got.find(m->id);
      v.fields.emplace_back(m->name, it == got.end() ? Value{} : std::move(it->second));
    }
  }

  Value union_(const DynType& t, int depth) {
    std::optional<Bound> dh;
    if (v2_ && t.extensibility != Extensibility::Final) dh.emplace(dheader());
    Value v;
    v.kind = Value::Kind::Struct;
    Value shown;
    std::int64_t d;
    {
      auto pp = enter("._d");
      d = discriminator(*t.discriminator, shown);
    }
    v.fields.emplace_back("_d", std::move(shown));
    const DynMember* sel = nullptr;
    for (const DynMember& m : t.members)
      for (std::int64_t l : m.labels)
        if (l == d) sel = &m;
    if (!sel)
      for (const DynMember& m : t.members)
        if (m.is_default) sel = &m;
    if (sel) v.fields.emplace_back(sel->name, member(*sel, depth));
    if (dh) pos_ = dh->end;
    return v;
  }

  // Smallest number of bytes one element can take: caps element counts taken from the
  // data, so a corrupt length cannot make us allocate without bound.
  static std::size_t min_size(const DynType& t) {
    switch (t.kind) {
      case TypeKind::Int16: case TypeKind::UInt16: return 2;
      case TypeKind::Int32: case TypeKind::UInt32: case TypeKind::Float32: case TypeKind::String8:
      case TypeKind::Sequence: return 4;
      case TypeKind::Int64: case TypeKind::UInt64: case TypeKind::Float64: return 8;
      case TypeKind::Struct: return t.members.empty() && !t.base ? 0 : 1;
      default: return 1;
    }
  }

  void check_count(std::uint64_t n, const DynType& elem) {
    std::size_t left = limit_ > pos_ ? limit_ - pos_ : 0;
    std::size_t each = min_size(elem);
    if (each == 0 ? n > (1u << 20) : n > left / each)
      fail(std::to_string(n) + " elements cannot fit in the " + std::to_string(left) + " bytes left");
  }

  Value sequence(const DynType& t, int depth) {
    std::optional<Bound> dh;
    if (v2_ && !is_primitive(t.element->kind)) dh.emplace(dheader());
    std::uint32_t n = read<std::uint32_t>();
    if (t.bound && n > t.bound) fail("sequence of " + std::to_string(n) + " exceeds its bound " + std::to_string(t.bound));
    check_count(n, *t.element);
    Value v;
    v.kind = Value::Kind::List;
    v.is_sequence = true;
    v.items.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      auto pp = enter("[" + std::to_string(i) + "]");
      v.items.push_back(value(*t.element, depth + 1));
    }
    if (dh) pos_ = dh->end;
    return v;
  }

  Value array_dim(const DynType& t, std::size_t dim, int depth) {
    Value v;
    v.kind = Value::Kind::List;
    std::uint32_t n = t.dims[dim];
    for (std::uint32_t i = 0; i < n; ++i) {
      auto pp = enter("[" + std::to_string(i) + "]");
      v.items.push_back(dim + 1 < t.dims.size() ? array_dim(t, dim + 1, depth) : value(*t.element, depth + 1));
    }
    return v;
  }

  Value array(const DynType& t, int depth) {
    std::optional<Bound> dh;
    if (v2_ && !is_primitive(t.element->kind)) dh.emplace(dheader());
    std::uint64_t total = 1;
    for (std::uint32_t d : t.dims) total *= d;
    if (t.dims.empty()) fail("array without dimensions");
    check_count(total, *t.element);
    Value v = array_dim(t, 0, depth);
    if (dh) pos_ = dh->end;
    return v;
  }

  const std::uint8_t* p_;
  std::size_t pos_ = 0, limit_;
  bool swap_, v2_;
  std::string path_;
};

}  // namespace

Value decode(const DynType& type, std::span<const std::uint8_t> data) {
  const std::string root = type.name.empty() ? kind_name(type.kind) : type.name;
  if (data.size() < 4) throw DecodeError(root + ": sample of " + std::to_string(data.size()) + " bytes has no encapsulation header");
  unsigned id = (unsigned{data[0]} << 8) | data[1];
  int version;
  switch (id) {
    case 0x0000: case 0x0001: case 0x0002: case 0x0003: version = 1; break;                      // CDR, PL_CDR
    case 0x0006: case 0x0007: case 0x0008: case 0x0009: case 0x000a: case 0x000b: version = 2; break;  // CDR2, D_CDR2, PL_CDR2
    default: {
      char buf[8];
      std::snprintf(buf, sizeof buf, "0x%04x", id);
      throw DecodeError(root + ": unknown encapsulation " + std::string(buf) + " (not XCDR1 or XCDR2)");
    }
  }
  bool big_endian = (id & 1) == 0;
  // The low two bits of the options say how many padding bytes end the data.
  std::size_t pad = data[3] & 3;
  auto body = data.subspan(4);
  if (pad <= body.size()) body = body.first(body.size() - pad);
  Decoder d(body, big_endian, version, root);
  return d.value(type, 0);
}

}  // namespace dockline::introspection
