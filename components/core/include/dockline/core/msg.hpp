#pragma once
// Helpers for the idlc-generated C message types: ownership, strings, sequences.
// A message is owned by a std::shared_ptr whose deleter releases every string and
// sequence with dds_sample_free, so samples can be shared without copies.
#include <dds/dds.h>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

namespace dockline {

// Maps a generated C type to its topic descriptor. Specialised by
// DOCKLINE_MSG(...) in dockline/topics.hpp for every message type.
template <class T>
struct MsgTraits;

template <class T>
concept Message = requires { MsgTraits<T>::descriptor(); };

template <class T>
using MsgPtr = std::shared_ptr<const T>;

// Frees a sample's contents and the sample itself.
inline void free_sample(void* p, const dds_topic_descriptor_t* desc) {
  if (p) dds_sample_free(p, desc, DDS_FREE_ALL);
}

// A zero-initialised message that frees its strings and sequences when the last owner goes.
template <Message T>
std::shared_ptr<T> make_msg() {
  T* p = static_cast<T*>(dds_alloc(sizeof(T)));
  std::memset(p, 0, sizeof(T));
  return std::shared_ptr<T>(p, [](T* q) { free_sample(q, MsgTraits<T>::descriptor()); });
}

// Replaces a message string (char*) with a copy of `s` (allocated with dds_alloc).
inline void set_string(char*& field, std::string_view s) {
  if (field) dds_free(field);
  field = static_cast<char*>(dds_alloc(s.size() + 1));
  std::memcpy(field, s.data(), s.size());
  field[s.size()] = '\0';
}
inline std::string_view get_string(const char* field) { return field ? std::string_view(field) : std::string_view(); }

// Sets a sequence to `n` zeroed elements, releasing any previous buffer.
template <class Seq>
auto* seq_resize(Seq& seq, std::size_t n) {
  using E = std::remove_pointer_t<decltype(seq._buffer)>;
  if (seq._buffer && seq._release) dds_free(seq._buffer);
  seq._buffer = n ? static_cast<E*>(dds_alloc(n * sizeof(E))) : nullptr;
  if (n) std::memset(static_cast<void*>(seq._buffer), 0, n * sizeof(E));
  seq._length = seq._maximum = static_cast<uint32_t>(n);
  seq._release = true;
  return seq._buffer;
}
// Copies plain elements into a sequence.
template <class Seq, class E>
void seq_assign(Seq& seq, std::span<const E> v) {
  auto* b = seq_resize(seq, v.size());
  if (!v.empty()) std::memcpy(static_cast<void*>(b), v.data(), v.size() * sizeof(E));
}
template <class Seq>
auto seq_view(const Seq& seq) {
  using E = std::remove_pointer_t<decltype(seq._buffer)>;
  return std::span<const E>(seq._buffer, seq._length);
}

}  // namespace dockline
