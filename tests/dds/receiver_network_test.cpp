// Receiver stations end to end (label dds): two stations run the software receiver on their own
// antennas' simulated IF, piped from `ldrn_sim if` through FIFOs (GPS L1 C/A + SBAS, 2.1 Msps,
// 20 s of pre-roll before the scenario start), and publish what it observed; the server archives
// and relays; the rover replays its RINEX on the same clock (the stations' sync file and its
// --sync-wall) and fixes on the receiver station's data. What deploy/network/network.sh does
// with 8 stations, on a 20 s open-sky scenario (where GPS L1 C/A + SBAS suffice; network.sh adds
// Galileo E1 for the urban drive).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <sstream>

#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;

// 20 s of a static rover in open sky, the master (MAST, 2.5 km) and alternate (ALTM) stations. The
// rover's observations from the ideal receiver (the network is under test, not the receiver model:
// the calibrated one's unflagged slips cost the engine fixes, sim/tests/sim_run_test.cpp).
constexpr const char* kScenario = R"([scenario]
name = "receiver-network-test"
seed = 1
[city]
enabled = false
[route]
waypoints_ij = [[0, 0]]
[length.short]
start_static_s = 20
end_static_s = 0
loops = 0
start_time_gpst = "2023-07-08 04:30:00"
[stations]
write_network = false
[receiver]
model = "ideal"
)";
constexpr double kPrerollS = 20, kRateHz = 2.1e6, kSpeed = 0.5;

std::string unix_now_plus(double s) {
  std::ostringstream o;
  o.precision(15);
  o << std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() + s;
  return o.str();
}

TEST(Network, ReceiverStationsOnPipedIfGiveTheRoverFixes) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("rxnet");
  write_file(d / "scenario.toml", kScenario);
  const std::string sim = d / "sim";
  Proc gen({bin_dir() + "/ldrn_sim", "run", d / "scenario.toml", "--length", "short", "--out", sim}, d / "sim.log");
  ASSERT_EQ(gen.wait(60s), 0) << gen.log();
  const auto m = nlohmann::json::parse(read_file(sim + "/manifest.json"));
  const std::string t0 = std::to_string(m["gps_week"].get<int>()) + ":" + std::to_string(m["start_tow_s"].get<double>());
  const std::string t_if =
      std::to_string(m["gps_week"].get<int>()) + ":" + std::to_string(m["start_tow_s"].get<double>() - kPrerollS);
  write_file(d / "receiver.toml", "signals = [\"G1C\", \"S1C\"]\nchannels = 16\nsbas_prns = [122, 130, 137, 143]\n");

  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  const std::vector<std::string> ids = {"MAST", "ALTM"};
  std::vector<std::unique_ptr<Proc>> ifgen, st;
  for (const auto& id : ids) {
    std::string ecef;
    for (const auto& s : m["stations"])
      if (s["id"] == id)
        for (const auto& v : s["ecef_m"]) ecef += (ecef.empty() ? "" : ", ") + std::to_string(v.get<double>());
    ASSERT_FALSE(ecef.empty()) << id;
    const std::string fifo = d / (id + ".fifo");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << fifo;
    // The generator writes the FIFO: exec keeps the PID the generator's.
    ifgen.push_back(std::make_unique<Proc>(
        std::vector<std::string>{"/bin/sh", "-c",
                                 "exec '" + bin_dir() + "/ldrn_sim' if '" + d / "scenario.toml" + "' --length short --receiver " +
                                     id + " --from-s -" + std::to_string(kPrerollS) + " --rate-hz " + std::to_string(kRateHz) +
                                     " --signals G1C,S1C --out - > '" + fifo + "'"},
        d / (id + "_if.log")));
    write_file(d / (id + ".toml"),
               station_toml(id, kDomain, 1, "arp_ecef_m = [" + ecef + "]\nantenna_type = \"TRM57971.00 NONE\"\n") + "[source]\nkind = \"pipe\"\npaths = [\"" + fifo +
                   "\"]\ndatatype = \"ci8\"\nsample_rate_hz = " + std::to_string(kRateHz) + "\nstart_gpst = \"" + t_if +
                   "\"\nreceiver_config = \"" + d / "receiver.toml" + "\"\n");
    st.push_back(std::make_unique<Proc>(std::vector<std::string>{bin_dir() + "/ldrn_station", "--config", d / (id + ".toml"),
                                                                 "--start", t0, "--sync-wall-file", d / "sync_wall",
                                                                 "--ready-file", d / (id + ".ready")},
                                        d / (id + ".log")));
  }
  // Both warm (the first epoch at the scenario start formed): one wall time and speed for all.
  ASSERT_TRUE(wait_for(
      [&] {
        for (const auto& id : ids)
          if (!std::filesystem::exists(d / (id + ".ready"))) return false;
        return true;
      },
      240s))
      << st[0]->log() << st[1]->log();
  const std::string wall = unix_now_plus(1.5);
  write_file(d / "sync_wall.tmp", wall + " " + std::to_string(kSpeed) + "\n");
  std::filesystem::rename(d / "sync_wall.tmp", d / "sync_wall");
  // The station antennas' ANTEX entry (the stations say their type); the rover's PCV uncorrected.
  write_file(d / "rover.toml", "[live]\nbase_wait_ms = 200\n[rtk]\nantex_file = \"" +
                                   std::filesystem::absolute("sim/data/trm57971_igs05.atx").string() + "\"\n");
  Proc rover({bin_dir() + "/ldrn_rover_live", "--config", d / "rover.toml", "--rinex", sim + "/rover.obs", "--nav",
              sim + "/nav.rnx", "--nearest", "--speed", std::to_string(kSpeed), "--sync-wall", wall, "--out", d / "rover.pos",
              "--domain", std::to_string(kDomain)},
             d / "rover.log");
  ASSERT_EQ(rover.wait(120s), 0) << rover.log();
  auto j = srv.status();
  for (auto& p : st) {
    p->signal(SIGTERM);
    EXPECT_EQ(p->wait(20s), 0) << p->log();
  }
  for (auto& p : ifgen) p->wait(10s);  // SIGPIPE or done: the reader went away

  // The stations ran the receiver and published what it observed, from the scenario start.
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::string log = st[i]->log();
    EXPECT_NE(log.find("software receiver on"), std::string::npos) << log;
    EXPECT_NE(log.find("paced at 0.5x from 2023/07/08 04:30:00"), std::string::npos) << log;
    EXPECT_NE(log.find(":1C"), std::string::npos) << log;  // signals in its last epoch
  }
  ASSERT_TRUE(j);
  EXPECT_GE((*j)["archive"]["epochs_archived_this_run"].get<int>(), 2 * 60) << j->dump();

  // The rover fixed on MAST's receiver data (2.5 km): post-processed, the same receiver data fix
  // from about 11 s on; half the 20 s run is asked for.
  size_t fixed = 0;
  for (const auto& r : read_csv(d / "rover.pos.age.csv"))
    if (r.size() >= 5 && r[2] == "MAST" && r[4] == "fixed") ++fixed;
  EXPECT_GE(fixed, 30u) << rover.log() << read_file(d / "rover.pos.age.csv");
}

}  // namespace
}  // namespace ldrn::testing
