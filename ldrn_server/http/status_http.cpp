#include "ldrn_server/http/status_http.hpp"

#include <httplib.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace ldrn::server {

namespace {

std::string html_page(const std::string& json_text) {
  const auto j = nlohmann::json::parse(json_text, nullptr, false);
  std::string h = "<!doctype html><html><head><meta charset=utf-8><meta http-equiv=refresh content=2>"
                  "<title>LDRN server</title><style>body{font-family:sans-serif}td,th{padding:2px 8px;"
                  "border-bottom:1px solid #ccc}</style></head><body><h1>LDRN server</h1>";
  if (j.is_discarded()) return h + "<p>no status</p></body></html>";
  h += fmt::format("<p>network time {} &middot; age of data {} ms &middot; archive {} bytes, {} epochs</p>",
                   j.value("network_time", ""), j.value("age_of_data_ms", 0),
                   j["archive"].value("size_bytes", 0), j["archive"].value("epochs", 0));
  h += "<h2>Stations</h2><table><tr><th>id</th><th>last epoch</th><th>rate Hz</th><th>latency ms</th>"
       "<th>sats</th><th>signals</th><th>epochs</th><th>seq gaps</th><th>live</th><th>health</th><th>heartbeat</th></tr>";
  const auto esc = [](const std::string& x) {
    std::string o;
    for (char c : x) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
    return o;
  };
  for (const auto& s : j["stations"])
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:.2f}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "<td>{}</td><td>{}</td></tr>",
                     s.value("id", ""), s.value("last_epoch", ""), s.value("rate_hz", 0.0), s.value("latency_ms", 0.0),
                     s.value("satellites", 0), s.value("signals", 0), s.value("epochs", 0), s.value("seq_gaps", 0),
                     s.value("live", false) ? "yes" : "no", esc(s.value("health", "")), esc(s.value("heartbeat", "")));
  h += "</table><h2>Rovers</h2><table><tr><th>id</th><th>station</th><th>last fix</th><th>age s</th><th>connected</th></tr>";
  for (const auto& r : j["rovers"])
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.3f}</td><td>{}</td></tr>", r.value("id", ""),
                     r.value("station", ""), r.value("fix", ""), r.value("age_of_data_s", 0.0),
                     r.value("connected", false) ? "yes" : "no");
  if (const auto a = j.find("archive"); a != j.end() && a->is_object()) {
    h += "</table><h2>Archive</h2><table>";
    for (const auto& [k, v] : a->items()) h += fmt::format("<tr><td>{}</td><td>{}</td></tr>", k, v.dump());
  }
  if (const auto f = j.find("bit_fusion"); f != j.end() && f->is_object()) {
    h += "</table><h2>Bit fusion (majority vote)</h2><table><tr><th>streams</th><th>voted</th><th>from station "
         "streams</th><th>symbols</th><th>disagreeing</th><th>ties</th><th>outvoted (station: symbols)</th></tr>";
    for (const auto& [kind, v] : f->items()) {
      std::string out;
      const auto ov = v.find("outvoted_symbols_by_station");
      if (ov != v.end() && ov->is_object())
        for (auto it = ov->begin(); it != ov->end(); ++it)
          if (it->is_number() && it->get<double>() > 0) out += fmt::format("{}{}: {}", out.empty() ? "" : ", ", it.key(), it->dump());
      h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>", kind,
                       v.value("fused_streams", 0), v.value("input_streams", 0), v.value("symbols", 0),
                       v.value("disagreeing_symbols", 0), v.value("tied_symbols", 0), out.empty() ? "none" : out);
    }
  }
  h += "</table><h2>Rejected samples</h2><table>";
  for (const auto& [k, v] : j["rejected"].items()) h += fmt::format("<tr><td>{}</td><td>{}</td></tr>", k, v.dump());
  return h + "</table></body></html>";
}

}  // namespace

StatusHttp::StatusHttp() : svr_(std::make_unique<httplib::Server>()) {
  svr_->Get("/api/status", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(status(), "application/json");
  });
  svr_->Get("/api/stations", [this](const httplib::Request&, httplib::Response& res) {
    const auto j = nlohmann::json::parse(status(), nullptr, false);
    res.set_content(j.is_discarded() ? "[]" : j["stations"].dump(), "application/json");
  });
  svr_->Get("/", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(html_page(status()), "text/html");
  });
}

StatusHttp::~StatusHttp() { stop(); }

gnss::Result<int> StatusHttp::start(const std::string& bind, int port) {
  int p = port;
  if (port == 0) {
    p = svr_->bind_to_any_port(bind);
    if (p <= 0) return gnss::Error{"http", fmt::format("cannot bind {}:any", bind)};
  } else if (!svr_->bind_to_port(bind, port)) {
    return gnss::Error{"http", fmt::format("cannot bind {}:{} (in use?)", bind, port)};
  }
  thread_ = std::thread([this] { svr_->listen_after_bind(); });
  return p;
}

void StatusHttp::stop() {
  if (thread_.joinable()) {
    svr_->stop();
    thread_.join();
  }
}

void StatusHttp::set_status(std::string json) {
  std::lock_guard<std::mutex> l(mu_);
  json_ = std::move(json);
}

std::string StatusHttp::status() const {
  std::lock_guard<std::mutex> l(mu_);
  return json_;
}

}  // namespace ldrn::server
