#include "sim/output/writers.hpp"

#include <cmath>

#include <fmt/format.h>

#include "common/gnss/constants.hpp"

namespace ldrn::sim {

std::string to_string(PathState s) {
  switch (s) {
    case PathState::kLineOfSight: return "los";
    case PathState::kReflectedOnly: return "reflected";
    case PathState::kBlocked: return "blocked";
  }
  return "?";
}

RinexObsStream::~RinexObsStream() {
  if (f_) std::fclose(f_);
}

gnss::Status RinexObsStream::open(const std::string& path, const rinex::ObsHeader& header) {
  path_ = path;
  h_ = header;
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) return gnss::Error{path, "cannot open file for writing"};
  const std::string head = rinex::format_obs(h_, {});
  header_len_ = head.size();
  if (std::fwrite(head.data(), 1, head.size(), f_) != head.size()) return gnss::Error{path, "write failed"};
  return gnss::Status::success();
}

gnss::Status RinexObsStream::write(const std::vector<gnss::ObsEpoch>& epochs) {
  if (!f_) return gnss::Error{path_, "not open"};
  if (epochs.empty()) return gnss::Status::success();
  const std::string s = rinex::format_obs(h_, epochs);
  if (s.size() < header_len_) return gnss::Error{path_, "internal: chunk shorter than the header"};
  const size_t n = s.size() - header_len_;
  if (std::fwrite(s.data() + header_len_, 1, n, f_) != n) return gnss::Error{path_, "write failed"};
  return gnss::Status::success();
}

gnss::Status RinexObsStream::close() {
  if (!f_) return gnss::Status::success();
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (rc != 0) return gnss::Error{path_, "close failed"};
  return gnss::Status::success();
}

std::map<gnss::System, std::vector<std::string>> obs_types_for(const std::vector<SignalKind>& kinds) {
  std::map<gnss::System, std::vector<std::string>> m;
  auto add = [&](gnss::System s, const std::string& code) {
    for (char k : {'C', 'L', 'D', 'S'}) m[s].push_back(std::string(1, k) + code);
  };
  for (auto k : {SignalKind::kGpsL1CA, SignalKind::kGpsL2C, SignalKind::kGalE1, SignalKind::kSbasL1}) {
    if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) continue;
    switch (k) {
      case SignalKind::kGpsL1CA: add(gnss::System::Gps, "1C"); break;
      case SignalKind::kGpsL2C: add(gnss::System::Gps, "2X"); break;
      case SignalKind::kGalE1: add(gnss::System::Galileo, "1X"); break;
      case SignalKind::kSbasL1: add(gnss::System::Sbas, "1C"); break;
    }
  }
  return m;
}

gnss::Status write_truth_csv(const std::string& path, const Route& route, const GeometryModel& geo,
                             const gnss::GpsTime& t0, double rate_hz, double duration_s) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return gnss::Error{path, "cannot open file for writing"};
  std::string buf = std::string(kTruthHeader) + "\n";
  const long n = static_cast<long>(std::floor(duration_s * rate_hz + 1e-9)) + 1;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const RouteState st = route.at(t);
    const gnss::Vec3 r = geo.ecef_from_enu(st.p_enu_m);
    const gnss::Vec3 v = geo.ecef_vel_from_enu(st.v_enu_mps);
    const gnss::Geodetic g = gnss::geodetic_from_ecef(r);
    const gnss::GpsTime tt = t0 + t;
    fmt::format_to(std::back_inserter(buf), "{},{:.4f},{:.4f},{:.4f},{:.4f},{:.9f},{:.9f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
                   tt.week(), tt.tow_s(), r.x(), r.y(), r.z(), g.lat_rad * gnss::kRadToDeg, g.lon_rad * gnss::kRadToDeg,
                   g.h_m, v.x(), v.y(), v.z(), st.v_enu_mps.x(), st.v_enu_mps.y(), st.v_enu_mps.z());
    if (buf.size() > (1u << 20)) {
      std::fwrite(buf.data(), 1, buf.size(), f);
      buf.clear();
    }
  }
  const bool ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  if (std::fclose(f) != 0 || !ok) return gnss::Error{path, "write failed"};
  return gnss::Status::success();
}

VisibilityCsv::~VisibilityCsv() {
  if (f_) std::fclose(f_);
}

gnss::Status VisibilityCsv::open(const std::string& path) {
  path_ = path;
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) return gnss::Error{path, "cannot open file for writing"};
  std::fputs("gps_week,gps_tow_s,receiver,sat,signal,state,cn0_dbhz,el_deg,az_deg,tracked\n", f_);
  return gnss::Status::success();
}

void VisibilityCsv::write(const std::string& receiver, const std::vector<VisibilityRow>& rows) {
  if (!f_) return;
  std::string buf;
  for (const auto& r : rows)
    fmt::format_to(std::back_inserter(buf), "{},{:.3f},{},{},{},{},{:.2f},{:.2f},{:.2f},{}\n", r.t.week(), r.t.tow_s(),
                   receiver, r.sat.to_string(), r.sig.code(), to_string(r.state), r.cn0_dbhz, r.el_rad * gnss::kRadToDeg,
                   r.az_rad * gnss::kRadToDeg, r.tracked ? 1 : 0);
  std::fwrite(buf.data(), 1, buf.size(), f_);
}

gnss::Status VisibilityCsv::close() {
  if (!f_) return gnss::Status::success();
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (rc != 0) return gnss::Error{path_, "close failed"};
  return gnss::Status::success();
}

gnss::Status write_text_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return gnss::Error{path, "cannot open file for writing"};
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) return gnss::Error{path, "write failed"};
  return gnss::Status::success();
}

std::string rover_pcv_csv(const AntennaOptions& a) {
  std::string s = "# simulated rover patch antenna: pcv(el) = pcv0 (1 - sin el)^2, added to the range\nel_deg,l1_m,l2_m\n";
  for (int el = 0; el <= 90; el += 5) {
    const double e = el * gnss::kDegToRad;
    s += fmt::format("{},{:.5f},{:.5f}\n", el, rover_pcv_m(e, a.rover_pcv_l1_m), rover_pcv_m(e, a.rover_pcv_l2_m));
  }
  return s;
}

}  // namespace ldrn::sim
