#include "sim/app/if_run.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "sim/ifgen/ifgen.hpp"

namespace ldrn::sim {

gnss::Result<std::vector<ManifestEntry>> run_if(World& w, const IfRunOptions& opt) {
  std::vector<ManifestEntry> files;
  std::filesystem::create_directories(opt.out_dir);
  const double seconds = std::min(opt.seconds, w.duration_s);
  const bool have_l2 = std::find(w.sc.sky.signals.begin(), w.sc.sky.signals.end(), SignalKind::kGpsL2C) != w.sc.sky.signals.end();
  struct Rx {
    ReceiverModel model;
    std::string role;
  };
  std::vector<Rx> rxs{{w.rover_model(), "rover"}};
  for (const auto& s : w.stations)
    if (s.spec.write_obs) rxs.push_back({w.station_model(s), s.spec.role});
  const World& cw = w;
  for (const auto& rx : rxs) {
    ScenarioChannelSource src(*w.geo, w.sc, rx.model, [&cw](const gnss::GpsTime& t, gnss::Vec3& p, gnss::Vec3& v) {
      const RouteState s = cw.rover_at(t - cw.sc.start_time);
      p = s.p_enu_m;
      v = s.v_enu_mps;
    });
    for (int band = 0; band < (opt.l2 && have_l2 ? 2 : 1); ++band) {
      IfOptions io;
      io.sample_rate_hz = opt.sample_rate_hz;
      io.center_frequency_hz = band == 0 ? gnss::kFreqL1_hz : gnss::kFreqL2_hz;
      io.noise_seed = w.seed * 1000 + files.size() + 1;
      io.nav_data = nav_data_options(w);
      io.description = w.sc.name + " " + rx.model.id + (band == 0 ? " L1" : " L2");
      const std::string base = rx.model.id + (band == 0 ? "_L1" : "_L2");
      auto r = generate_if(src, w.sky->store(), io, w.sc.start_time, seconds,
                           (std::filesystem::path(opt.out_dir) / base).string());
      if (!r) return r.error();
      files.push_back({"if_data", base + ".sigmf-data", rx.model.id, rx.role, std::nullopt});
      files.push_back({"if_meta", base + ".sigmf-meta", rx.model.id, rx.role, std::nullopt});
      if (std::filesystem::exists(std::filesystem::path(opt.out_dir) / (base + ".navsym.txt")))
        files.push_back({"if_symbols", base + ".navsym.txt", rx.model.id, rx.role, std::nullopt});
    }
  }
  return files;
}

namespace {

// The channel states of a source, restricted to a set of signals.
class SignalFilter final : public ChannelSource {
 public:
  SignalFilter(const ChannelSource& src, std::vector<gnss::Signal> keep) : src_(src), keep_(std::move(keep)) {}
  std::vector<ChannelState> channels_at(const gnss::GpsTime& t_rx) const override {
    auto v = src_.channels_at(t_rx);
    if (keep_.empty()) return v;
    std::erase_if(v, [&](const ChannelState& c) { return std::find(keep_.begin(), keep_.end(), c.sig) == keep_.end(); });
    return v;
  }

 private:
  const ChannelSource& src_;
  std::vector<gnss::Signal> keep_;
};

// The channel states of a source evaluated every step_s and interpolated in between: delay and
// carrier phase by cubic Hermite interpolation with the Doppler as slope (d delay/dt =
// -doppler lambda / c, d phase/dt = -doppler: the RINEX sign of sim/channel_state.hpp), Doppler,
// amplitude and C/N0 linearly. The Hermite error is h^4/384 times the largest fourth derivative:
// over h = 20 ms far below a micrometre for a satellite range. A signal whose state, path count
// or presence differs between the two bracketing evaluations makes the call exact at t (a
// transition is never smeared). The IF generator asks every 1 ms; the geometry (orbits,
// atmosphere, antenna, reflections) then runs once per step instead of once per block.
class InterpolatedSource final : public ChannelSource {
 public:
  InterpolatedSource(const ChannelSource& src, double step_s) : src_(src), step_s_(step_s) {}
  std::vector<ChannelState> channels_at(const gnss::GpsTime& t) const override {
    if (!(step_s_ > 1e-3)) return src_.channels_at(t);
    if (!ta_ || t < *ta_ || t > *tb_) bracket(t);
    const double h = step_s_, u = (t - *ta_) / h;
    const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u), h01 = u * u * (3 - 2 * u),
                 h11 = u * u * (u - 1);
    std::vector<ChannelState> out;
    out.reserve(a_.size());
    for (const auto& ca : a_) {
      const auto it = std::find_if(b_.begin(), b_.end(), [&](const ChannelState& c) { return c.sat == ca.sat && c.sig == ca.sig; });
      if (it == b_.end() || it->state != ca.state || it->paths.size() != ca.paths.size()) return src_.channels_at(t);
      const ChannelState& cb = *it;
      const double k = ca.sig.wavelength_m() / gnss::kSpeedOfLight_mps;  // s of delay per cycle
      ChannelState c = ca;
      c.t_rx = t;
      c.t_tx = ca.t_tx + u * (cb.t_tx - ca.t_tx);
      c.cn0_dbhz = ca.cn0_dbhz + u * (cb.cn0_dbhz - ca.cn0_dbhz);
      for (size_t i = 0; i < ca.paths.size(); ++i) {
        const SignalPath &pa = ca.paths[i], &pb = cb.paths[i];
        SignalPath& p = c.paths[i];
        p.delay_s = h00 * pa.delay_s + h10 * h * (-pa.doppler_hz * k) + h01 * pb.delay_s + h11 * h * (-pb.doppler_hz * k);
        p.carrier_phase_cyc =
            h00 * pa.carrier_phase_cyc + h10 * h * (-pa.doppler_hz) + h01 * pb.carrier_phase_cyc + h11 * h * (-pb.doppler_hz);
        p.doppler_hz = pa.doppler_hz + u * (pb.doppler_hz - pa.doppler_hz);
        p.amplitude = pa.amplitude + u * (pb.amplitude - pa.amplitude);
      }
      out.push_back(std::move(c));
    }
    if (out.size() != b_.size()) return src_.channels_at(t);
    return out;
  }

