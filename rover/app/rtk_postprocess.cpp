#include "rover/app/rtk_postprocess.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fmt/format.h>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/antenna_delta.hpp"
#include "common/rinex/obs.hpp"
#include "rover/config/antennas.hpp"
#include "rover/config/aperture_config.hpp"
#include "rover/output/messages.hpp"
#include "rover/output/solution_output.hpp"
#include "rover/rtk/engine.hpp"
#include "rover/rtk/numerics/aperture.hpp"

namespace ldrn::rover {

namespace {

class Progress {
 public:
  explicit Progress(bool on) : on_(on && isatty(fileno(stderr))) {}
  void update(size_t epochs, size_t fixed) {
    if (!on_ || ++calls_ % 20 != 0) return;
    std::fprintf(stderr, "\r%zu epochs  %zu fixed", epochs, fixed);
  }
  void done() {
    if (on_) std::fputs("\n", stderr);
  }

 private:
  bool on_;
  size_t calls_ = 0;
};

// The base antenna position: --base-ecef/--base-llh, else the header's APPROX POSITION + delta.
gnss::Result<gnss::Vec3> base_position(const PostprocessArgs& a, const rinex::ObsHeader& h) {
  if (a.base_ecef_m) return rinex::arp_from_marker(*a.base_ecef_m, h.antenna_delta_hen_m);
  if (auto arp = rinex::header_arp_ecef_m(h)) return *arp;
  return gnss::Error{a.base_obs, "no APPROX POSITION XYZ; give --base-ecef or --base-llh"};
}

gnss::Result<SolutionOutput> open_output(const PostprocessArgs& a, const gnss::Vec3& base_pos,
                                         const gnss::Vec3& rover_delta_hen_m) {
  solution::PosHeaderInfo hi;
  hi.input_files = {a.rover_obs, a.base_obs};
  for (const auto& n : a.nav_files) hi.input_files.push_back(n);
  hi.options = {{"pos mode", "Kinematic"},
                {"solution", "Forward"},
                {"elev mask", fmt::format("{:.1f} deg", a.options.elevation_min_deg)},
                {"amb res", fmt::format("LAMBDA + difference test (fixed failure rate {})", a.options.pf_bar)},
                {"config", a.config_desc}};
  hi.ref_pos_ecef_m = base_pos;
  SolutionOutputOptions o;
  o.pos_path = a.out_pos;
  o.diag_path = a.out_diag;
  o.nmea_path = a.out_nmea;
  o.pos_format = {a.llh ? solution::PosFormat::kLlh : solution::PosFormat::kXyz, solution::TimeForm::kCalendar};
  o.rover_delta_hen_m = rover_delta_hen_m;
  return SolutionOutput::open(o, hi);
}

// Base epochs in time order; at(t) is the newest at or before t (1 ms tolerance), the rule
// `ldrn_rover live` applies to the epochs it has received.
class BaseFeed {
 public:
  explicit BaseFeed(rinex::ObsReader& r) : r_(r), cur_(r.next()), next_(r.next()) {}
  const gnss::ObsEpoch* at(const gnss::GpsTime& t) {
    while (next_ && next_->time - t <= 1e-3) {
      cur_ = std::move(next_);
      next_ = r_.next();
    }
    return (cur_ && cur_->time - t <= 1e-3) ? &*cur_ : nullptr;
  }

 private:
  rinex::ObsReader& r_;
  std::optional<gnss::ObsEpoch> cur_, next_;
};

int fail(const gnss::Error& e) {
  fmt::print(stderr, "error: {}\n", e.message());
  return 2;
}

}  // namespace

int run_rtk_postprocess(const PostprocessArgs& a, PostprocessSummary* summary_out) {
  const auto t0 = std::chrono::steady_clock::now();
  auto nav = load_nav_files(a.nav_files, a.quiet);
  if (!nav) return fail(nav.error());
  if (nav->size() == 0) return fail({fmt::format("{}", fmt::join(a.nav_files, ", ")), "no usable ephemerides"});
  auto rover = rinex::ObsReader::open(a.rover_obs);
  if (!rover) return fail(rover.error());
  auto base = rinex::ObsReader::open(a.base_obs);
  if (!base) return fail(base.error());
  auto base_pos = base_position(a, base->header());
  if (!base_pos) return fail(base_pos.error());
  auto ant = load_antenna_models(a.options, base->header().antenna_type);
  if (!ant) return fail(ant.error());
  if (!a.quiet)
    for (const auto& n : ant->notes) fmt::print(stderr, "note: {}\n", n);
  auto table = load_difference_table(a.options);
  if (!table) return fail(table.error());
  rtk::RtkEngine engine(a.options, *nav, *base_pos, ant->models, std::move(*table));
  auto out = open_output(a, *base_pos, rover->header().antenna_delta_hen_m);
  if (!out) return fail(out.error());

  BaseFeed base_feed(*base);
  Progress progress(a.progress && !a.quiet);
  size_t carried = 0;  // ambiguity_mode = confirmed: fixes published from the persistent engine
  while (auto re = rover->next()) {
    const gnss::ObsEpoch* be = base_feed.at(a.added_age_s > 0 ? re->time - a.added_age_s : re->time);
    const rtk::EpochSolution s = engine.process(*re, be);
    carried += s.diag.carried_confirmed ? 1 : 0;
    if (a.on_epoch) a.on_epoch(s);
    if (a.on_epoch_context) a.on_epoch_context({*re, be, s, *nav, *base_pos, ant->models});
    if (auto w = out->write(s); !w) return fail(w.error());
    progress.update(out->counts().epochs, out->counts().fixed);
  }
  progress.done();
  if (auto st = out->flush(); !st) return fail(st.error());
  for (const auto& [r, path] : {std::pair{&*rover, a.rover_obs}, std::pair{&*base, a.base_obs}}) {
    if (r->fatal_error()) return fail(*r->fatal_error());
    if (!a.quiet) fmt::print(stderr, "{}", observation_skip_warning(path, r->stats()));
  }

  const auto& c = out->counts();
  PostprocessSummary sum{c.epochs, c.fixed, c.floats, c.single, c.none,
                         rover->stats().skipped_epochs, base->stats().skipped_epochs,
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  if (!a.quiet)
    fmt::print(stderr, "{} epochs: {} fixed, {} float, {} single, {} none ({:.3f} s, {:.0f} epochs/s) -> {}, {}, {}\n",
               sum.epochs, sum.fixed, sum.floats, sum.single, sum.none, sum.wall_s,
               sum.wall_s > 0 ? static_cast<double>(sum.epochs) / sum.wall_s : 0.0, a.out_pos, out->diag_path(),
               out->nmea_path());
  if (!a.quiet && a.options.ambiguity_mode == rtk::AmbiguityMode::kConfirmed)
    fmt::print(stderr, "ambiguity_mode = confirmed: {} of the {} fixes from the persistent engine (confirmed by an epoch fix)\n",
               carried, sum.fixed);
  if (summary_out) *summary_out = sum;
  return 0;
}

}  // namespace ldrn::rover
