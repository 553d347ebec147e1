#pragma once
// HTTP status page and JSON API (cpp-httplib), on its own thread:
//   GET /             HTML table of stations, rovers, archive and rejection counters
//   GET /api/status   the same as JSON (schema in ldrn_server/app/server_node.cpp status_json)
//   GET /api/stations only the "stations" array
// The node publishes a fresh JSON snapshot with set_status(); handlers never touch node state.
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/gnss/result.hpp"

namespace httplib {
class Server;
}

namespace ldrn::server {

class StatusHttp {
 public:
  StatusHttp();
  ~StatusHttp();
  // Binds (port 0 = any free port) and starts serving. Errors: the port cannot be bound.
  gnss::Result<int> start(const std::string& bind, int port);
  void stop();
  void set_status(std::string json);

 private:
  std::string status() const;
  std::unique_ptr<httplib::Server> svr_;
  std::thread thread_;
  mutable std::mutex mu_;
  std::string json_ = "{}";
};

}  // namespace ldrn::server
