#include <map>
#include <mutex>

#include "dockline/base/params.hpp"
#include "dockline/sonar_driver/sonar_backend.hpp"

namespace dockline::sonar_driver {

namespace {
struct Table {
  std::mutex m;
  std::map<std::string, SonarBackendInfo> infos;
};
Table& table() {
  static Table t;
  return t;
}
}  // namespace

bool SonarBackends::add(SonarBackendInfo info) {
  auto& t = table();
  std::lock_guard lk(t.m);
  return t.infos.emplace(info.name, std::move(info)).second;
}

const SonarBackendInfo* SonarBackends::find(const std::string& name) {
  auto& t = table();
  std::lock_guard lk(t.m);
  auto it = t.infos.find(name);
  return it == t.infos.end() ? nullptr : &it->second;
}

std::vector<std::string> SonarBackends::names() {
  auto& t = table();
  std::lock_guard lk(t.m);
  std::vector<std::string> out;
  for (auto& [k, v] : t.infos) out.push_back(k);
  return out;
}

void SonarBackends::declare_all(ParamSchema& s) {
  std::vector<std::function<void(ParamSchema&)>> fns;
  {
    auto& t = table();
    std::lock_guard lk(t.m);
    for (auto& [k, v] : t.infos)
      if (v.declare) fns.push_back(v.declare);
  }
  for (auto& f : fns) f(s);
}

}  // namespace dockline::sonar_driver
