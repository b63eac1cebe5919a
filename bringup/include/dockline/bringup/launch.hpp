#pragma once
// YAML launch files: parsed, substituted and validated as a whole before
// anything starts. The format is documented in bringup/README.md.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dockline/core/component.hpp"

namespace dockline::bringup {

struct Readiness {
  enum class Kind { Started, Active, Topic } kind = Kind::Started;
  std::string topic;  // Kind::Topic: absolute ROS name
};

struct Dependency {
  std::string process;
  std::optional<Readiness> ready;  // none: the dependency's own `ready`
  double timeout_s = 30.0;
  std::string where;
};

struct ProcessSpec {
  enum class Kind { Container, Executable } kind = Kind::Container;
  std::string name;
  std::string where;                          // file:line of its definition
  std::vector<std::string> cmd;               // executable
  std::vector<ComponentConfig> components;    // container
  std::vector<std::string> component_where;
  std::map<std::string, std::string> env;     // on top of the launch environment
  std::optional<int> domain_id;
  bool sim_time = false;
  bool respawn = false;
  double respawn_delay_s = 1.0;
  double respawn_max_delay_s = 30.0;
  int respawn_max = -1;                       // -1: unlimited
  bool required = false;                      // its exit shuts the launch down
  double shutdown_timeout_s = 5.0;
  Readiness ready;                            // how dependants know it is ready
  std::vector<Dependency> depends_on;
};

struct LaunchPlan {
  std::string file;
  std::map<std::string, std::string> args;
  std::map<std::string, std::string> env;     // from `env` actions, applied to every process
  std::vector<ProcessSpec> processes;
};

// Thrown with every problem found, one "file:line: what is wrong" per line.
class LaunchError : public Error {
 public:
  explicit LaunchError(std::vector<std::string> errs);
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::vector<std::string> errors_;
};

struct LoadOptions {
  std::map<std::string, std::string> args;  // name:=value from the command line
  bool check_components = true;             // look up types and validate parameters
};

LaunchPlan load_launch(const std::string& path, const LoadOptions& opts = {});

// Where dockline's own files are ($(find dockline)): $DOCKLINE_SHARE, else the
// source tree the executable was built from.
std::string share_dir();

// Writes / reads the spec a container process gets (YAML).
std::string container_spec_yaml(const ProcessSpec& p);
struct ContainerSpec {
  std::string name;
  std::optional<int> domain_id;
  bool sim_time = false;
  std::vector<ComponentConfig> components;
};
ContainerSpec load_container_spec(const std::string& path);

}  // namespace dockline::bringup
