#pragma once
// XTypes TypeObjects (as Cyclone's type discovery delivers them) to a DynType. Pure data
// conversion: the caller supplies the TypeObject of each hashed TypeIdentifier.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_xt_typeinfo.h>

#include <functional>
#include <memory>

#include "dockline/introspection/dynamic_type.hpp"

namespace dockline::introspection {

// The complete TypeObject of a hashed (EK_COMPLETE) identifier, or nullptr when unknown.
// The object must stay valid until build_type returns.
using TypeObjectLookup = std::function<const DDS_XTypes_TypeObject*(const DDS_XTypes_TypeIdentifier&)>;

// Builds the description of `root` and of every type it uses; aliases are resolved to
// their targets. Throws TypeError naming the type and member that could not be built.
std::shared_ptr<TypeSet> build_type(const DDS_XTypes_TypeIdentifier& root, const TypeObjectLookup& lookup);

// "COMPLETE 1a2b...": a printable identifier for messages.
std::string describe_type_id(const DDS_XTypes_TypeIdentifier& id);

}  // namespace dockline::introspection
