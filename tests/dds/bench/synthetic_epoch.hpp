#pragma once
// A synthetic station epoch for the benchmarks (not wire code: it lives with them) (archive ingest, DDS load): station "stNNNN", GPS
// satellites 1..signals/2 (at most 32) on L1 C/A and L2C, values that change with seq. Header-only.
#include <algorithm>
#include <fmt/format.h>

#include "proto/messages.hpp"

namespace ldrn::bench {

inline proto::ObservationMsg synthetic_epoch(int station, uint32_t seq, const gnss::GpsTime& t, int signals) {
  proto::ObservationMsg m;
  m.source_id = fmt::format("st{:04d}", station);
  m.seq = seq;
  m.epoch.time = t;
  const int nsat = std::max(1, signals / 2);
  for (int s = 0; s < nsat && s < 32; ++s) {
    gnss::SatObs so{{gnss::System::Gps, s + 1}, {}};
    for (const auto& sig : {gnss::signals::kGpsL1CA, gnss::signals::kGpsL2CL}) {
      gnss::SignalObs o;
      o.sig = sig;
      o.pseudorange_m = 2.0e7 + 1000.0 * s + 0.01 * seq;
      o.carrier_cyc = 1.05e8 + 5000.0 * s + 0.1 * seq;
      o.doppler_hz = -1000.0 + 100.0 * s;
      o.cn0_dbhz = 45.0;
      o.lock_stat = 0.9;
      so.signals.push_back(o);
    }
    m.epoch.sats.push_back(std::move(so));
  }
  return m;
}

}  // namespace ldrn::bench
