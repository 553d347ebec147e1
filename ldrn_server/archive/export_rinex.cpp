#include "ldrn_server/archive/export_rinex.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <optional>
#include <map>
#include <set>

#include "common/rinex/obs.hpp"

namespace ldrn::server {

namespace {

// Per system, the obs codes of the signals present: C, L, D, S of each signal in signal order.
std::map<gnss::System, std::vector<std::string>> obs_types_of(const std::map<gnss::Signal, std::array<bool, 4>>& seen) {
  std::map<gnss::System, std::vector<std::string>> out;
  for (const auto& [sig, kinds] : seen)
    for (size_t k = 0; k < 4; ++k)
      if (kinds[k]) out[sig.sys].push_back(std::string{"CLDS"[k], sig.band, sig.attr});
  return out;
}

}  // namespace

gnss::Result<ExportReport> export_rinex(const Archive& ar, const ExportOptions& opt) {
  const std::string where = fmt::format("export {}", opt.station);
  std::map<gnss::Signal, std::array<bool, 4>> seen;
  ExportReport rep;
  std::optional<gnss::GpsTime> first;
  std::optional<double> interval_s;
  std::optional<gnss::GpsTime> prev;
  auto st = ar.read_station_epochs(opt.station, opt.from_gps_ns, opt.to_gps_ns, [&](proto::ObservationMsg&& m) {
    if (!first) first = m.epoch.time;
    if (prev) {
      const double dt = m.epoch.time - *prev;
      if (!interval_s || dt < *interval_s) interval_s = dt;
    }
    prev = m.epoch.time;
    for (const auto& s : m.epoch.sats)
      for (const auto& o : s.signals) {
        auto& k = seen[o.sig];
        k[0] = k[0] || o.pseudorange_m.has_value();
        k[1] = k[1] || o.carrier_cyc.has_value();
        k[2] = k[2] || o.doppler_hz.has_value();
        k[3] = k[3] || o.cn0_dbhz.has_value();
      }
    return true;
  });
  if (!st) return st.error();
  if (!first) return gnss::Error{where, "no archived epoch of this station in the window"};

  rinex::ObsHeader h;
  h.program = "ldrn_server export";
  h.marker_name = opt.station;
  h.obs_types = obs_types_of(seen);
  h.time_first_obs = first;
  if (interval_s && *interval_s > 0) h.interval_s = *interval_s;
  h.comments.push_back("LDRN archive export (archive schema 2)");
  if (auto stations = ar.read_stations()) {
    for (const auto& s : *stations)
      if (s.station_id == opt.station) {
        h.approx_position_ecef_m = s.arp_ecef_m;
        h.receiver_type = s.receiver_type;
        h.antenna_type = s.antenna_type;
        if (!s.name.empty()) h.comments.push_back("station name: " + s.name);
      }
  }
  std::ofstream f(opt.out_path, std::ios::binary | std::ios::trunc);
  if (!f) return gnss::Error{opt.out_path, "cannot open file for writing"};
  std::vector<gnss::ObsEpoch> chunk;
  bool header_written = false;
  auto flush = [&] {
    std::string text = rinex::format_obs(h, chunk);
    if (header_written) {  // the header once; later chunks from the first epoch line on
      const auto eoh = text.find("END OF HEADER");
      const auto nl = eoh == std::string::npos ? std::string::npos : text.find('\n', eoh);
      text.erase(0, nl == std::string::npos ? text.size() : nl + 1);
    }
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    header_written = true;
    chunk.clear();
  };
  st = ar.read_station_epochs(opt.station, opt.from_gps_ns, opt.to_gps_ns, [&](proto::ObservationMsg&& m) {
    ++rep.epochs;
    for (const auto& s : m.epoch.sats) rep.signals += static_cast<int64_t>(s.signals.size());
    chunk.push_back(std::move(m.epoch));
    if (chunk.size() >= std::max<size_t>(1, opt.chunk_epochs)) flush();
    return true;
  });
  if (!st) return st.error();
  if (!chunk.empty() || !header_written) flush();
  f.close();
  if (!f) return gnss::Error{opt.out_path, "write failed"};
  return rep;
}

}  // namespace ldrn::server
