#pragma once
// Domain-side network messages (DESIGN §1). These are plain C++ values; proto/convert.hpp maps
// them to and from the IDL types of proto/idl/ldrn_v1.idl (and ldrn_v2.idl for observations)
// with validation. Absent values are
// std::optional, never NaN. Identifiers are 1-31 characters of [A-Za-z0-9_.-].
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/ids.hpp"
#include "common/gnss/observation.hpp"
#include "common/gnss/time.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/nav/symbol_stream.hpp"

namespace ldrn::proto {

// StationInfo.proto_version: the version of the StationInfo type itself (ldrn_v1), which every
// node accepts; it does not say which observation topic version a station writes (a new station
// writes ldrn_v2_observation, an older one ldrn_v1_observation; the server reads both), so it
// stays 1 and older servers keep accepting new stations' StationInfo.
inline constexpr uint32_t kProtoVersion = 1;
inline constexpr size_t kMaxIdChars = 31;       // char[32] on the wire, NUL-terminated
inline constexpr size_t kMaxNameChars = 63;
inline constexpr size_t kMaxSignalsPerEpoch = 512;
inline constexpr size_t kMaxStationSignals = 64;
inline constexpr size_t kMaxBitOctets = 4096;
inline constexpr size_t kMaxBitSources = 32;
inline constexpr size_t kMaxCandidates = 16;
inline constexpr size_t kMaxDetailChars = 127;

enum class SourceKind { kStation, kRover, kServer };
std::string to_string(SourceKind k);

struct StationInfoMsg {
  std::string station_id;
  std::string name;
  gnss::Vec3 arp_ecef_m{0, 0, 0};  // antenna reference point, WGS-84 ECEF
  std::string antenna_type;        // IGS antenna+radome name (ANTEX), <= 31 chars
  std::string receiver_type;
  std::vector<gnss::Signal> signals;
  uint32_t proto_version = kProtoVersion;
};

struct ObservationMsg {
  std::string source_id;
  SourceKind kind = SourceKind::kStation;
  uint32_t seq = 0;             // per source, +1 per published epoch
  gnss::ObsEpoch epoch;         // lock_stat, lli, tracking flags (v2 only), flag and clock offset carried through
  int64_t publish_wall_ns = 0;  // CLOCK_REALTIME of the publisher at write time
};

struct EphemerisMsg {
  std::string source_id;
  nav::Ephemeris eph;  // KeplerEph (GPS LNAV, Galileo I/NAV or F/NAV by data_sources) or SbasGeoEph
};

// A symbol stream as sent: the stream (common/nav/symbol_stream.hpp: satellite, signal, first
// symbol time, period, 0/1 symbols with bit 1 sent as level -1, kind, validity window) and who sent
// it. Kind on the wire: ldrn_v1_BitKind, the same order as nav::SymbolKind.
struct BitStreamMsg {
  std::string source_id;
  nav::SymbolStream stream;
  std::vector<std::string> sources;  // contributing stations
  int n_agree = 0;                   // how many of them sent exactly stream's symbols
};

enum class FixKind { kNone, kSingle, kFloat, kFixed };
std::string to_string(FixKind k);

struct SolutionMsg {
  std::string rover_id;
  gnss::GpsTime time;
  gnss::Vec3 r_ecef_m{0, 0, 0};
  gnss::Vec3 v_ecef_mps{0, 0, 0};
  gnss::Mat3 cov_r_m2 = gnss::Mat3::Zero();  // symmetric; sent as the 6 upper entries
  FixKind fix = FixKind::kNone;
  int n_dd = 0;
  int n_sats = 0;
  double test_statistic = 0;  // float-level NIS per degree of freedom
  double ratio = 0;
  double age_of_data_s = 0;   // rover epoch time - reference epoch time
  std::string reference_station;  // empty: none
};

enum class Health { kOk, kDegraded, kFailed };
std::string to_string(Health h);

struct HeartbeatMsg {
  std::string node_id;
  SourceKind kind = SourceKind::kStation;
  uint32_t seq = 0;
  int64_t wall_ns = 0;
  std::optional<gnss::GpsTime> last_data_time;
  uint64_t published = 0;
  Health health = Health::kOk;
  std::string detail;
};

enum class RequestMode { kNearest, kStation };

struct StationRequestMsg {
  std::string rover_id;
  uint32_t seq = 0;
  RequestMode mode = RequestMode::kNearest;
  gnss::Vec3 r_ecef_m{0, 0, 0};  // kNearest: approximate rover position (ECEF)
  std::string station_id;        // kStation
};

struct StationCandidateMsg {
  std::string station_id;
  double distance_m = 0;
  gnss::Vec3 arp_ecef_m{0, 0, 0};
};

struct StationAssignmentMsg {
  std::string rover_id;
  uint32_t request_seq = 0;
  std::vector<StationCandidateMsg> candidates;  // preference order, live stations only
};

}  // namespace ldrn::proto
