#pragma once
// One spdlog logger per component; every record also goes out on /dockline/log
// so one terminal (`dockline log`) can follow every machine.
#include <spdlog/spdlog.h>
#include <memory>
#include <string>

namespace dockline {

// The logger named `name` (a node's full name, or a process name), created on
// first use with the console sink and the DDS sink. Level from $DOCKLINE_LOG_LEVEL.
std::shared_ptr<spdlog::logger> get_logger(const std::string& name);
// Stops DDS forwarding (before the runtime goes away).
void disable_dds_logging();

}  // namespace dockline
