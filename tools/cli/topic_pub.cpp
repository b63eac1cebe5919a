// YAML to a sample of a dockline type (see topic_pub.hpp).
#include "topic_pub.hpp"

#include <dds/dds.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "dockline/base/error.hpp"

namespace dockline::cli {

namespace {

using reflect::Field;
using reflect::Kind;

class Filler {
 public:
  void fill_struct(const reflect::TypeInfo& t, unsigned char* p, const YAML::Node& y, const std::string& path) {
    if (y && !y.IsNull() && !y.IsMap())
      throw Error(where(path) + "expected a map of " + short_name(t) + "'s fields");
    if (y && y.IsMap()) {
      for (const auto& kv : y) {
        const std::string key = kv.first.as<std::string>();
        bool known = false;
        for (const Field& f : t.fields) known = known || key == f.name;
        if (!known) {
          std::string names;
          for (const Field& f : t.fields) names += (names.empty() ? "" : ", ") + std::string(f.name);
          throw Error(where(join(path, key)) + "no such field in " + short_name(t) + " (fields: " + names + ")");
        }
      }
    }
    for (const Field& f : t.fields) {
      const YAML::Node v = y && y.IsMap() ? y[f.name] : YAML::Node();
      fill_member(f, p + f.offset, v, join(path, f.name));
    }
  }

 private:
  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
  static std::string where(const std::string& path) { return "topic pub: " + (path.empty() ? std::string("the message") : "field '" + path + "'") + ": "; }
  static std::string short_name(const reflect::TypeInfo& t) {
    std::string n = t.dds_name;
    auto c = n.rfind("::");
    return c == std::string::npos ? n : n.substr(c + 2);
  }

  void fill_member(const Field& f, unsigned char* p, const YAML::Node& v, const std::string& path) {
    const bool given = v && !v.IsNull();
    if (f.array_len > 0) {
      const std::size_t stride = f.is_sequence ? sizeof(dds_sequence_t) : reflect::element_size(f);
      if (given && (!v.IsSequence() || v.size() != f.array_len))
        throw Error(where(path) + "expected a list of " + std::to_string(f.array_len) + " elements");
      for (std::size_t i = 0; i < f.array_len; ++i) {
        const YAML::Node e = given ? v[i] : YAML::Node();
        const std::string ep = path + "[" + std::to_string(i) + "]";
        if (f.is_sequence) fill_sequence(f, p + i * stride, e, ep);
        else fill_element(f, p + i * stride, e, ep);
      }
      return;
    }
    if (f.is_sequence) fill_sequence(f, p, v, path);
    else fill_element(f, p, v, path);
  }

  void fill_sequence(const Field& f, unsigned char* p, const YAML::Node& v, const std::string& path) {
    auto* seq = reinterpret_cast<dds_sequence_t*>(p);
    seq->_length = seq->_maximum = 0;
    seq->_buffer = nullptr;
    seq->_release = true;
    if (!v || v.IsNull()) return;
    if (!v.IsSequence()) throw Error(where(path) + "expected a list");
    const std::size_t n = v.size(), size = reflect::element_size(f);
    if (n == 0) return;
    seq->_buffer = static_cast<uint8_t*>(dds_alloc(n * size));  // zeroed
    seq->_length = seq->_maximum = static_cast<uint32_t>(n);
    for (std::size_t i = 0; i < n; ++i) fill_element(f, seq->_buffer + i * size, v[i], path + "[" + std::to_string(i) + "]");
  }

