#include "apps/daemon/control_server.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <stdexcept>
#include <thread>

#include "drivers/arm.h"

namespace laserbt::daemon {

namespace {

using nlohmann::json;

json observationJson(const DaemonStatus& s) {
  const auto& o = s.observation;
  json spot = nullptr;
  if (o.present) {
    spot = {{"pixel", {o.pixel.x(), o.pixel.y()}},
            {"point", {o.point.x(), o.point.y(), o.point.z()}},
            {"confidence", o.confidence}};
  }
  const char* status = "no_spot";
  switch (o.status) {
    case perception::SpotStatus::kPresent:
      status = "present";
      break;
    case perception::SpotStatus::kNoSpot:
      status = "no_spot";
      break;
    case perception::SpotStatus::kNoDepth:
      status = "no_depth";
      break;
    case perception::SpotStatus::kStale:
      status = "stale";
      break;
  }
  return {{"frames", s.frames},
          {"rejected_frames", s.rejected_frames},
          {"sequence", o.sequence},
          {"stamp_ns", o.stamp.count()},
          {"age_s", s.frame_age ? json(toSeconds(*s.frame_age)) : json(nullptr)},
          {"status", status},
          {"retractions", o.retractions},
          {"spot", spot}};
}

void reply(httplib::Response& res, int code, const json& body) {
  res.status = code;
  res.set_content(body.dump(), "application/json");
}

void replyAction(httplib::Response& res, const ActionResult& r, int fail_code) {
  json body = {{"ok", r.ok}, {"message", r.message}};
  if (!r.diagnostics.empty()) body["diagnostics"] = r.diagnostics;
  reply(res, r.ok ? 200 : fail_code, body);
}

}  // namespace

std::string statusToJson(const DaemonStatus& s) {
  json nodes = json::array();
  for (const auto& n : s.nodes) {
    nodes.push_back({{"path", n.path}, {"id", n.id}, {"status", bt::toString(n.status)}});
  }
  json errors = json::array();
  for (const auto& e : s.errors) {
    errors.push_back(
        {{"t_s", toSeconds(e.time)}, {"kind", e.kind}, {"node", e.node}, {"message", e.message}});
  }
  json gripper = nullptr;
  if (s.gripper) {
    gripper = {{"position", s.gripper->position},
               {"effort", s.gripper->effort},
               {"holding", s.gripper->holding}};
  }
  json body = {
      {"mode", toString(s.mode)},
      {"tree",
       {{"id", s.tree_id},
        {"file", s.tree_file.string()},
        {"status", bt::toString(s.tree_status)},
        {"last_result", s.last_result ? json(bt::toString(*s.last_result)) : json(nullptr)},
        {"ticks", s.ticks},
        {"nodes", nodes}}},
      {"camera", observationJson(s)},
      {"arm",
       {{"activity", s.arm_activity},
        {"fault", s.arm_fault.empty() ? json(nullptr) : json(s.arm_fault)},
        {"names", s.joints.names},
        {"position", s.joints.position},
        {"velocity", s.joints.velocity},
        {"stamp_ns", s.joints.stamp.count()}}},
      {"gripper", gripper},
      {"command", s.command ? json({{"joint_velocity", *s.command}}) : json(nullptr)},
      {"errors", errors},
      {"reload", {{"ok", s.last_reload_ok}, {"diagnostics", s.last_reload_diagnostics}}},
      {"layout_version", s.layout_version},
      {"active", s.active.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.active)},
      {"latency_ms",
       {{"samples", s.latency.samples},
        {"last", s.latency.last_ms},
        {"mean", s.latency.mean_ms},
        {"max", s.latency.max_ms}}},
      {"recording", s.recording
                        ? json({{"dir", s.recording->dir.string()},
                                {"frames", s.recording->frames},
                                {"dropped", s.recording->dropped},
                                {"limit_reached", s.recording->limit_reached},
                                {"error", s.recording->error.empty() ? json(nullptr)
                                                                     : json(s.recording->error)}})
                        : json(nullptr)},
  };
  return body.dump();
}

struct ControlServer::Impl {
  Daemon& daemon;
  ApiConfig api;
  httplib::Server server;
  int port = 0;
  std::thread thread;

