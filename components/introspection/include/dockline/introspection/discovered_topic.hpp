#pragma once
// The DDS side of introspection, kept thin: find a topic's writer and its announced type
// information, fetch the TypeObjects through Cyclone's type discovery (TypeLookup service),
// and read the topic's samples serialized, for the decoder.
#include <dds/dds.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dockline/introspection/dynamic_type.hpp"

namespace dockline::introspection {

class DiscoveredReader {
 public:
  // Waits up to timeout_s for a writer of `dds_topic` (DDS name, "rt/...") that announces
  // type information, resolves its complete type, and creates a reader with `reader_qos`
  // in `participant`. Throws TypeError with the topic (as `shown_name`, when given), the
  // type and what failed.
  DiscoveredReader(dds_entity_t participant, const std::string& dds_topic, const dds_qos_t* reader_qos,
                   double timeout_s, const std::string& shown_name = {});
  ~DiscoveredReader();
  DiscoveredReader(const DiscoveredReader&) = delete;
  DiscoveredReader& operator=(const DiscoveredReader&) = delete;

  const DynType& type() const { return *types_->root; }
  const std::string& type_name() const { return type_name_; }
  dds_entity_t reader() const { return reader_; }
  // The serialized samples (encapsulation header first) that have arrived, after waiting up
  // to timeout_s for at least one.
  std::vector<std::vector<std::uint8_t>> take(double timeout_s);

 private:
  std::string topic_, shown_, type_name_;
  std::shared_ptr<TypeSet> types_;
  dds_entity_t topic_entity_ = 0, reader_ = 0, readcond_ = 0, waitset_ = 0;
};

}  // namespace dockline::introspection
