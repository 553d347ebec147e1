// ldrn_ntrip: helpers around the caster.
//   ldrn_ntrip adduser --file USERS --user NAME (--password PW | --password-stdin) [--read LIST] [--upload LIST]
//   ldrn_ntrip decode IN.rtcm --ref "YYYY/MM/DD HH:MM:SS" --out OUT.obs
//       our own RTCM 3 decoder (common/rtcm, as the caster's uploads use it) -> RINEX 3.04
//   ldrn_ntrip compare A.obs B.obs [--code-tol-m T] [--phase-tol-cyc T] [--min-values N]
//       values present in both (same epoch, satellite, signal): code, phase (modulo whole cycles:
//       decoders may shift an arc by an integer) and C/N0; exit 0 when every one is within the
//       tolerances and at least N were compared. Prints one summary line "compare: ...".
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <set>

#include "common/rinex/obs.hpp"
#include "ldrn_server/ntrip/upload.hpp"
#include "ldrn_server/ntrip/users.hpp"

namespace {

using namespace ldrn;

int adduser(const std::string& file, const std::string& user, std::string password, bool from_stdin,
            const std::string& read, const std::string& upload, int iterations) {
  if (from_stdin) std::getline(std::cin, password);
  if (password.empty()) {
    fmt::print(stderr, "ldrn_ntrip adduser: empty password\n");
    return 2;
  }
  if (auto s = server::ntrip::add_user(file, user, password, read, upload, iterations); !s) {
    fmt::print(stderr, "ldrn_ntrip adduser: {}\n", s.error().message());
    return 2;
  }
  fmt::print("ldrn_ntrip: user {} in {} (read '{}', upload '{}')\n", user, file, read, upload);
  return 0;
}

int decode(const std::string& in_path, const std::string& ref_text, const std::string& out_path) {
  auto ref = gnss::parse_gps_time(ref_text);
  if (!ref) {
    fmt::print(stderr, "ldrn_ntrip decode: --ref: {}\n", ref.error().message());
    return 2;
  }
  std::ifstream in(in_path, std::ios::binary);
  if (!in) {
    fmt::print(stderr, "ldrn_ntrip decode: cannot open {}\n", in_path);
    return 2;
  }
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  server::ntrip::UploadDecoder dec(in_path);
  std::vector<gnss::ObsEpoch> epochs;
  std::optional<rtcm::StationPosition> pos;
  std::optional<rtcm::StationDescriptors> desc;
  gnss::GpsTime t = *ref;
  constexpr std::size_t kPiece = 4096;
  for (std::size_t a = 0; a < bytes.size(); a += kPiece) {
    const std::size_t n = std::min(kPiece, bytes.size() - a);
    auto out = dec.push(std::span<const uint8_t>(bytes).subspan(a, n), t);
    if (!out) {
      fmt::print(stderr, "ldrn_ntrip decode: {}\n", out.error().message());
      return 1;
    }
    for (auto& e : out->epochs) {
      t = e.time;  // follow the stream (a capture may be longer than half a week from --ref)
      epochs.push_back(std::move(e));
    }
    if (out->position) pos = out->position;
    if (out->descriptors) desc = out->descriptors;
  }
  if (auto e = dec.flush()) epochs.push_back(*e);
  if (epochs.empty()) {
    fmt::print(stderr, "ldrn_ntrip decode: no observation epochs in {}\n", in_path);
    return 1;
  }
  rinex::ObsHeader h;
  h.program = "ldrn_ntrip decode";
  h.marker_name = desc ? fmt::format("RTCM {}", desc->station_id) : "RTCM";
  if (desc) h.receiver_type = desc->receiver_type, h.antenna_type = desc->antenna_descriptor;
  if (pos) h.approx_position_ecef_m = gnss::Vec3(pos->r_arp_ecef_m[0], pos->r_arp_ecef_m[1], pos->r_arp_ecef_m[2]);
  std::map<gnss::System, std::set<gnss::Signal>> sigs;
  for (const auto& e : epochs)
    for (const auto& s : e.sats)
      for (const auto& o : s.signals) sigs[s.sat.sys].insert(o.sig);
  for (const auto& [sys, set] : sigs)
    for (const auto& s : set)
      for (char k : {'C', 'L', 'D', 'S'}) h.obs_types[sys].push_back(std::string(1, k) + s.code());
  h.time_first_obs = epochs.front().time;
  if (auto s = rinex::write_obs(out_path, h, epochs); !s) {
    fmt::print(stderr, "ldrn_ntrip decode: {}\n", s.error().message());
    return 2;
  }
  const auto& st = dec.stats();
  fmt::print("decode: frames={} epochs={} ephemerides={} ignored_messages={} out={}\n", st.frames, epochs.size(),
             st.ephemerides, st.ignored_messages, out_path);
  return 0;
}

int compare(const std::string& a_path, const std::string& b_path, double code_tol, double phase_tol, double cn0_tol,
            std::size_t min_values) {
  auto a = rinex::read_obs(a_path);
  auto b = rinex::read_obs(b_path);
  if (!a || !b) {
    fmt::print(stderr, "ldrn_ntrip compare: {}\n", (!a ? a.error() : b.error()).message());
    return 2;
  }
  std::map<int64_t, const gnss::ObsEpoch*> bt;
  for (const auto& e : *b) bt[std::llround(e.time.seconds_since_epoch() * 1000.0)] = &e;
  std::size_t epochs = 0, code = 0, phase = 0, cn0 = 0, bad = 0;
  double max_code = 0, max_phase = 0, max_cn0 = 0;
  std::string first_bad;
  for (const auto& ea : *a) {
    auto it = bt.find(std::llround(ea.time.seconds_since_epoch() * 1000.0));
    if (it == bt.end()) continue;
    ++epochs;
    for (const auto& sa : ea.sats) {
      const auto* sb = it->second->find(sa.sat);
      if (!sb) continue;
      for (const auto& oa : sa.signals) {
        const auto* ob = sb->find(oa.sig);
        if (!ob) continue;
        auto note = [&](double d, double tol, double& max, std::size_t& n, const char* what) {
          ++n;
          max = std::max(max, d);
          if (d > tol && bad++ == 0)
            first_bad = fmt::format("{} {} {} {}: {:.6f}", ea.time.to_string(), sa.sat.to_string(), oa.sig.to_string(), what, d);
        };
        if (oa.pseudorange_m && ob->pseudorange_m)
          note(std::abs(*oa.pseudorange_m - *ob->pseudorange_m), code_tol, max_code, code, "code");
        if (oa.carrier_cyc && ob->carrier_cyc) {
          const double d = *oa.carrier_cyc - *ob->carrier_cyc;
          note(std::abs(d - std::round(d)), phase_tol, max_phase, phase, "phase");
        }
        if (oa.cn0_dbhz && ob->cn0_dbhz) note(std::abs(*oa.cn0_dbhz - *ob->cn0_dbhz), cn0_tol, max_cn0, cn0, "cn0");
      }
    }
  }
  const std::size_t values = code + phase + cn0;
  fmt::print("compare: epochs_common={} code={} phase={} cn0={} max_code_diff_m={:.4f} max_phase_diff_cyc={:.4f} "
             "max_cn0_diff_dbhz={:.3f} out_of_tolerance={}{}\n",
             epochs, code, phase, cn0, max_code, max_phase, max_cn0, bad, bad ? " first: " + first_bad : "");
  return bad == 0 && values >= min_values ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ldrn_ntrip: NTRIP users file, RTCM 3 decode to RINEX, RINEX comparison"};
  app.require_subcommand(1);
  auto* add = app.add_subcommand("adduser", "add or replace a user in an NTRIP users file (salted PBKDF2-SHA256)");
  std::string file, user, password, read = "*", upload;
  bool pw_stdin = false;
  int iterations = ldrn::server::ntrip::kDefaultPbkdf2Iterations;
  add->add_option("--file", file, "users file (created if absent)")->required();
  add->add_option("--user", user, "user name")->required();
  add->add_option("--password", password, "password (visible in ps: prefer --password-stdin)");
  add->add_flag("--password-stdin", pw_stdin, "read the password from the first line of stdin");
  add->add_option("--read", read, "mountpoints the user may read: '*', '' or a comma list");
  add->add_option("--upload", upload, "mountpoints the user may upload to: '*', '' or a comma list");
  add->add_option("--iterations", iterations, "PBKDF2 iterations")->check(CLI::Range(1000, 10000000));
  auto* dec = app.add_subcommand("decode", "RTCM 3 file -> RINEX 3.04 observations with our decoder");
  std::string in, ref, out;
  dec->add_option("input", in, "RTCM 3 file")->required()->check(CLI::ExistingFile);
  dec->add_option("--ref", ref, "GPST near the data (MSM carries only the time of week)")->required();
  dec->add_option("--out", out, "RINEX output")->required();
  auto* cmp = app.add_subcommand("compare", "compare two RINEX observation files value by value");
  std::string a, b;
  double code_tol = 0.001, phase_tol = 0.001, cn0_tol = 0.5;
  std::size_t min_values = 1;
  cmp->add_option("a", a)->required()->check(CLI::ExistingFile);
  cmp->add_option("b", b)->required()->check(CLI::ExistingFile);
  cmp->add_option("--code-tol-m", code_tol, "pseudorange tolerance, m");
  cmp->add_option("--phase-tol-cyc", phase_tol, "carrier phase tolerance modulo whole cycles, cycles");
  cmp->add_option("--cn0-tol-dbhz", cn0_tol, "C/N0 tolerance, dB-Hz");
  cmp->add_option("--min-values", min_values, "fail when fewer values were compared");
  CLI11_PARSE(app, argc, argv);
  if (add->parsed()) return adduser(file, user, password, pw_stdin, read, upload, iterations);
  if (dec->parsed()) return decode(in, ref, out);
  return compare(a, b, code_tol, phase_tol, cn0_tol, min_values);
}
