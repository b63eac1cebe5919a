// param list/get/set: a component's parameters over DDS (request/reply topics).
#include <unistd.h>

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <random>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"

namespace dockline::cli {

int cmd_param(Args a) {
  double timeout = a.number("--timeout", 5, 0.1, 600);
  a.no_more_options();
  auto& r = a.rest();
  if (r.size() < 2) throw Error("usage: dockline param list NODE | get NODE NAME | set NODE NAME VALUE");
  std::string op = r[0], node = r[1];
  if (!node.starts_with("/")) node = "/" + node;
  uint8_t code;
  if (op == "list" && r.size() == 2) code = dockline_msgs_msg_dds__ParamRequest__OP_LIST;
  else if (op == "get" && r.size() == 3) code = dockline_msgs_msg_dds__ParamRequest__OP_GET;
  else if (op == "set" && r.size() == 4) code = dockline_msgs_msg_dds__ParamRequest__OP_SET;
  else throw Error("usage: dockline param list NODE | get NODE NAME | set NODE NAME VALUE");
  init_runtime("param");

  std::mt19937_64 rng(std::random_device{}() ^ static_cast<uint64_t>(getpid()));
  const uint64_t id = rng();
  std::mutex m;
  std::condition_variable cv;
  std::shared_ptr<const topics::m::ParamReply> reply;
  Executor exec("param", Runtime::get().clock());
  Subscription<topics::m::ParamReply> sub(topics::kParamReply.name, topics::kParamReply.qos, exec,
                                          [&](const MsgPtr<topics::m::ParamReply>& p) {
                                            if (p->request_id != id) return;
                                            std::lock_guard lk(m);
                                            reply = p;
                                            cv.notify_all();
                                          });
  Publisher<topics::m::ParamRequest> pub(topics::kParamRequest.name, topics::kParamRequest.qos);
  exec.start_thread();
  // The request must reach the component's reader: wait until discovery matched us.
  if (!pub.wait_for_readers(1, timeout) || !sub.wait_for_writers(1, timeout)) {
    exec.stop();
    throw Error("no component answers parameter requests on this domain (is " + node + " running?)");
  }
  auto req = make_msg<topics::m::ParamRequest>();
  req->request_id = id;
  set_string(req->client, "dockline param (pid " + std::to_string(getpid()) + ")");
  set_string(req->node, node);
  req->op = code;
  set_string(req->name, r.size() > 2 ? r[2] : "");
  set_string(req->value, r.size() > 3 ? r[3] : "");
  // Readers of every component match; give late matches a moment by re-sending once.
  pub.publish(req);
  std::unique_lock lk(m);
  if (!cv.wait_for(lk, std::chrono::duration<double>(timeout / 2), [&] { return reply != nullptr; })) {
    lk.unlock();
    pub.publish(req);
    lk.lock();
    cv.wait_for(lk, std::chrono::duration<double>(timeout / 2), [&] { return reply != nullptr; });
  }
  auto rep = reply;
  lk.unlock();
  exec.stop();
  if (!rep) throw Error("no reply from " + node + " within " + fmt("%g", timeout) + " s");
  if (!rep->ok) {
    std::fprintf(stderr, "%s: %s\n", node.c_str(), get_string(rep->error).data());
    return 1;
  }
  for (auto& p : seq_view(rep->params)) {
    if (op == "get") {
      std::printf("%s\n", p.value);
      continue;
    }
    std::printf("%s: %s", p.name, p.value);
    if (op == "list") {
      std::string note = p.unit;
      if (*p.min || *p.max) note += std::string(note.empty() ? "" : " ") + "[" + p.min + ", " + p.max + "]";
      if (p.read_only) note += std::string(note.empty() ? "" : " ") + "read-only";
      if (*p.description) note += std::string(note.empty() ? "" : " - ") + p.description;
      if (!note.empty()) std::printf("   # %s", note.c_str());
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace dockline::cli
