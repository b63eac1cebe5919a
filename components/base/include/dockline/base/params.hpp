#pragma once
// Parameters: declared by a component with type, range, unit and description;
// values from YAML parameter files (`<node>: ros__parameters: {...}`, `/**`
// wildcard), launch overrides and, at run time, `dockline param set`.
#include <yaml-cpp/yaml.h>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace dockline {

enum class ParamType { Bool, Int, Double, String, DoubleArray, IntArray, StringArray };
using ParamValue = std::variant<bool, int64_t, double, std::string, std::vector<double>, std::vector<int64_t>,
                                std::vector<std::string>>;

const char* param_type_name(ParamType t);
ParamType param_type_of(const ParamValue& v);
std::string to_yaml_text(const ParamValue& v);
struct ParamSpec;
// A range bound as YAML in the parameter's own type ("0" for an int, "0.5" for a double).
std::string bound_text(const ParamSpec& s, double b);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  std::optional<ParamValue> default_value;  // none: required (safety limits have no silent defaults)
  std::optional<double> min, max;           // numeric (and each element of numeric arrays)
  std::vector<std::string> choices;         // strings: allowed values (empty: any)
  std::string unit;
  std::string description;
  bool read_only = false;                   // only settable at start
};

// A component's parameter declarations, built fluently:
//   ParamSchema().add_double("rate", 10.0, "Hz", "ping rate").range(0.1, 40)
class ParamSchema {
 public:
  ParamSchema& add(ParamSpec s);
  ParamSchema& add_bool(const std::string& n, std::optional<bool> def, const std::string& doc);
  ParamSchema& add_int(const std::string& n, std::optional<int64_t> def, const std::string& unit, const std::string& doc);
  ParamSchema& add_double(const std::string& n, std::optional<double> def, const std::string& unit, const std::string& doc);
  ParamSchema& add_string(const std::string& n, std::optional<std::string> def, const std::string& doc);
  ParamSchema& add_doubles(const std::string& n, std::optional<std::vector<double>> def, const std::string& unit,
                           const std::string& doc);
  ParamSchema& add_strings(const std::string& n, std::optional<std::vector<std::string>> def, const std::string& doc);
  // Modifiers of the last declared parameter.
  ParamSchema& range(std::optional<double> lo, std::optional<double> hi);
  ParamSchema& choices(std::vector<std::string> c);
  ParamSchema& read_only();

  const ParamSpec* find(const std::string& name) const;
  const std::vector<ParamSpec>& specs() const { return specs_; }

 private:
  std::vector<ParamSpec> specs_;
};

// Where a value came from, for error messages: "config/x.yaml:12" or "command line".
struct ParamAssignment {
  std::string name;
  YAML::Node value;
  std::string where;
};

// Converts a YAML value to the declared type and checks range and choices.
// Returns the value, or sets *error to what is wrong (without location).
std::optional<ParamValue> convert_param(const ParamSpec& spec, const YAML::Node& v, std::string* error);
std::optional<std::string> check_param(const ParamSpec& spec, const ParamValue& v);
// Parses `text` as YAML and converts it (runtime `param set`).
std::optional<ParamValue> parse_param(const ParamSpec& spec, const std::string& text, std::string* error);

// Reads the assignments for node `fqn` ("/ns/name") from a parameter file.
// Sections apply in file order: `/**`, then `name`, `ns/name` or `/ns/name`.
// Nested maps under ros__parameters flatten to dotted names ("a.b").
// Throws Error("file:line: ...") on malformed files.
std::vector<ParamAssignment> load_param_file(const std::string& path, const std::string& fqn);
// Flattens an inline map (launch `params:`) into assignments.
std::vector<ParamAssignment> flatten_params(const YAML::Node& map, const std::string& file);

// Validates assignments against a schema: every unknown key, wrong type, value out
// of range and missing required parameter becomes one error line "where: node: key: what".
std::vector<std::string> validate_params(const ParamSchema& schema, const std::vector<ParamAssignment>& a,
                                         const std::string& node);

// The values of one component, thread-safe, changeable at run time.
class Params {
 public:
  // Throws Error listing every problem (validate_params) if any.
  Params(const ParamSchema& schema, const std::vector<ParamAssignment>& a, const std::string& node);

  template <class T>
  T get(const std::string& name) const {
    std::lock_guard lk(m_);
    auto it = values_.find(name);
    if (it == values_.end()) throw_missing(name);
    if constexpr (std::is_same_v<T, double>) {
      if (auto* i = std::get_if<int64_t>(&it->second)) return static_cast<double>(*i);
    }
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      return static_cast<T>(std::get<int64_t>(it->second));
    } else {
      return std::get<T>(it->second);
    }
  }
  ParamValue value(const std::string& name) const;
  const ParamSchema& schema() const { return schema_; }
  // Sets at run time: checks type, range, read-only, then the validator. Returns
  // an error text, or nullopt on success (and stores the value). A validator that
  // throws refuses the change with the exception's text.
  using Validator = std::function<std::optional<std::string>(const std::string& name, const ParamValue& v)>;
  std::optional<std::string> set(const std::string& name, const std::string& yaml_text, ParamValue* old_value);
  void set_validator(Validator v);
  // Puts back the value a set() replaced (the component's on_param_changed hook refused it).
  void restore(const std::string& name, const ParamValue& old_value);

 private:
  [[noreturn]] void throw_missing(const std::string& name) const;
  ParamSchema schema_;
  std::string node_;
  mutable std::mutex m_;
  std::map<std::string, ParamValue> values_;
  Validator validator_;
};

}  // namespace dockline
