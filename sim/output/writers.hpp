#pragma once
// Output files of a run: RINEX 3.04 observation files written in chunks (the header is fixed by
// ObsHeader::obs_types and time_first_obs, so chunks formatted by rinex::format_obs share it and
// only their epoch records are appended), the truth trajectory CSV (readable by
// solution::read_truth_file), the visibility CSV and the rover PCV table (CSV of
// antex::read_elevation_pcv_csv).
#include <cstdio>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/rinex/obs.hpp"
#include "sim/obs/observer.hpp"
#include "sim/route/route.hpp"

namespace ldrn::sim {

class RinexObsStream {
 public:
  RinexObsStream() = default;
  RinexObsStream(const RinexObsStream&) = delete;
  RinexObsStream& operator=(const RinexObsStream&) = delete;
  ~RinexObsStream();
  // header.obs_types and header.time_first_obs must be set.
  gnss::Status open(const std::string& path, const rinex::ObsHeader& header);
  gnss::Status write(const std::vector<gnss::ObsEpoch>& epochs);
  gnss::Status close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  rinex::ObsHeader h_;
  size_t header_len_ = 0;
};

// Observation types written for the simulated signals: G C1C L1C D1C S1C C2X L2X D2X S2X, ...
std::map<gnss::System, std::vector<std::string>> obs_types_for(const std::vector<SignalKind>& kinds);

// CSV header of the truth trajectory files.
inline constexpr const char* kTruthHeader =
    "gps_week,gps_tow_s,x_ecef_m,y_ecef_m,z_ecef_m,lat_deg,lon_deg,h_m,vx_ecef_mps,vy_ecef_mps,vz_ecef_mps,"
    "ve_mps,vn_mps,vu_mps";
gnss::Status write_truth_csv(const std::string& path, const Route& route, const GeometryModel& geo,
                             const gnss::GpsTime& t0, double rate_hz, double duration_s);

class VisibilityCsv {
 public:
  VisibilityCsv(const VisibilityCsv&) = delete;
  VisibilityCsv& operator=(const VisibilityCsv&) = delete;
  VisibilityCsv() = default;
  ~VisibilityCsv();
  gnss::Status open(const std::string& path);
  void write(const std::string& receiver, const std::vector<VisibilityRow>& rows);
  gnss::Status close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

std::string to_string(PathState s);  // "los", "reflected", "blocked"

gnss::Status write_text_file(const std::string& path, const std::string& text);
// el_deg,l1_m,l2_m table of the simulated rover patch antenna (0..90 deg, 5 deg steps).
std::string rover_pcv_csv(const AntennaOptions& a);

}  // namespace ldrn::sim
