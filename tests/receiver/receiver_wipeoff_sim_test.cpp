// Data wipeoff in the receiver (issue 10) on simulated GPS L1 C/A + SBAS L1 IF (sim/ifgen, open
// sky, static), against the simulator's transmitted symbols.
//
// NoSourceLeavesTheRinexByteIdentical: without a WipeoffSymbolSource (and with the wipeoff options
// at their defaults) the receiver's RINEX on this IF is byte-identical to the golden file written
// by the receiver before wipeoff existed (commit da48a71; LDRN_WRITE_GOLDEN=1 rewrites it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/rinex/obs.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

const std::vector<SimBand> kL1Bands{{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1}, {}}};

sdr::ReceiverOptions l1_options(const nav::NavStore& nav) {
  sdr::ReceiverOptions ro;
  ro.max_channels_per_band = 16;
  for (const auto& sat : nav.satellites())
    if (sat.sys == gnss::System::Sbas) ro.sbas_prns.push_back(sat.prn);
  return ro;
}

std::string rinex_of(const std::vector<gnss::ObsEpoch>& epochs) {
  rinex::ObsHeader h;
  h.program = "receiver_wipeoff_sim_test";
  h.run_by = "LDRN";
  h.marker_name = "SIM";
  h.approx_position_ecef_m = station();
  h.interval_s = 0.2;
  if (!epochs.empty()) h.time_first_obs = epochs.front().time;
  h.obs_types[gnss::System::Gps] = {"C1C", "L1C", "D1C", "S1C"};
  h.obs_types[gnss::System::Sbas] = {"C1C", "L1C", "D1C", "S1C"};
  return rinex::format_obs(h, epochs);
}

TEST(ReceiverWipeoff, NoSourceLeavesTheRinexByteIdentical) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 41;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const nav::NavStore gps_only = only_system(nav, gnss::System::Gps);
  const SimRun r = run_receiver_bands(nav, kL1Bands, 12.0, /*assistance=*/true, seed, l1_options(nav), &gps_only);
  ASSERT_GE(r.epochs.size(), 10u);
  const std::string got = rinex_of(r.epochs);
  const std::string path = std::string(LDRN_SOURCE_DIR) + "/tests/receiver/golden/wipeoff_off_l1_sbas.obs";
  if (const char* w = std::getenv("LDRN_WRITE_GOLDEN"); w && std::string(w) == "1") {
    std::ofstream(path) << got;
    GTEST_SKIP() << "wrote " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream want;
  want << in.rdbuf();
  EXPECT_TRUE(got == want.str()) << "RINEX differs from " << path << " (" << got.size() << " vs " << want.str().size()
                                 << " bytes)";
}

}  // namespace
}  // namespace ldrn::receiver_test
