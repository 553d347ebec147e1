#pragma once
// Shared pieces of the archive tests: a fresh temporary database path and a small epoch.
#include <filesystem>
#include <fmt/format.h>
#include <string>
#include <unistd.h>

#include "proto/messages.hpp"

namespace ldrn::server::testing {

// A path under the temp directory, unique per process and name, with no database, WAL or SHM file.
inline std::string tmp_archive_path(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / fmt::format("ldrn_archive_test_{}_{}", ::getpid(), name);
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + ext);
  return p.string();
}

// Epoch i of station st (5 Hz from TOW 100 of week 2320): GPS 1-3 on L1 C/A.
inline proto::ObservationMsg test_epoch(const std::string& st, int i) {
  proto::ObservationMsg m;
  m.source_id = st;
  m.seq = static_cast<uint32_t>(i);
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, 100.0 + i * 0.2);
  for (int s = 1; s <= 3; ++s) {
    gnss::SatObs so{{gnss::System::Gps, s}, {}};
    gnss::SignalObs o;
    o.sig = gnss::signals::kGpsL1CA;
    o.pseudorange_m = 2e7 + s + i;
    o.carrier_cyc = 1e8 + s;
    o.cn0_dbhz = 40;
    so.signals.push_back(o);
    m.epoch.sats.push_back(so);
  }
  return m;
}

}  // namespace ldrn::server::testing
