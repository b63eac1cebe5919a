#pragma once
// OMG IDL schemas (an MCAP channel's `omgidl` schema, as Foxglove's tools and other
// writers store it: the IDL text of the root type and everything it uses) as run-time
// types, so that recordings of types dockline was not compiled with decode.
//
// Understood: modules; structs (with a base struct), their annotations @final,
// @appendable, @mutable, @extensibility(...), and members' @key, @optional, @id(N); enums
// (with @value(N)); typedefs; constants (integer ones usable as bounds and lengths, with
// + - * / and parentheses); the primitive types under their IDL 4 names (boolean, octet,
// char, short ... unsigned long long, int8 ... uint64, float, double), string and
// wstring with or without a bound, sequence<T> and sequence<T, N>, multi-dimensional
// arrays; scoped names, relative or absolute; comments and preprocessor lines.
// A struct without an extensibility annotation is final (as Foxglove's omgidl tools read
// it). Not understood, and refused by name: unions, bitmasks, bitsets, maps.
// No DDS headers.
#include <string>

#include "dockline/introspection/dynamic_type.hpp"

namespace dockline::introspection {

// Builds the types of `text` into `ts` and returns the one named `root` ("a::b::C", with
// or without a leading "::"); sets ts.root. Throws TypeError naming the schema, the line
// and what is wrong.
const DynType* parse_omgidl(TypeSet& ts, const std::string& root, const std::string& text);

}  // namespace dockline::introspection
