// The rover on IF end to end (label dds): `ldrn_rover_live` runs its own software receiver on the
// rover antenna's simulated IF, piped from `ldrn_sim if --receiver rover` (the moving rover;
// GPS L1 C/A + SBAS L1, 2.1 Msps, 40 s of pre-roll: its receiver decodes the ephemerides
// itself, the network is not up yet), with no known position; two stations replay
// the simulator's RINEX; the server relays. The rover warms up first (its ready file), then one
// wall time and speed go to it (its sync file) and to the stations (--sync-wall): what
// deploy/network/network.sh --rover-source receiver does with 8 stations, on a 40 s open-sky
// scenario (25 s static, 15 s of driving).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <sstream>

#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;

constexpr const char* kScenario = R"([scenario]
name = "rover-receiver-test"
seed = 2
[city]
enabled = false
[route]
waypoints_ij = [[0, 0], [0, 5], [3, 5]]
cruise_speed_mps = 10.0
[length.short]
start_static_s = 25
end_static_s = 0
drive_max_s = 15
start_time_gpst = "2023-07-08 04:30:00"
[stations]
write_network = false
)";
constexpr double kPrerollS = 40, kRateHz = 2.1e6, kSpeed = 0.5;

std::string unix_now_plus(double s) {
  std::ostringstream o;
  o.precision(15);
  o << std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() + s;
  return o.str();
}

std::string tow_string(const nlohmann::json& m, double offset_s) {
  std::ostringstream o;
  o.precision(12);
  o << m["gps_week"].get<int>() << ":" << m["start_tow_s"].get<double>() + offset_s;
  return o.str();
}

TEST(Network, RoverReceiverOnPipedIfFixesOnReplayedStations) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("roverrx");
  write_file(d / "scenario.toml", kScenario);
  const std::string sim = d / "sim";
  Proc gen({bin_dir() + "/ldrn_sim", "run", d / "scenario.toml", "--length", "short", "--out", sim}, d / "sim.log");
  ASSERT_EQ(gen.wait(60s), 0) << gen.log();
  const auto m = nlohmann::json::parse(read_file(sim + "/manifest.json"));
  const std::string t0 = tow_string(m, 0), t_if = tow_string(m, -kPrerollS);
  write_file(d / "receiver.toml", "signals = [\"G1C\", \"S1C\"]\nchannels = 16\nsbas_prns = [122, 130, 137, 143]\n");

  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  // The rover's IF and the rover: no position, the pipe's start time, paced on the network's clock.
  const std::string fifo = d / "rover.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << fifo;
  Proc ifgen({"/bin/sh", "-c",
              "exec '" + bin_dir() + "/ldrn_sim' if '" + d / "scenario.toml" + "' --length short --receiver rover --from-s -" +
                  std::to_string(kPrerollS) + " --rate-hz " + std::to_string(kRateHz) + " --signals G1C,S1C --out - > '" +
                  fifo + "'"},
             d / "rover_if.log");
  write_file(d / "rover.toml", "[live]\nbase_wait_ms = 200\n[source]\nkind = \"pipe\"\npaths = [\"" + fifo +
                                   "\"]\ndatatype = \"ci8\"\nsample_rate_hz = " + std::to_string(kRateHz) +
                                   "\nstart_gpst = \"" + t_if + "\"\nreceiver_config = \"" + d / "receiver.toml" +
                                   "\"\n[rtk]\nantex_file = \"" +
                                   std::filesystem::absolute("sim/data/trm57971_igs05.atx").string() + "\"\n");
  Proc rover({bin_dir() + "/ldrn_rover_live", "--config", d / "rover.toml", "--nearest", "--start", t0, "--sync-wall-file",
              d / "sync_wall", "--ready-file", d / "rover.ready", "--out", d / "rover.pos", "--domain",
              std::to_string(kDomain)},
             d / "rover.log");
  ASSERT_TRUE(wait_for([&] { return std::filesystem::exists(d / "rover.ready"); }, 240s)) << rover.log();
  const std::string wall = unix_now_plus(3.0);
  write_file(d / "sync_wall.tmp", wall + " " + std::to_string(kSpeed) + "\n");
  std::filesystem::rename(d / "sync_wall.tmp", d / "sync_wall");
  std::vector<std::unique_ptr<Proc>> st;
  for (const std::string id : {"MAST", "ALTM"}) {
    std::string ecef, obs;
    for (const auto& s : m["stations"])
      if (s["id"] == id)
        for (const auto& v : s["ecef_m"]) ecef += (ecef.empty() ? "" : ", ") + std::to_string(v.get<double>());
    for (const auto& f : m["files"])
      if (f["kind"] == "station_obs" && f["id"] == id) obs = sim + "/" + f["path"].get<std::string>();
    ASSERT_FALSE(ecef.empty() || obs.empty()) << id;
    write_file(d / (id + ".toml"),
               station_toml(id, kDomain, 1, "arp_ecef_m = [" + ecef + "]\nantenna_type = \"TRM57971.00 NONE\"\n"));
    st.push_back(std::make_unique<Proc>(
        std::vector<std::string>{bin_dir() + "/ldrn_station", "--config", d / (id + ".toml"), "--rinex", obs, "--nav",
                                 sim + "/nav.rnx", "--speed", std::to_string(kSpeed), "--sync-wall", wall},
        d / (id + ".log")));
  }
  ASSERT_EQ(rover.wait(150s), 0) << rover.log();
  for (auto& p : st) {
    p->signal(SIGTERM);
    p->wait(20s);
  }
  ifgen.wait(10s);

  const std::string log = rover.log();
  EXPECT_NE(log.find("software receiver on"), std::string::npos) << log;
  EXPECT_NE(log.find("paced at 0.5x from 2023/07/08 04:30:00"), std::string::npos) << log;
  EXPECT_EQ(log.find("assistance updates, 0"), std::string::npos) << log;
  // The rover's RINEX: its receiver's epochs from the scenario start.
  const std::string obs = read_file(d / "rover.pos.obs");
  EXPECT_NE(obs.find("LDRN SDR"), std::string::npos);
  EXPECT_NE(obs.find("> 2023 07 08 04 30"), std::string::npos);
  // RTK on the receiver's own observations against MAST, over the 40 s run. Measured (one run,
  // 2-core machine at load 18): 209 epochs, 166 fixed (the first 8.6 s after the start), 43 float;
  // about 60 % of that is asked for.
  size_t fixed = 0, floats = 0;
  for (const auto& r : read_csv(d / "rover.pos.age.csv")) {
    if (r.size() < 5 || r[2] != "MAST") continue;
    fixed += r[4] == "fixed";
    floats += r[4] == "float";
  }
  EXPECT_GE(fixed + floats, 180u) << log << read_file(d / "rover.pos.age.csv");
  EXPECT_GE(fixed, 100u) << log;
}

}  // namespace
}  // namespace ldrn::testing
