// ldrn_ifgen: open-sky static-receiver IF recording (SigMF) from a RINEX navigation file.
//   ldrn_ifgen --nav SEPT1890.23P --llh 35.68,139.77,40 --start-week 2269 --start-tow 525600
//              --duration 60 --band L1 --format ci16 --out /tmp/sky
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/gnss/constants.hpp"
#include "common/gnss/frames.hpp"
#include "common/nav/rinex_nav.hpp"
#include "sim/ifgen/ifgen.hpp"
#include "sim/ifgen/open_sky_source.hpp"

int main(int argc, char** argv) {
  using namespace ldrn;
  CLI::App app{"LDRN open-sky IF generator"};
  std::string nav_path, out = "-", band = "L1", format = "ci8", systems = "GES";
  std::vector<double> llh{35.68, 139.77, 40.0};
  int week = 0;
  double tow = 0, duration = 10, rate = 5e6, bw = 4e6, cn0_z = 47, cn0_h = 39, mask = 10;
  uint64_t seed = 1;
  app.add_option("--nav", nav_path, "RINEX navigation file")->required();
  app.add_option("--llh", llh, "receiver latitude,longitude (deg), height (m)")->expected(3)->delimiter(',');
  app.add_option("--start-week", week, "GPS week")->required();
  app.add_option("--start-tow", tow, "GPS time of week, s")->required();
  app.add_option("--duration", duration, "seconds");
  app.add_option("--rate", rate, "sample rate, Hz");
  app.add_option("--bandwidth", bw, "filter bandwidth (two-sided), Hz");
  app.add_option("--band", band, "L1 or L2")->check(CLI::IsMember({"L1", "L2"}));
  app.add_option("--format", format, "ci8 or ci16")->check(CLI::IsMember({"ci8", "ci16"}));
  app.add_option("--systems", systems, "letters of the systems to simulate (G, E, S)");
  app.add_option("--cn0-zenith", cn0_z, "dB-Hz");
  app.add_option("--cn0-horizon", cn0_h, "dB-Hz");
  app.add_option("--mask", mask, "elevation mask, deg");
  std::vector<double> sbas_cn0;
  app.add_option("--sbas-cn0", sbas_cn0,
                 "C/N0 (dB-Hz) of the SBAS satellites above the mask at the start, in PRN order, one value each "
                 "(cycled when fewer); printed as 'sbas_cn0 SAT DBHZ'")
      ->delimiter(',');
  double sbas_cn0_after = 0;
  app.add_option("--sbas-cn0-after", sbas_cn0_after,
                 "seconds from the start after which --sbas-cn0 applies (before: the elevation model, so a "
                 "receiver acquires and syncs first; an attenuation step)");
  std::vector<std::string> fades;
  app.add_option("--fade", fades,
                 "FROM_S,TO_S,DB: every satellite's C/N0 lowered by DB over [FROM_S, TO_S) seconds from the start "
                 "(a blockage; repeatable)");
  app.add_option("--seed", seed, "noise seed");
  app.add_option("--out", out, "output base path ('-' = raw samples to stdout)");
  bool iodc_equals_iode = false;
  app.add_flag("--lnav-iodc-equals-iode", iodc_equals_iode,
               "broadcast IODC = IODE (drops the 2 IODC MSBs): gnss-sdr 0.0.17 accepts an LNAV ephemeris only "
               "when the whole IODC equals IODE");
  std::optional<double> upload_at;
  app.add_option("--upload-at", upload_at,
                 "LNAV data upload at this GPS time of week (s, the start's week or the next): from the next frame "
                 "every GPS satellite sends a new IODE/IODC (sim/navsym/nav_symbols.hpp); default none");
  std::vector<double> truth_at;
  app.add_option("--truth-at", truth_at, "print the channel states (pseudorange = c delay) at these TOWs and exit");
  CLI11_PARSE(app, argc, argv);

  auto nf = nav::read_nav(nav_path);
  if (!nf) {
    std::cerr << nf.error().message() << "\n";
    return 1;
  }
  if (iodc_equals_iode)
    for (auto& e : nf->ephemerides)
      if (auto* k = std::get_if<nav::KeplerEph>(&e); k && k->sat.sys == gnss::System::Gps) k->iodc = k->iode;
  nav::NavStore store;
  nav::load_into(store, *nf);
  sim::OpenSkyOptions so;
  so.r_rx_ecef_m = gnss::ecef_from_geodetic({llh[0] * gnss::kDegToRad, llh[1] * gnss::kDegToRad, llh[2]});
  so.elevation_mask_deg = mask;
  so.cn0_zenith_dbhz = cn0_z;
  so.cn0_horizon_dbhz = cn0_h;
  so.signals.clear();
  sim::IfOptions io;
  io.sample_rate_hz = rate;
  io.filter_bandwidth_hz = bw;
  io.noise_seed = seed;
  io.format = format == "ci8" ? sim::SampleFormat::kCi8 : sim::SampleFormat::kCi16;
  io.nav_data.lnav_utc = sim::lnav_utc_from_header(*nf);
  if (upload_at) {
    if (*upload_at < 0 || *upload_at >= gnss::kSecondsPerWeek) {
      std::cerr << "--upload-at: " << *upload_at << " is not a time of week (0 <= TOW < 604800)\n";
      return 1;
    }
    auto t = gnss::GpsTime::from_week_tow(week, *upload_at);
    if (*upload_at < tow) t += gnss::kSecondsPerWeek;
    io.nav_data.upload_at = t;
  }
  if (band == "L1") {
    if (systems.find('G') != std::string::npos) so.signals.push_back(gnss::signals::kGpsL1CA);
    if (systems.find('E') != std::string::npos) so.signals.push_back(gnss::signals::kGalE1BC);
    if (systems.find('S') != std::string::npos) so.signals.push_back(gnss::signals::kSbasL1);
    io.center_frequency_hz = gnss::kFreqL1_hz;
  } else {
    so.signals.push_back(gnss::signals::kGpsL2CML);
    io.center_frequency_hz = gnss::kFreqL2_hz;
  }
  const auto start = gnss::GpsTime::from_week_tow(week, tow);
  if (!sbas_cn0.empty()) {
    if (sbas_cn0_after > 0) so.cn0_of_from = start + sbas_cn0_after;
    const sim::OpenSkySource probe(store, so);
    size_t i = 0;
    for (const auto& c : probe.channels_at(start)) {  // in satellite order
      if (c.sat.sys != gnss::System::Sbas || so.cn0_dbhz_of.count(c.sat)) continue;
      so.cn0_dbhz_of[c.sat] = sbas_cn0[i++ % sbas_cn0.size()];
      std::fprintf(out == "-" ? stderr : stdout, "sbas_cn0 %s %.2f\n", c.sat.to_string().c_str(), so.cn0_dbhz_of[c.sat]);
    }
  }
  for (const auto& f : fades) {
    double a = 0, b = 0, db = 0;
    if (std::sscanf(f.c_str(), "%lf,%lf,%lf", &a, &b, &db) != 3 || !(b > a) || !(db >= 0)) {
      std::cerr << "--fade: '" << f << "' is not FROM_S,TO_S,DB with FROM_S < TO_S and DB >= 0\n";
      return 2;
    }
    so.fades.push_back({start + a, start + b, db, {}});
  }
  sim::OpenSkySource src(store, so);
  if (!truth_at.empty()) {
    for (double t : truth_at) {
      const auto tr = gnss::GpsTime::from_week_tow(week, t);
      for (const auto& c : src.channels_at(tr)) {
        const double el = src.elevation_rad(c.sat, tr).value_or(0) * gnss::kRadToDeg;
        std::printf("%.3f %s %s P=%.3f m doppler=%.3f Hz cn0=%.1f el=%.1f\n", t, c.sat.to_string().c_str(), c.sig.code().c_str(),
                    c.paths[0].delay_s * gnss::kSpeedOfLight_mps, c.paths[0].doppler_hz, c.cn0_dbhz, el);
      }
    }
    return 0;
  }
  auto r = sim::generate_if(src, store, io, start, duration, out);
  if (!r) {
    std::cerr << r.error().message() << "\n";
    return 1;
  }
  std::FILE* log = out == "-" ? stderr : stdout;
  std::fprintf(log, "ldrn_ifgen: %lld samples, up to %d signals, clipped %lld, warnings %zu\n",
               static_cast<long long>(r->samples), r->max_signals, static_cast<long long>(r->clipped_samples),
               r->warnings.size());
  for (const auto& s : r->signals) std::fprintf(log, "  %s\n", s.c_str());
  for (size_t i = 0; i < r->warnings.size() && i < 10; ++i) std::fprintf(log, "  warning: %s\n", r->warnings[i].c_str());
  return 0;
}
