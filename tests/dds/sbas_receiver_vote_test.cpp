// SBAS symbols as the stations' software receivers demodulated them: three stations run the
// receiver on one simulated IF recording (ldrn_ifgen, GPS L1 C/A + SBAS, paced at the sample
// rate), one of them flipping 5 % of its published symbols (fault injection); the server votes
// their batches symbol by symbol, names the faulty station, and its fused streams (read here on
// the assistance topic, as a rover does) are what the satellites transmitted. Three, not two:
// with two stations every disagreement is a tie (kept from the first stream), so a vote can
// report a faulty station but not correct it.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <tuple>

#include "proto/dds.hpp"
#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;

// (sat, GPS second) -> the 500 symbols sent in it, from the IF generator's navsym log.
std::map<std::pair<std::string, int64_t>, std::vector<uint8_t>> read_sent_sbas(const std::string& path) {
  std::map<std::pair<std::string, int64_t>, std::vector<uint8_t>> out;
  std::ifstream f(path);
  std::string w, tow, sat, sig, period, hex, line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    if (!(ss >> w >> tow >> sat >> sig >> period >> hex) || sat[0] != 'S') continue;
    std::vector<uint8_t> b;
    for (char c : hex) {
      const int v = std::stoi(std::string(1, c), nullptr, 16);
      for (int i = 3; i >= 0; --i) b.push_back(static_cast<uint8_t>((v >> i) & 1));
    }
    b.resize(500);
    out[{sat, std::stoll(w) * 604800 + std::stoll(tow)}] = std::move(b);
  }
  return out;
}

