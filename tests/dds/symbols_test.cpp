// SBAS symbols as observed: simulated stations publish what the satellites sent (one station with
// 5 % of its symbols flipped), the server votes, the rover receives the transmitted symbols.
#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;

// Symbol log lines keyed by (week, tow, sat, signal) -> hex.
std::map<std::tuple<std::string, std::string, std::string, std::string>, std::string> read_symbol_log(const std::string& path) {
  std::map<std::tuple<std::string, std::string, std::string, std::string>, std::string> out;
  std::ifstream f(path);
  std::string w, tow, sat, sig, period, hex, line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    if (ss >> w >> tow >> sat >> sig >> period >> hex) out[{w, tow, sat, sig}] = hex;
  }
  return out;
}

TEST(Network, ObservedSbasSymbolsAreVotedAndReachTheRover) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("symbols");
  const std::string sim = d / "sim";
  Proc gen({bin_dir() + "/ldrn_sim", "run", "open-sky-static", "--length", "short", "--out", sim}, d / "sim.log");
  ASSERT_EQ(gen.wait(60s), 0) << gen.log();
  const auto sent = read_symbol_log(sim + "/nav_symbols.txt");
  ASSERT_GT(sent.size(), 200u);

  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  std::vector<std::unique_ptr<Proc>> st;
  const std::vector<std::pair<std::string, double>> stations = {{"MAST", 0.0}, {"NW01", 0.0}, {"NW02", 0.05}};
  constexpr double kSpeed = 10;
  for (const auto& [id, extra] : stations) {
    write_file(d / (id + ".toml"), station_toml(id, kDomain, 1) + "[symbols]\nextra_error_rate = " + std::to_string(extra) + "\n");
    st.push_back(std::make_unique<Proc>(
        std::vector<std::string>{bin_dir() + "/ldrn_station", "--config", d / (id + ".toml"), "--rinex", sim + "/" + id + ".obs",
                                 "--nav", sim + "/nav.rnx", "--symbols", sim + "/nav_symbols.txt", "--speed",
                                 std::to_string(kSpeed)},
        d / (id + ".log")));
  }
  write_file(d / "rover.toml", "[live]\nbase_wait_ms = 200\n");
  Proc rover({bin_dir() + "/ldrn_rover_live", "--config", d / "rover.toml", "--rinex", sim + "/rover.obs", "--nav",
              sim + "/nav.rnx", "--station", "MAST", "--speed", std::to_string(kSpeed), "--out", d / "rover.pos", "--domain",
              std::to_string(kDomain)},
             d / "rover.log");
  for (auto& p : st) ASSERT_EQ(p->wait(60s), 0) << p->log();
  ASSERT_EQ(rover.wait(30s), 0) << rover.log();
  auto j = srv.status();
  ASSERT_TRUE(j);
  // The status page shows the vote, naming the outvoted station.
  httplib::Client http("127.0.0.1", srv.port());
  const auto page = http.Get("/");
  ASSERT_TRUE(page && page->status == 200);
  EXPECT_NE(page->body.find("Bit fusion"), std::string::npos);
  EXPECT_NE(page->body.find("NW02: "), std::string::npos) << page->body;
  srv.proc->signal(SIGTERM);
  ASSERT_EQ(srv.proc->wait(10s), 0) << srv.proc->log();

  // Every station reports what it published and how many symbols it got wrong.
  EXPECT_NE(st[2]->log().find("observed symbols from"), std::string::npos) << st[2]->log();
  const auto& obs = (*j)["bit_fusion"]["observed"];
  ASSERT_GT(obs["fused_streams"].get<int>(), 100) << j->dump();
  EXPECT_EQ(obs["input_streams"].get<int>(), 3 * obs["fused_streams"].get<int>()) << obs.dump();
  const auto& outvoted = obs["outvoted_symbols_by_station"];
  EXPECT_EQ(outvoted["MAST"].get<int>(), 0) << obs.dump();
  EXPECT_EQ(outvoted["NW01"].get<int>(), 0) << obs.dump();
  // 5 % of 500 symbols per second: about 25 per stream.
  const double per_stream = outvoted["NW02"].get<double>() / obs["fused_streams"].get<double>();
  EXPECT_NEAR(per_stream, 25.0, 5.0) << obs.dump();
  EXPECT_EQ(obs["disagreeing_symbols"].get<int>(), outvoted["NW02"].get<int>());

  // The rover received the transmitted SBAS symbols, not the faulty station's.
  const auto got = read_symbol_log(d / "rover.pos.navbits.txt");
  size_t sbas = 0, same = 0;
  for (const auto& [k, hex] : got) {
    if (std::get<2>(k)[0] != 'S') continue;
    ++sbas;
    auto it = sent.find(k);
    if (it != sent.end() && it->second == hex) ++same;
  }
  EXPECT_GT(sbas, 100u);
  EXPECT_EQ(same, sbas);
  // LNAV predictions reached it as well (the stations predicted them from the ephemerides).
  EXPECT_GT(got.size(), sbas);
}

}  // namespace
}  // namespace ldrn::testing