 private:
  // Evaluations at the grid points ta <= t <= tb = ta + step (the grid is fixed in GPS time).
  void bracket(const gnss::GpsTime& t) const {
    const gnss::GpsTime ref = gnss::GpsTime::from_week_tow(t.week(), 0.0);
    const gnss::GpsTime ta = ref + std::floor((t - ref) / step_s_) * step_s_;
    if (tb_ && std::abs(*tb_ - ta) < 1e-9) {
      a_ = std::move(b_);
    } else {
      a_ = src_.channels_at(ta);
    }
    ta_ = ta;
    tb_ = ta + step_s_;
    b_ = src_.channels_at(*tb_);
  }
  const ChannelSource& src_;
  double step_s_;
  mutable std::optional<gnss::GpsTime> ta_, tb_;
  mutable std::vector<ChannelState> a_, b_;
};

}  // namespace

gnss::Result<std::vector<gnss::Signal>> parse_signal_list(const std::string& text) {
  std::vector<gnss::Signal> out;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string s = text.substr(pos, comma - pos);
    const auto sys = s.size() == 3 ? gnss::system_from_rinex_char(s[0]) : std::nullopt;
    if (!sys) return gnss::Error{"--signals", "\"" + s + "\": expected system letter + RINEX code, e.g. G1C"};
    out.push_back(gnss::Signal{*sys, s[1], s[2]});
    pos = comma + 1;
  }
  return out;
}

gnss::Result<IfReport> stream_if(World& w, const IfStreamOptions& opt) {
  std::optional<ReceiverModel> model;
  if (opt.receiver_id == "rover") model = w.rover_model();
  for (const auto& s : w.stations)
    if (s.spec.id == opt.receiver_id) model = w.station_model(s);
  if (!model) {
    std::string ids = "rover";
    for (const auto& s : w.stations) ids += ", " + s.spec.id;
    return gnss::Error{"--receiver", "\"" + opt.receiver_id + "\" is not a receiver of " + w.sc.name + " (" + ids + ")"};
  }
  const World& cw = w;
  ScenarioChannelSource scen(*w.geo, w.sc, *model, [&cw](const gnss::GpsTime& t, gnss::Vec3& p, gnss::Vec3& v) {
    const RouteState s = cw.rover_at(std::max(0.0, t - cw.sc.start_time));
    p = s.p_enu_m;
    v = s.v_enu_mps;
  });
  SignalFilter filtered(scen, opt.signals);
  InterpolatedSource src(filtered, opt.geometry_step_s);
  IfOptions io;
  io.sample_rate_hz = opt.sample_rate_hz;
  io.filter_bandwidth_hz = opt.filter_bandwidth_hz.value_or(std::min(4.0e6, 0.8 * opt.sample_rate_hz));
  io.center_frequency_hz = opt.l2 ? gnss::kFreqL2_hz : gnss::kFreqL1_hz;
  io.format = opt.format;
  uint64_t id_hash = 0;
  for (char c : opt.receiver_id) id_hash = id_hash * 131 + static_cast<unsigned char>(c);
  io.noise_seed = w.seed * 1000003 + id_hash * 2 + (opt.l2 ? 1 : 0);
  io.nav_data = nav_data_options(w);
  io.description = w.sc.name + " " + model->id + (opt.l2 ? " L2" : " L1");
  const gnss::GpsTime start = w.sc.start_time + opt.from_s;
  const double seconds = opt.seconds.value_or(w.duration_s - opt.from_s);
  if (!(seconds > 0)) return gnss::Error{"--seconds", "the span ends before it starts"};
  return generate_if(src, w.sky->store(), io, start, seconds, opt.out);
}

}  // namespace ldrn::sim