  Impl(Daemon& d, const ApiConfig& a) : daemon(d), api(a) {}

  void routes() {
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (api.token.empty()) return httplib::Server::HandlerResponse::Unhandled;
      if (req.get_header_value("Authorization") == "Bearer " + api.token) {
        return httplib::Server::HandlerResponse::Unhandled;
      }
      res.set_header("WWW-Authenticate", "Bearer");
      reply(res, 401, {{"ok", false}, {"message", "missing or wrong bearer token"}});
      return httplib::Server::HandlerResponse::Handled;
    });
    server.Get("/status", [this](const httplib::Request&, httplib::Response& res) {
      res.status = 200;
      res.set_content(statusToJson(daemon.status()), "application/json");
    });
    server.Get("/log", [this](const httplib::Request& req, httplib::Response& res) {
      std::size_t n = 200;
      if (req.has_param("n")) {
        try {
          n = static_cast<std::size_t>(std::stoul(req.get_param_value("n")));
        } catch (const std::exception&) {
          reply(res, 400, {{"ok", false}, {"message", "n must be a non-negative integer"}});
          return;
        }
      }
      reply(res, 200, {{"lines", daemon.logger().recent(n)}});
    });
    auto action = [this](const char* path, ActionResult (Daemon::*fn)(), int fail_code) {
      server.Post(path, [this, fn, fail_code](const httplib::Request&, httplib::Response& res) {
        replyAction(res, (daemon.*fn)(), fail_code);
      });
    };
    action("/start", &Daemon::start, 409);
    action("/stop", &Daemon::stop, 409);
    action("/halt", &Daemon::halt, 409);
    action("/estop", &Daemon::estop, 409);
    action("/reset", &Daemon::reset, 409);
    server.Post("/tree", [this](const httplib::Request& req, httplib::Response& res) {
      std::string path;
      if (req.has_param("path")) path = req.get_param_value("path");
      const auto first = req.body.find_first_not_of(" \t\r\n");
      if (path.empty() && first != std::string::npos && req.body[first] == '{') {
        try {
          const json body = json::parse(req.body);
          path = body.at("path").get<std::string>();
        } catch (const std::exception& e) {
          reply(res, 400,
                {{"ok", false},
                 {"message", std::string("body must be tree XML or "
                                         "{\"path\": \"FILE\"}: ") +
                                 e.what()}});
          return;
        }
      }
      if (path.empty() && first == std::string::npos) {
        reply(res, 400, {{"ok", false}, {"message", "empty body: send tree XML or a path"}});
        return;
      }
      const ActionResult r =
          path.empty() ? daemon.loadTreeText(req.body, "<api>") : daemon.loadTreeFile(path);
      replyAction(res, r, 400);
    });
  }
};

ControlServer::ControlServer(Daemon& daemon, const ApiConfig& api)
    : impl_(std::make_unique<Impl>(daemon, api)) {
  checkApiSecurity(api);
  Impl& s = *impl_;
  s.routes();
  // cpp-httplib sets SO_REUSEPORT by default, which would let a second daemon share the port
  // silently; SO_REUSEADDR alone still allows a quick restart.
  s.server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  s.server.set_read_timeout(2, 0);
  s.server.set_write_timeout(2, 0);
  if (api.port == 0) {
    s.port = s.server.bind_to_any_port(api.host);
  } else {
    s.port = s.server.bind_to_port(api.host, api.port) ? api.port : -1;
  }
  if (s.port <= 0) {
    throw std::runtime_error("cannot listen on " + api.host + ":" + std::to_string(api.port));
  }
  s.thread = std::thread([&s] { s.server.listen_after_bind(); });
  // stop() is a no-op before the listen loop runs, so wait for it (bounded) to make the
  // destructor's stop() certain to end the thread.
  for (int i = 0; i < 2000 && !s.server.is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  daemon.logger().info("control API listening on " + api.host + ":" + std::to_string(s.port) +
                       (api.token.empty() ? "" : " (bearer token required)"));
}

ControlServer::~ControlServer() {
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int ControlServer::port() const { return impl_->port; }
const std::string& ControlServer::host() const { return impl_->api.host; }

}  // namespace laserbt::daemon
