#pragma once
// Pure conversion between the domain messages (proto/messages.hpp) and the IDL types generated
// from proto/idl/ldrn_v1.idl and ldrn_v2.idl. No DDS calls, no I/O.
//
// Versions: ObservationMsg has two wire forms. ldrn_v2_ObservationEpoch (to_wire_v2) carries
// everything, including each signal's tracking flags (gnss::TrackingFlags: coherent code,
// wipeoff); ldrn_v1_ObservationEpoch (to_wire) carries the same but the tracking flags, which it
// drops, and from_wire of a v1 sample gives signals without them (tracking = nullopt). Loss of
// lock and the half-cycle flag travel in lli in both. Every other message is version 1 only.
//
// to_wire: validates the domain value (the same checks as from_wire) and returns a Wire holder
//   that owns the sequence storage; get() returns the IDL sample (pointers into the holder,
//   valid while the holder lives and is not modified).
// from_wire: validates every field of a received sample and returns Decoded<T> with the
//   RejectReason and an Error naming "<Type>.<field>" (and the index for sequences).
//
// Checks (both directions):
//   identifiers  1..31 chars of [A-Za-z0-9_.-], NUL-terminated in char[32]        kBadId
//   GPS time     week 0..9999, tow_ns in [0, 604800e9)                             kBadTime
//   enums, systems (gnss::System), RINEX band '1'..'9', attribute 'A'..'Z'       kBadEnum
//   PRN          GPS 1-32, Galileo 1-36, SBAS 120-158, GLONASS 1-27, BeiDou 1-63, QZSS 193-202, NavIC 1-14
//                (kOutOfRange)
//   every present floating value finite                                           kNonFinite
//   pseudorange  (-1e6, 1e8) m, |carrier| < 1e12 cyc, |doppler| < 1e5 Hz,
//   C/N0 [0, 100] dB-Hz, lock statistic [-1, 1], presence bits <= 0x1F (v2: 0x3F)  kOutOfRange
//   v2 tracking octet: bits above the wipeoff field                               kBadEnum
//   v2 tracking octet non-zero without its presence bit                           kOutOfRange
// C/N0 is a float on the wire; from_wire returns it rounded to 0.001 dB-Hz (RINEX resolution),
// so RINEX values cross unchanged (bit for bit the double the RINEX reader gives).
//   ARP / rover position: |r| in [6.0e6, 7.0e6] m (Earth surface +- ~600 km)       kOutOfRange
//   sequence lengths within the IDL bounds, one of kepler/sbas per Ephemeris      kBadLength
//   one entry per (satellite, signal) in an epoch                                  kDuplicateSignal
#include <vector>

#include "common/gnss/result.hpp"
#include "ldrn_v1.h"
#include "ldrn_v2.h"
#include "proto/messages.hpp"
#include "proto/reject.hpp"

namespace ldrn::proto {

// ---- GPS time <-> (week, tow_ns). Round trip exact to 1 ns.
ldrn_v1_GpsTimeNs to_wire_time(const gnss::GpsTime& t);
Decoded<gnss::GpsTime> from_wire_time(const ldrn_v1_GpsTimeNs& t, const std::string& field);
// (ns since the GPS epoch: gnss::gps_ns / gnss::gps_from_ns in common/gnss/time.hpp)

// ---- identifiers
gnss::Status check_id(const std::string& id, const std::string& field);

// ---- Wire holders
struct WireStationInfo {
  ldrn_v1_StationInfo msg{};
  std::vector<ldrn_v1_SignalId> signals;
  const ldrn_v1_StationInfo* get();
};
struct WireObservation {
  ldrn_v1_ObservationEpoch msg{};
  std::vector<ldrn_v1_SignalObs> obs;
  const ldrn_v1_ObservationEpoch* get();
};
struct WireObservationV2 {
  ldrn_v2_ObservationEpoch msg{};
  std::vector<ldrn_v2_SignalObs> obs;
  const ldrn_v2_ObservationEpoch* get();
};
struct WireEphemeris {
  ldrn_v1_Ephemeris msg{};
  std::vector<ldrn_v1_KeplerEph> kepler;
  std::vector<ldrn_v1_SbasGeoEph> sbas;
  const ldrn_v1_Ephemeris* get();
};
struct WireBitStream {
  ldrn_v1_BitStream msg{};
  std::vector<uint8_t> packed;
  std::vector<std::array<char, 32>> sources;
  const ldrn_v1_BitStream* get();
};
struct WireSolution {
  ldrn_v1_Solution msg{};
  const ldrn_v1_Solution* get() { return &msg; }
};
struct WireHeartbeat {
  ldrn_v1_Heartbeat msg{};
  const ldrn_v1_Heartbeat* get() { return &msg; }
};
struct WireStationRequest {
  ldrn_v1_StationRequest msg{};
  const ldrn_v1_StationRequest* get() { return &msg; }
};
struct WireStationAssignment {
  ldrn_v1_StationAssignment msg{};
  std::vector<ldrn_v1_StationCandidate> candidates;
  const ldrn_v1_StationAssignment* get();
};

// Kind of an ephemeris as sent (GPS LNAV, Galileo I/NAV or F/NAV, SBAS GEO).
ldrn_v1_EphKind eph_kind(const nav::Ephemeris& e);

gnss::Result<WireStationInfo> to_wire(const StationInfoMsg& m);
gnss::Result<WireObservation> to_wire(const ObservationMsg& m);  // v1: tracking flags dropped
gnss::Result<WireObservationV2> to_wire_v2(const ObservationMsg& m);
gnss::Result<WireEphemeris> to_wire(const EphemerisMsg& m);
gnss::Result<WireBitStream> to_wire(const BitStreamMsg& m);
gnss::Result<WireSolution> to_wire(const SolutionMsg& m);
gnss::Result<WireHeartbeat> to_wire(const HeartbeatMsg& m);
gnss::Result<WireStationRequest> to_wire(const StationRequestMsg& m);
gnss::Result<WireStationAssignment> to_wire(const StationAssignmentMsg& m);

Decoded<StationInfoMsg> from_wire(const ldrn_v1_StationInfo& w);
Decoded<ObservationMsg> from_wire(const ldrn_v1_ObservationEpoch& w);  // tracking flags absent
Decoded<ObservationMsg> from_wire(const ldrn_v2_ObservationEpoch& w);
Decoded<EphemerisMsg> from_wire(const ldrn_v1_Ephemeris& w);
Decoded<BitStreamMsg> from_wire(const ldrn_v1_BitStream& w);
Decoded<SolutionMsg> from_wire(const ldrn_v1_Solution& w);
Decoded<HeartbeatMsg> from_wire(const ldrn_v1_Heartbeat& w);
Decoded<StationRequestMsg> from_wire(const ldrn_v1_StationRequest& w);
Decoded<StationAssignmentMsg> from_wire(const ldrn_v1_StationAssignment& w);

// Domain-level validation used by to_wire (exposed for tests and the server); checks the v2 form.
gnss::Status validate(const ObservationMsg& m, RejectReason* reason = nullptr);

// Symbol packing: MSB first, one bit per 0/1 symbol (1 = level -1, nav::symbol_level).
std::vector<uint8_t> pack_symbols(const std::vector<uint8_t>& symbols);
std::vector<uint8_t> unpack_symbols(const std::vector<uint8_t>& packed, size_t n_symbols);

}  // namespace ldrn::proto
