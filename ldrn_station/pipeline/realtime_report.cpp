#include "ldrn_station/pipeline/realtime_report.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace ldrn::station {

namespace {

// A figure in at most 5 characters ("-" when absent; clamped to ±9999).
std::string figure(const std::optional<double>& v) {
  if (!v) return "-";
  const double x = std::clamp(*v, -9999.0, 9999.0);
  return std::abs(x) < 100 ? fmt::format("{:.1f}", x) : fmt::format("{:.0f}", x);
}

// A count in at most 5 characters: 1234, 1234k, 1234M.
std::string count(int64_t n) {
  if (n < 10'000) return fmt::format("{}", n);
  if (n < 10'000'000) return fmt::format("{}k", n / 1000);
  return fmt::format("{}M", std::min<int64_t>(n / 1'000'000, 9999));
}

}  // namespace

std::string realtime_detail(const source::RealtimeStatus& s) {
  std::string d = fmt::format("rt: lat {}/{}/{} ms, x{}, ovr {}, shed {}s {}ch", figure(s.latency_ms_p50), figure(s.latency_ms_p99),
                              figure(s.latency_ms_max), figure(s.processing_rtf), count(s.overruns),
                              count(s.search_rounds_skipped), count(s.channels_released));
  if (s.channel_cap) d += fmt::format(", cap {}", std::clamp(*s.channel_cap, 0, 999));
  if (s.searches_paused) d += ", paused";
  return d;
}

bool realtime_degraded(const source::RealtimeStatus& s, int64_t overruns_at_last_heartbeat) {
  return s.channel_cap.has_value() || s.overruns > overruns_at_last_heartbeat;
}

}  // namespace ldrn::station
