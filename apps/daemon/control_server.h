#pragma once
// The daemon's control API: HTTP/JSON on cpp-httplib (endpoints in apps/daemon/README.md).
// Serves on its own threads; the daemon must outlive it.

#include <memory>
#include <string>

#include "apps/daemon/config.h"
#include "apps/daemon/daemon.h"

namespace laserbt::daemon {

class ControlServer {
 public:
  /// Binds to api.host:api.port (port 0: any free port) and starts serving. Throws
  /// std::invalid_argument for a non-loopback host without a token and std::runtime_error
  /// "cannot listen on HOST:PORT" when the address cannot be bound.
  ControlServer(Daemon& daemon, const ApiConfig& api);
  /// Stops serving and joins the server thread.
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  int port() const;  ///< the bound port
  const std::string& host() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The JSON body of GET /status, as text (also for tools and tests).
std::string statusToJson(const DaemonStatus& status);

}  // namespace laserbt::daemon