TEST(Network, StationsReceiverSbasSymbolsAreVotedAndTheFusedOnesAreWhatWasSent) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("sbas_vote");
  Proc gen({bin_dir() + "/ldrn_ifgen", "--nav", "sim/data/SEPT1890.23P", "--llh", "35.68,139.77,40",
            "--start-week", "2269", "--start-tow", "534600", "--duration", "14", "--rate", "4e6", "--systems", "GS",
            "--out", d / "if"},
           d / "ifgen.log");
  ASSERT_EQ(gen.wait(60s), 0) << gen.log();
  const auto sent = read_sent_sbas(d / "if.navsym.txt");
  ASSERT_GT(sent.size(), 50u);

  // The assistance topic, as a rover reads it.
  auto part = proto::Participant::create(kDomain);
  ASSERT_TRUE(part.ok()) << part.error().message();
  auto assist = proto::MsgReader<proto::BitStreamMsg>::create(*part, proto::topics::kAssistBitStream, proto::QosProfile::kAssist);
  ASSERT_TRUE(assist.ok()) << assist.error().message();

  // A vote window long enough for the stations' batches to meet on a loaded test machine (their
  // latency p99 reached 165 ms, max 0.8 s with two cores shared; the default window is 200 ms).
  write_file(d / "server.toml", "[bits]\nfusion_window_ms = 3000\n");
  Server srv(d, kDomain, d / "a.sqlite", {"--config", d / "server.toml"});
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  write_file(d / "receiver.toml", "signals = [\"G1C\", \"S1C\"]\nchannels = 16\nsbas_prns = [122, 130, 137, 143, 144]\n");
  std::vector<std::unique_ptr<Proc>> st;
  const std::vector<std::pair<std::string, double>> stations = {{"RX01", 0.0}, {"RX02", 0.0}, {"RX03", 0.05}};
  for (const auto& [id, extra] : stations) {
    write_file(d / (id + ".toml"),
               station_toml(id, kDomain, 1, "arp_llh = [35.68, 139.77, 40.0]\n") +
                   "lnav_predictions = false\n[symbols]\nsignals = [\"S1C\"]\nextra_error_rate = " + std::to_string(extra) +
                   "\n[source]\nkind = \"sigmf\"\npaths = [\"if.sigmf-meta\"]\nrealtime = true\nreceiver_config = \"receiver.toml\"\n");
    st.push_back(std::make_unique<Proc>(std::vector<std::string>{bin_dir() + "/ldrn_station", "--config", d / (id + ".toml")},
                                        d / (id + ".log")));
  }
  std::vector<proto::BitStreamMsg> fused;
  const auto drain = [&] {
    (*assist).take([&](proto::Decoded<proto::BitStreamMsg>&& m) {
      if (m.ok() && m.value->stream.sat().sys == gnss::System::Sbas) fused.push_back(std::move(*m.value));
    });
  };
  for (auto& p : st) {
    while (p->running()) {
      drain();
      std::this_thread::sleep_for(50ms);
    }
    ASSERT_EQ(p->wait(60s), 0) << p->log();
  }
  for (int i = 0; i < 80; ++i) {  // the last fusion window
    drain();
    std::this_thread::sleep_for(50ms);
  }
  auto j = srv.status();
  ASSERT_TRUE(j);
  srv.proc->signal(SIGTERM);
  ASSERT_EQ(srv.proc->wait(10s), 0) << srv.proc->log();

  // Every station published batches of what it demodulated and says so.
  for (auto& p : st) EXPECT_NE(p->log().find("SBAS symbols published as demodulated"), std::string::npos) << p->log();
  const auto& obs = (*j)["bit_fusion"]["observed"];
  ASSERT_GT(obs["fused_streams"].get<int>(), 100) << j->dump();
  // The three receivers ran on one recording: the same batches (keys) from each, but not all of
  // them from every station: the stations are paced in real time, so when a GEO is acquired, and
  // from which batch on it is published, depends on scheduling. Measured in four runs on this
  // 2-core machine: 100 %, at least 95 %, at least 90 % (twice) and 80 % of the fused streams
  // voted by all three.
  EXPECT_LE(obs["input_streams"].get<int>(), 3 * obs["fused_streams"].get<int>()) << obs.dump();
  const auto& outvoted = obs["outvoted_symbols_by_station"];
  EXPECT_EQ(outvoted.value("RX01", 0), 0) << obs.dump();
  EXPECT_EQ(outvoted.value("RX02", 0), 0) << obs.dump();

  // The fused streams the server hands rovers: the transmitted symbols, every one.
  // Those voted by all three are compared (with two, a disagreement is a tie: not correctable).
  size_t compared = 0, wrong = 0, three = 0, symbols_of_three = 0;
  std::map<std::string, std::pair<size_t, size_t>> by_sat;  // (wrong, compared)
  for (const auto& m : fused) {
    EXPECT_EQ(m.stream.kind(), nav::SymbolKind::kFused);
    EXPECT_GE(m.sources.size(), 1u);
    EXPECT_LE(m.sources.size(), 3u);
    if (m.sources.size() != 3) continue;
    ++three;
    symbols_of_three += m.stream.size();
    for (size_t k = 0; k < m.stream.size(); ++k) {
      const int64_t t_ms = (gnss::gps_ns(m.stream.symbol_start(k)) + 500'000) / 1'000'000;
      const auto it = sent.find({m.stream.sat().to_string(), t_ms / 1000});
      if (it == sent.end()) continue;
      ++compared;
      const bool w = it->second[static_cast<size_t>((t_ms % 1000) / 2)] != m.stream.symbols()[k];
      wrong += w;
      auto& bs = by_sat[m.stream.sat().to_string()];
      bs.first += w;
      ++bs.second;
      if (w && bs.first <= 3) std::printf("%s wrong at %s\n", m.stream.sat().to_string().c_str(), m.stream.symbol_start(k).to_string().c_str());
    }
  }
  std::printf("fused SBAS streams received %zu, symbols compared %zu, wrong %zu\n", fused.size(), compared, wrong);
  for (const auto& [sat, wn] : by_sat) std::printf("  %s: %zu wrong of %zu\n", sat.c_str(), wn.first, wn.second);
  EXPECT_GE(static_cast<double>(three), 0.5 * static_cast<double>(fused.size()));
  // RX03 flips 5 %: outvoted where three voted (with two a disagreement is a tie, outvoting nobody).
  const double rate = outvoted["RX03"].get<double>() / static_cast<double>(std::max<size_t>(1, symbols_of_three));
  EXPECT_NEAR(rate, 0.05, 0.01) << obs.dump();
  EXPECT_GT(compared, 10000u);
  EXPECT_EQ(wrong, 0u);
}

}  // namespace
}  // namespace ldrn::testing
