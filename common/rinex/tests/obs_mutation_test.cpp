// Deterministic "mutation smoke" test: real (or, without shared data, built-in) observation
// files are damaged by seeded random byte flips, truncations, line duplications/deletions and
// garbage insertions, then read. The reader must terminate, keep its invariants, and what it
// returns must survive a write -> read round trip without errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "common/rinex/obs.hpp"

namespace ldrn::rinex {
namespace {

std::string shared(const std::string& rel) {
  const char* env = std::getenv("LDRN_SHARED_DATA");
  return std::string(env != nullptr ? env : "/work/shared/data") + "/" + rel;
}

// The file up to and including the (max_epochs+1)-th epoch line (so the sample ends mid-file).
std::string head_of(const std::string& path, int max_epochs, bool v2) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  std::string out, line;
  bool in_data = false;
  int n = 0;
  while (std::getline(f, line)) {
    if (in_data) {
      const bool epoch_line = v2 ? (line.size() > 29 && line[0] == ' ' && line[3] == ' ' && line[28] == '0')
                                 : (!line.empty() && line[0] == '>');
      if (epoch_line && ++n > max_epochs) break;
    }
    out += line + "\n";
    if (line.find("END OF HEADER") != std::string::npos) in_data = true;
  }
  return out;
}

std::vector<std::string> corpus() {
  std::vector<std::string> c;
  for (const auto& [rel, v2] : std::vector<std::pair<std::string, bool>>{{"matrtklib_static/rover.obs", false},
                                                                          {"cssrlib_2021078/SEPT078M1.21O", false},
                                                                          {"cssrlib_2021078/3034078M1.21O", false},
                                                                          {"rtklib_gsi_2005092/07590920.05o", true}}) {
    std::string s = head_of(shared(rel), rel.find("rover") != std::string::npos ? 2 : 6, v2);
    if (!s.empty()) c.push_back(std::move(s));
  }
  // Built-in samples so the test runs without the shared data.
  std::string v3 =
      "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
      "G    5 C1C L1C D1C S1C C2W                                  SYS / # / OBS TYPES\n"
      "E    4 C1C L1C C5Q L5Q                                      SYS / # / OBS TYPES\n"
      "  2020     1     1     0     0    0.0000000     GPS         TIME OF FIRST OBS\n"
      "                                                            END OF HEADER\n";
  std::string v2 =
      "     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE\n"
      "     7    C1    L1    P2    L2    S1    D1    C5            # / TYPES OF OBSERV\n"
      "                                                            END OF HEADER\n";
  auto fld = [](double v, char lli, char ssi) {
    char f[40];
    std::snprintf(f, sizeof f, "%14.3f%c%c", v, lli, ssi);
    return std::string(f);
  };
  char buf[256];
  for (int e = 0; e < 6; ++e) {
    std::snprintf(buf, sizeof buf, "> 2020 01 01 00 00 %2d.0000000  0  3\n", e);
    v3 += buf;
    std::snprintf(buf, sizeof buf, " 20  1  1  0  0 %2d.0000000  0 14G01G02G03G04G05G06G07G08G09G10R01E11\n", e);
    v2 += buf;
    v2 += std::string(32, ' ') + "G12G13\n";
    for (int k = 1; k <= 3; ++k) {
      std::snprintf(buf, sizeof buf, "%c%02d", k == 3 ? 'E' : 'G', k);
      v3 += buf + fld(2e7 + e * 1000 + k + 0.123, ' ', '7') + fld(1e8 + e * 77 + k + 0.456, '1', '7') +
            fld(-1234.567, ' ', '7') + fld(45.25, ' ', ' ') + fld(2e7 + e + k + 0.5, ' ', ' ') + "\n";
    }
    for (int k = 0; k < 14; ++k) {
      v2 += fld(2e7 + e + k + 0.125, ' ', ' ') + fld(1e8 + e * 3 + k + 0.25, '1', ' ') + fld(2e7 + k + 0.5, ' ', ' ') +
            fld(8e7 + e + 2 * k + 0.75, ' ', ' ') + fld(44.0, ' ', ' ') + "\n" + fld(-1000.25, ' ', ' ') + "\n";
    }
  }
  c.push_back(v3);
  c.push_back(v2);
  return c;
}

std::string mutate(std::string s, std::mt19937& rng) {
  auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  auto line_bounds = [&](std::size_t at) {
    std::size_t b = s.rfind('\n', at);
    b = b == std::string::npos ? 0 : b + 1;
    std::size_t e = s.find('\n', at);
    e = e == std::string::npos ? s.size() : e + 1;
    return std::pair{b, e};
  };
  const int n = 1 + static_cast<int>(pick(4));
  for (int i = 0; i < n && !s.empty(); ++i) {
    const std::size_t at = pick(s.size());
    switch (pick(8)) {
      case 0: s[at] = static_cast<char>(pick(256)); break;                          // byte flip
      case 1: s[at] = static_cast<char>(s[at] ^ (1 << pick(8))); break;             // bit flip
      case 2: s.resize(at); break;                                                   // truncation
      case 3: {                                                                      // duplicate a line
        const auto [b, e] = line_bounds(at);
        s.insert(e, s.substr(b, e - b));
        break;
      }
      case 4: {                                                                      // delete a line
        const auto [b, e] = line_bounds(at);
        s.erase(b, e - b);
        break;
      }
      case 5: {                                                                      // garbage
        std::string g(1 + pick(300), '\0');
        for (auto& ch : g) ch = static_cast<char>(pick(256));
        s.insert(at, g);
        break;
      }
      case 6: {                                                                      // structural characters
        static constexpr char kChars[] = {'>', '\n', ' ', '9', '-', '.', 'G', '\r', '4', '6'};
        s[at] = kChars[pick(sizeof kChars)];
        break;
      }
      default: {                                                                     // a very long line
        if (pick(20) == 0) s.insert(at, std::string(70000 + pick(1000), static_cast<char>('0' + pick(10))));
        break;
      }
    }
  }
  return s;
}

bool valid_epoch(const gnss::ObsEpoch& ep) {
  if (ep.flag != 0 && ep.flag != 1) return false;
  if (ep.sats.size() > 999) return false;
  if (ep.rx_clock_offset_s && !std::isfinite(*ep.rx_clock_offset_s)) return false;
  for (const auto& so : ep.sats) {
    if (so.signals.empty()) return false;
    for (const auto& o : so.signals) {
      bool any = false;
      for (const auto* v : {&o.pseudorange_m, &o.carrier_cyc, &o.doppler_hz, &o.cn0_dbhz}) {
        if (*v && !std::isfinite(**v)) return false;
        any = any || v->has_value();
      }
      if (!any || o.lli > 9) return false;
    }
  }
  return true;
}

TEST(ObsMutation, ReaderSurvivesSeededMutations) {
  unsigned seed = 20240624;
  if (const char* s = std::getenv("LDRN_MUTATION_SEED")) seed = static_cast<unsigned>(std::strtoul(s, nullptr, 10));
  std::printf("ObsMutation seed %u (set LDRN_MUTATION_SEED to change)\n", seed);
  std::mt19937 rng(seed);
  const auto bases = corpus();
  ASSERT_GE(bases.size(), 2u);
  constexpr int kRuns = 3000;
  int opened = 0, silent = 0;
  std::size_t total_epochs = 0, total_errors = 0;
  for (int run = 0; run < kRuns; ++run) {
    const std::string& base = bases[static_cast<std::size_t>(run) % bases.size()];
    const std::string text = mutate(base, rng);
    const std::size_t max_calls = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 2;
    auto r = ObsReader::from_string(text, "m.obs");
    if (!r) {
      ASSERT_EQ(r.error().where.rfind("m.obs", 0), 0u) << "run " << run;
      ASSERT_FALSE(r.error().what.empty());
      continue;
    }
    ++opened;
    std::vector<gnss::ObsEpoch> eps;
    std::size_t calls = 0;
    while (auto ep = r->next()) {
      ASSERT_LT(++calls, max_calls) << "run " << run << ": more epochs than lines (hang?)";
      ASSERT_TRUE(valid_epoch(*ep)) << "run " << run;
      eps.push_back(std::move(*ep));
    }
    const ReadStats& st = r->stats();
    ASSERT_FALSE(r->fatal_error().has_value());
    ASSERT_EQ(st.epochs, eps.size());
    ASSERT_EQ(st.errors.size(), std::min(st.error_count, kMaxStoredErrors));
    ASSERT_LE(st.skipped_epochs + st.skipped_values, st.error_count);
    for (const auto& e : st.errors) ASSERT_EQ(e.where.rfind("m.obs:", 0), 0u) << e.where;
    total_epochs += eps.size();
    total_errors += st.error_count;
    if (eps.empty() && st.error_count == 0) ++silent;

    // What was read must be writable and read back cleanly.
    ReadStats st2;
    auto again = read_obs_string(format_obs(r->header(), eps), "w.obs", nullptr, &st2);
    ASSERT_TRUE(again.ok()) << "run " << run << ": " << again.error().message();
    ASSERT_EQ(st2.error_count, 0u) << "run " << run << ": " << st2.errors.at(0).message();
    ASSERT_EQ(again->size(), eps.size()) << "run " << run;
  }
  std::printf("opened %d of %d, epochs %zu, errors %zu, silent-empty %d\n", opened, kRuns, total_epochs,
              total_errors, silent);
  EXPECT_GT(opened, kRuns / 3);      // most mutations leave the header intact
  EXPECT_GT(total_errors, 500u);     // damage is noticed
  EXPECT_LT(silent, kRuns / 20);     // and rarely swallowed without a trace
}

}  // namespace
}  // namespace ldrn::rinex
