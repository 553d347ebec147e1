#include "rover/app/rtk_postprocess.hpp"
#include "rover/app/fixed_integers_log.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>

#include "common/gnss/constants.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "common/solution/pos_file.hpp"
#include "rover/config/antennas.hpp"
#include "rover/config/aperture_config.hpp"
#include "rover/rtk/engine.hpp"
#include "rover/rtk/numerics/aperture.hpp"

namespace ldrn::rover {

namespace {

solution::Quality quality_of(rtk::FixStatus s) {
  switch (s) {
    case rtk::FixStatus::kFixed: return solution::Quality::kFix;
    case rtk::FixStatus::kFloat: return solution::Quality::kFloat;
    default: return solution::Quality::kSingle;
  }
}

// ARP = marker + antenna delta (height up, east, north) in local ENU.
gnss::Vec3 apply_delta_hen(const gnss::Vec3& marker, const gnss::Vec3& hen) {
  if (hen.isZero()) return marker;
  const gnss::Mat3 R = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(marker));
  return marker + R.transpose() * gnss::Vec3(hen.y(), hen.z(), hen.x());
}

void write_diag_header(std::FILE* f) {
  std::fputs(
      "gps_week,gps_tow_s,status,n_candidates,n_screened,n_dd,nis_per_dof,nis_threshold,float_trials,"
      "aperture_trials,ils_dim,q1,q2,mu,pf_ils,reset,float_test_failed,fit_rejected,age_s,excluded,screened\n",
      f);
}

void write_diag_row(std::FILE* f, const rtk::EpochSolution& s) {
  const auto& d = s.diag;
  std::string excl, scr;
  for (const auto& e : d.excluded) excl += fmt::format("{}{}:{}:{}", excl.empty() ? "" : " ", e.sat.to_string(),
                                                       e.freq.to_string(), e.stage);
  for (const auto& x : d.screened)
    scr += fmt::format("{}{}:{}:{}", scr.empty() ? "" : " ", x.sat.to_string(), x.sig.code(), x.reason);
  fmt::print(f, "{},{:.3f},{},{},{},{},{:.4f},{:.2f},{},{},{},{:.4f},{:.4f},{:.4f},{:.3e},{},{},{},{:.3f},{},{}\n",
             s.time.week(), s.time.tow_s(), rtk::to_string(s.status), d.n_candidates, d.n_screened, d.n_dd,
             d.nis_per_dof, d.nis_threshold, d.float_trials, d.aperture_trials, d.ils_dim, d.q1, d.q2, d.mu, d.pf_ils,
             d.reset ? 1 : 0, d.float_test_failed ? 1 : 0, d.fit_rejected ? 1 : 0, d.age_s, excl, scr);
}

class Progress {
 public:
  Progress(bool on, double span_s) : on_(on && isatty(fileno(stderr))), span_s_(span_s) {}
  void update(double done_s, size_t epochs, size_t fixed) {
    if (!on_ || ++calls_ % 20 != 0) return;
    const double f = span_s_ > 0 ? std::min(1.0, done_s / span_s_) : 0.0;
    const int w = 40, n = static_cast<int>(f * w);
    std::fprintf(stderr, "\r[%s%s] %3.0f%%  %zu epochs  %zu fixed", std::string(static_cast<size_t>(n), '#').c_str(),
                 std::string(static_cast<size_t>(w - n), ' ').c_str(), 100 * f, epochs, fixed);
  }
  void done() {
    if (on_) std::fputs("\n", stderr);
  }

 private:
  bool on_;
  double span_s_;
  size_t calls_ = 0;
};

}  // namespace