  template <class T>
  void integer(unsigned char* p, const YAML::Node& v, const std::string& path) {
    T out = 0;
    if (v && !v.IsNull()) {
      if (!v.IsScalar()) throw Error(where(path) + "expected an integer");
      const std::string s = v.Scalar();
      char* end = nullptr;
      errno = 0;
      bool ok;
      if constexpr (std::numeric_limits<T>::is_signed) {
        long long x = std::strtoll(s.c_str(), &end, 0);
        ok = errno == 0 && !s.empty() && *end == 0 && x >= std::numeric_limits<T>::min() && x <= std::numeric_limits<T>::max();
        out = static_cast<T>(x);
      } else {
        unsigned long long x = std::strtoull(s.c_str(), &end, 0);
        ok = errno == 0 && !s.empty() && s[0] != '-' && *end == 0 && x <= std::numeric_limits<T>::max();
        out = static_cast<T>(x);
      }
      if (!ok)
        throw Error(where(path) + "'" + s + "' is not an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                    std::to_string(std::numeric_limits<T>::max()) + "]");
    }
    std::memcpy(p, &out, sizeof out);
  }

  template <class T>
  void real(unsigned char* p, const YAML::Node& v, const std::string& path) {
    T out = 0;
    if (v && !v.IsNull()) {
      double d = 0;
      try {
        d = v.as<double>();  // .nan, .inf and -.inf as YAML has them
      } catch (const YAML::Exception&) {
        throw Error(where(path) + "'" + (v.IsScalar() ? v.Scalar() : std::string("?")) + "' is not a number");
      }
      if (std::isfinite(d) && std::abs(d) > std::numeric_limits<T>::max())
        throw Error(where(path) + v.Scalar() + " is out of range");
      out = static_cast<T>(d);
    }
    std::memcpy(p, &out, sizeof out);
  }

  void fill_element(const Field& f, unsigned char* p, const YAML::Node& v, const std::string& path) {
    const bool given = v && !v.IsNull();
    switch (f.kind) {
      case Kind::Bool: {
        bool b = false;
        if (given) {
          try {
            b = v.as<bool>();
          } catch (const YAML::Exception&) {
            throw Error(where(path) + "'" + (v.IsScalar() ? v.Scalar() : std::string("?")) + "' is not true or false");
          }
        }
        std::memcpy(p, &b, sizeof b);
        return;
      }
      case Kind::Char: {
        char c = 0;
        if (given) {
          if (!v.IsScalar() || v.Scalar().size() != 1) throw Error(where(path) + "expected one character");
          c = v.Scalar()[0];
        }
        *reinterpret_cast<char*>(p) = c;
        return;
      }
      case Kind::Octet:
      case Kind::UInt8: return integer<uint8_t>(p, v, path);
      case Kind::Int8: return integer<int8_t>(p, v, path);
      case Kind::Int16: return integer<int16_t>(p, v, path);
      case Kind::UInt16: return integer<uint16_t>(p, v, path);
      case Kind::Int32: return integer<int32_t>(p, v, path);
      case Kind::UInt32: return integer<uint32_t>(p, v, path);
      case Kind::Int64: return integer<int64_t>(p, v, path);
      case Kind::UInt64: return integer<uint64_t>(p, v, path);
      case Kind::Float: return real<float>(p, v, path);
      case Kind::Double: return real<double>(p, v, path);
      case Kind::String: {
        if (given && !v.IsScalar()) throw Error(where(path) + "expected a string");
        char* s = dds_string_dup(given ? v.Scalar().c_str() : "");
        std::memcpy(p, &s, sizeof s);
        return;
      }
      case Kind::BoundedString: {
        if (given && !v.IsScalar()) throw Error(where(path) + "expected a string");
        const std::string s = given ? v.Scalar() : "";
        if (s.size() > f.bound)
          throw Error(where(path) + "'" + s + "' is longer than the field's bound of " + std::to_string(f.bound));
        std::memset(p, 0, f.bound + 1);
        std::memcpy(p, s.data(), s.size());
        return;
      }
      case Kind::Struct: return fill_struct(*f.struct_type, p, v, path);
    }
  }
};

}  // namespace

std::shared_ptr<void> sample_from_yaml(const reflect::TypeInfo& t, const YAML::Node& yaml) {
  // Freed as Cyclone frees a sample it read: what was set so far, when a field fails too.
  auto sample = reflect::make_sample(t);
  Filler{}.fill_struct(t, static_cast<unsigned char*>(sample.get()), yaml, "");
  return sample;
}

}  // namespace dockline::cli
