// `ldrn_rover calibrate-noise`: the stochastic model from data (rover/rtk/noise_calibration.hpp).
// Runs the engine over a static session with a known rover position; from every fixed epoch
// within --max-fix-error-m of it, the code and phase DD residuals at the known position; fits the
// single-difference variance V(el, C/N0) = a + b/sin²(el) + c·10^(−C/N0/10) per frequency and kind.
//
//   ldrn_rover calibrate-noise --rover R.obs --base B.obs --nav N [--nav N2 …]
//       (--rover-ecef X,Y,Z | --rover-llh LAT,LON,H) [--base-ecef … | --base-llh …]
//       [--profile P] [--config c.toml] [--set k=v …] [--max-fix-error-m 0.05] --out noise.csv
//
// Writes --out (noise_calibration.hpp: format_noise_file) and <out>.bins.csv, the χ²-consistency
// check per (frequency, kind, elevation bin, C/N0 bin): n, mean r²/E[r²] with the fitted model and
// with the configured one. The engine uses the file with `--set noise_model_file=noise.csv`.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>

#include "common/gnss/constants.hpp"
#include "rover/app/known_position_session.hpp"
#include "rover/app/rtk_postprocess.hpp"
#include "rover/config/rtk_config.hpp"
#include "rover/config/rtk_profiles.hpp"
#include "rover/rtk/noise_calibration.hpp"

namespace ldrn::rover {

namespace {
struct NoiseArgs : KnownPositionSession {
  double max_fix_error_m = 0.05;
} g;

}  // namespace

CLI::App* add_calibrate_noise_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("calibrate-noise",
                                 "estimate the code and phase noise variance vs elevation and C/N0 from fixed DD "
                                 "residuals of a static session with a known rover position; writes a CSV model");
  add_known_position_options(*cmd, g);
  cmd->add_option("--max-fix-error-m", g.max_fix_error_m,
                  "use fixed epochs within this distance of the known position (m)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", g.out, "output CSV (freq,kind,a_m2,b_m2,c_m2hz,...)")->required();
  return cmd;
}

int run_calibrate_noise_command() {
  const auto known = prepare_known_position_session(g, "calibrate-noise");
  if (!known) {
    fmt::print(stderr, "error: {}\n", known.error().message());
    return 2;
  }
  std::vector<rtk::NoiseSample> samples;
  size_t fixed = 0, fixed_used = 0;
  g.pp.on_epoch_context = [&](const EpochContext& c) {
    if (c.solution.status != rtk::FixStatus::kFixed) return;
    ++fixed;
    if ((c.solution.r_ecef_m - *known).norm() > g.max_fix_error_m) return;
    ++fixed_used;
    const rtk::NoiseEpochInput in{&c.rover, c.base, &c.nav, *known, c.base_ecef_m, &g.pp.options, &c.antennas};
    const auto s = rtk::noise_samples(in, c.solution.diag.residuals);
    samples.insert(samples.end(), s.begin(), s.end());
  };
  if (const int rc = run_rtk_postprocess(g.pp); rc != 0) return rc;
  if (samples.empty()) {
    fmt::print(stderr, "error: no fixed epoch within {} m of the known position: nothing to calibrate from\n",
               g.max_fix_error_m);
    return 2;
  }
  const auto fits = rtk::fit_noise(samples);
  const std::string comment = fmt::format("from {} DD residuals of {} fixed epochs within {} m of the known position "
                                          "({} fixed in all); rover {}, base {}",
                                          samples.size(), fixed_used, g.max_fix_error_m, fixed, g.pp.rover_obs,
                                          g.pp.base_obs);
  std::FILE* f = std::fopen(g.out.c_str(), "w");
  std::FILE* fb = std::fopen((g.out + ".bins.csv").c_str(), "w");
  if (!f || !fb) {
    fmt::print(stderr, "error: {}: cannot open for writing\n", f ? g.out + ".bins.csv" : g.out);
    if (f) std::fclose(f);
    if (fb) std::fclose(fb);
    return 2;
  }
  std::fputs(rtk::format_noise_file(fits, comment).c_str(), f);
  std::fclose(f);
  fmt::print(fb, "freq,kind,el_lo_deg,el_hi_deg,cn0_lo_dbhz,cn0_hi_dbhz,n,mean_norm_sq_fit,mean_norm_sq_cfg\n");
  for (const auto& fit : fits)
    for (const auto& b : fit.bins)
      if (b.n > 0)
        fmt::print(fb, "{}{},{},{:.0f},{:.0f},{:.1f},{:.1f},{},{:.3f},{:.3f}\n", gnss::to_rinex_char(fit.freq.sys),
                   fit.freq.band, rtk::to_string(fit.kind), b.el_lo_deg, b.el_hi_deg, b.cn0_lo_dbhz, b.cn0_hi_dbhz,
                   b.n, b.mean_norm_sq_fit, b.mean_norm_sq_cfg);
  std::fclose(fb);
  for (const auto& fit : fits) {
    if (!fit.fitted) {
      fmt::print(stderr, "{} {}: {} residuals, too few to fit\n", fit.freq.to_string(), rtk::to_string(fit.kind),
                 fit.n_used);
      continue;
    }
    const double s45 = std::sqrt(fit.coeffs.variance_m2(45 * gnss::kDegToRad, 45.0));
    fmt::print(stderr,
               "{} {}: {} residuals ({} rejected); SD sigma at 45 deg / 45 dB-Hz {:.4f} m; mean r^2/E[r^2] "
               "fitted {:.2f}, configured model {:.2f}\n",
               fit.freq.to_string(), rtk::to_string(fit.kind), fit.n_used, fit.n_rejected, s45, fit.mean_norm_sq_fit,
               fit.mean_norm_sq_cfg);
  }
  fmt::print(stderr, "-> {}, {}.bins.csv\n", g.out, g.out);
  return 0;
}

}  // namespace ldrn::rover