int run_rtk_postprocess(const PostprocessArgs& a, PostprocessSummary* summary_out) {
  const auto t0 = std::chrono::steady_clock::now();
  nav::NavStore nav;
  for (const auto& p : a.nav_files) {
    auto nf = nav::read_nav(p);
    if (!nf) {
      fmt::print(stderr, "error: {}\n", nf.error().message());
      return 2;
    }
    if (nf->skipped_records > 0 && !a.quiet)
      fmt::print(stderr, "warning: {}: {} navigation records skipped (first: {})\n", p, nf->skipped_records,
                 nf->errors.empty() ? "?" : nf->errors.front().message());
    nav::load_into(nav, *nf);
  }
  if (nav.size() == 0) {
    fmt::print(stderr, "error: no usable ephemerides in {}\n", fmt::join(a.nav_files, ", "));
    return 2;
  }
  auto rover = rinex::ObsReader::open(a.rover_obs);
  if (!rover) {
    fmt::print(stderr, "error: {}\n", rover.error().message());
    return 2;
  }
  auto base = rinex::ObsReader::open(a.base_obs);
  if (!base) {
    fmt::print(stderr, "error: {}\n", base.error().message());
    return 2;
  }
  gnss::Vec3 base_pos;
  if (a.base_ecef_m) {
    base_pos = *a.base_ecef_m;
  } else if (base->header().approx_position_ecef_m && base->header().approx_position_ecef_m->norm() > 6e6) {
    base_pos = *base->header().approx_position_ecef_m;
  } else {
    fmt::print(stderr, "error: {}: no APPROX POSITION XYZ; give --base-ecef or --base-llh\n", a.base_obs);
    return 2;
  }
  base_pos = apply_delta_hen(base_pos, base->header().antenna_delta_hen_m);
  const gnss::Vec3 rover_delta = rover->header().antenna_delta_hen_m;

  auto ant = load_antenna_models(a.options, base->header().antenna_type);
  if (!ant) {
    fmt::print(stderr, "error: {}\n", ant.error().message());
    return 2;
  }
  if (!a.quiet)
    for (const auto& n : ant->notes) fmt::print(stderr, "note: {}\n", n);

  auto table = load_difference_table(a.options);
  if (!table) {
    fmt::print(stderr, "error: {}\n", table.error().message());
    return 2;
  }
  rtk::RtkEngine engine(a.options, nav, base_pos, ant->models, std::move(*table));

  auto pw = solution::PosWriter::open(a.out_pos, {a.llh ? solution::PosFormat::kLlh : solution::PosFormat::kXyz,
                                                  solution::TimeForm::kCalendar});
  if (!pw) {
    fmt::print(stderr, "error: {}\n", pw.error().message());
    return 2;
  }
  solution::PosHeaderInfo hi;
  hi.input_files = {a.rover_obs, a.base_obs};
  for (const auto& n : a.nav_files) hi.input_files.push_back(n);
  hi.options = {{"pos mode", "Kinematic"},
                {"solution", "Forward"},
                {"elev mask", fmt::format("{:.1f} deg", a.options.elevation_min_deg)},
                {"amb res", fmt::format("LAMBDA + difference test (fixed failure rate {})", a.options.pf_bar)},
                {"config", a.config_desc}};
  hi.ref_pos_ecef_m = base_pos;
  pw->write_header(hi);
  const std::string diag_path = a.out_diag.empty() ? a.out_pos + ".diag.csv" : a.out_diag;
  std::FILE* diag = std::fopen(diag_path.c_str(), "w");
  if (!diag) {
    fmt::print(stderr, "error: {}: cannot open for writing\n", diag_path);
    return 2;
  }
  write_diag_header(diag);
  FixedIntegerLog fixed_log(a.out_pos + ".fixed_dd.csv");  // the fixed DD integers (fixed_integers_log.hpp)

  PostprocessSummary sum;
  std::optional<gnss::ObsEpoch> base_cur = base->next(), base_next = base->next();
  const auto& rh = rover->header();
  double span = 0;
  // Progress span from the header's first observation to the base's; unknown end: by epochs.
  Progress progress(a.progress && !a.quiet, 0.0);
  (void)span;
  std::optional<gnss::GpsTime> first_t;
  (void)rh;
  while (auto re = rover->next()) {
    if (!first_t) first_t = re->time;
    // Latest base epoch at or before the rover epoch (1 ms tolerance).
    while (base_next && base_next->time - re->time <= 1e-3) {
      base_cur = std::move(base_next);
      base_next = base->next();
    }
    const gnss::ObsEpoch* b = (base_cur && base_cur->time - re->time <= 1e-3) ? &*base_cur : nullptr;
    rtk::EpochSolution s = engine.process(*re, b);
    ++sum.epochs;
    switch (s.status) {
      case rtk::FixStatus::kFixed: ++sum.fixed; break;
      case rtk::FixStatus::kFloat: ++sum.floats; break;
      case rtk::FixStatus::kSingle: ++sum.single; break;
      case rtk::FixStatus::kNone: ++sum.none; break;
    }
    write_diag_row(diag, s);
    fixed_log.write(s);
    if (a.on_epoch) a.on_epoch(s);
    if (s.status != rtk::FixStatus::kNone) {
      solution::PosRecord rec;
      rec.t = s.time;
      // Report the marker: ARP minus the rover's antenna delta.
      rec.r_ecef_m = rover_delta.isZero() ? s.r_ecef_m : apply_delta_hen(s.r_ecef_m, -rover_delta);
      rec.q = quality_of(s.status);
      rec.ns = s.n_sats;
      if (s.status != rtk::FixStatus::kSingle) rec.cov_ecef_m2 = s.cov_r_m2;
      rec.age_s = s.diag.age_s;
      rec.ratio = s.status == rtk::FixStatus::kFixed ? std::min(s.ratio, 999.9) : 0.0;
      if (auto st = pw->write(rec); !st) {
        fmt::print(stderr, "error: {}\n", st.error().message());
        std::fclose(diag);
        return 2;
      }
    }
    progress.update(0, sum.epochs, sum.fixed);
  }
  progress.done();
  std::fclose(diag);
  pw->flush();
  sum.rover_skipped = rover->stats().skipped_epochs;
  sum.base_skipped = base->stats().skipped_epochs;
  for (auto* r : {&*rover, &*base}) {
    if (r->fatal_error()) {
      fmt::print(stderr, "error: {}\n", r->fatal_error()->message());
      return 2;
    }
    if (r->stats().skipped_epochs > 0 && !a.quiet)
      fmt::print(stderr, "warning: {} bad epochs skipped (first: {})\n", r->stats().skipped_epochs,
                 r->stats().errors.empty() ? "?" : r->stats().errors.front().message());
  }
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.quiet)
    fmt::print(stderr, "{} epochs: {} fixed, {} float, {} single, {} none ({:.3f} s, {:.0f} epochs/s) -> {}, {}\n",
               sum.epochs, sum.fixed, sum.floats, sum.single, sum.none, sum.wall_s,
               sum.wall_s > 0 ? static_cast<double>(sum.epochs) / sum.wall_s : 0.0, a.out_pos, diag_path);
  if (summary_out) *summary_out = sum;
  return 0;
}

}  // namespace ldrn::rover
