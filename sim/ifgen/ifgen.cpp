#include "sim/ifgen/ifgen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/sdr/replica.hpp"
#include "sim/ifgen/ifgen_kernel.hpp"

namespace ldrn::sim {
using gnss::GpsTime;

std::string to_string(SampleFormat f) { return f == SampleFormat::kCi8 ? "ci8" : "ci16_le"; }

namespace {

constexpr int kTrigBits = detail::kTrigBits;
constexpr int kTrigSize = 1 << kTrigBits;
constexpr int kGaussBits = 16;

// One component of a channel's replica (common/sdr/replica.hpp): its table and amplitude.
struct ChannelComponent {
  const sdr::CodeTable* table = nullptr;
  float amplitude = 1.0f;  // ComponentSpec::amplitude
  bool data = false;       // modulated by the channel's symbols
};

struct Channel {
  gnss::SatId sat;
  gnss::Signal sig;
  sdr::SignalSpec spec;  // owns the tables
  std::vector<ChannelComponent> comps;
  int64_t units_per_s = 1023000;  // slots per second
  double carrier_hz = gnss::kFreqL1_hz;
  const nav::SymbolStream* symbols = nullptr;
  int64_t units_per_symbol = 20460;
  int64_t u_sym0 = 0;  // unit index of symbol 0
};

inline int64_t floor_div(int64_t a, int64_t b) {
  int64_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}
inline int64_t pos_mod(int64_t a, int64_t b) {
  int64_t r = a % b;
  return r < 0 ? r + b : r;
}

// Fixed-point unit position (integer unit index + fraction) of time t relative to epoch.
struct UnitPos {
  int64_t whole = 0;
  double frac = 0;
};
UnitPos unit_pos(const GpsTime& t, const GpsTime& epoch, int64_t ups) {
  const double f = t.frac_s() * static_cast<double>(ups);
  const double fl = std::floor(f);
  return {(t.whole_s() - epoch.whole_s()) * ups + static_cast<int64_t>(fl), f - fl};
}

}  // namespace

struct IfGenerator::Impl {
  const ChannelSource& src;
  const nav::NavStore& nav;
  IfOptions opt;
  GpsTime start, end, epoch;
  int n = 5000;  // samples per block
  int64_t block = 0;
  std::vector<float> cos_t, sin_t, gauss;
  uint64_t rng_state;
  std::vector<float> taps;
  std::vector<float> bi, bq;        // [history | block] raw sums
  std::vector<float> fi, fq;        // filtered block
  std::vector<float> vals;
  std::vector<int32_t> rounded;     // quantise(): interleaved I, Q before narrowing
  double gain = 0;
  double group_delay_s = 0;
  double target_rms = 24;
  IfReport report;
  std::map<std::pair<gnss::SatId, gnss::Signal>, std::unique_ptr<Channel>> channels;
  std::map<std::pair<gnss::SatId, gnss::Signal>, std::unique_ptr<nav::SymbolStream>> streams;
  std::vector<ChannelState> next_states;
  bool have_next = false;

  Impl(const ChannelSource& s, const nav::NavStore& nv, const IfOptions& o, const GpsTime& t0, double dur)
      : src(s), nav(nv), opt(o), start(t0), end(t0 + dur), rng_state(o.noise_seed * 0x9E3779B97F4A7C15ull + 1) {
    n = static_cast<int>(std::lround(opt.sample_rate_hz / 1000.0));
    epoch = GpsTime::from_week_tow(start.week(), 0.0);
    cos_t.resize(kTrigSize);
    sin_t.resize(kTrigSize);
    for (int i = 0; i < kTrigSize; ++i) {
      const double a = 2 * gnss::kPi * (i + 0.5) / kTrigSize;
      cos_t[i] = static_cast<float>(std::cos(a));
      sin_t[i] = static_cast<float>(std::sin(a));
    }
    std::mt19937_64 g(opt.noise_seed);
    std::normal_distribution<float> nd(0.0f, 1.0f);
    gauss.resize(1u << kGaussBits);
    for (auto& x : gauss) x = nd(g);
    target_rms = opt.agc_target_rms.value_or(opt.format == SampleFormat::kCi8 ? 24.0 : 2000.0);
    design_filter();
    group_delay_s = 0.5 * static_cast<double>(taps.size() - 1) / opt.sample_rate_hz;
    bi.assign(taps.size() - 1 + static_cast<size_t>(n), 0.0f);
    bq = bi;
    fi.assign(static_cast<size_t>(n), 0.0f);
    fq = fi;
  }

  void design_filter() {
    if (opt.filter_bandwidth_hz <= 0 || opt.filter_bandwidth_hz >= opt.sample_rate_hz) {
      taps = {1.0f};
      return;
    }
    const int t = std::max(1, opt.filter_taps | 1);
    const double fc = 0.5 * opt.filter_bandwidth_hz / opt.sample_rate_hz;  // cycles/sample
    double sum = 0;
    std::vector<double> h(static_cast<size_t>(t));
    for (int k = 0; k < t; ++k) {
      const double m = k - (t - 1) / 2.0;
      const double sinc = m == 0 ? 2 * fc : std::sin(2 * gnss::kPi * fc * m) / (gnss::kPi * m);
      const double w = 0.54 - 0.46 * std::cos(2 * gnss::kPi * k / (t - 1));  // Hamming
      h[static_cast<size_t>(k)] = sinc * w;
      sum += h[static_cast<size_t>(k)];
    }
    taps.resize(h.size());
    for (size_t k = 0; k < h.size(); ++k) taps[k] = static_cast<float>(h[k] / sum);
  }

  const nav::SymbolStream* stream(const gnss::SatId& sat, const gnss::Signal& sig) {
    auto key = std::make_pair(sat, sig);
    auto it = streams.find(key);
    if (it != streams.end()) return it->second.get();
    auto r = make_symbol_stream(nav, sat, sig, start - 1.0, end + 1.0, opt.nav_data);
    std::unique_ptr<nav::SymbolStream> p;
    if (r) {
      p = std::make_unique<nav::SymbolStream>(std::move(r->stream));
      for (const auto& w : r->warnings) report.warnings.push_back(w);
      if (r->warnings.size() > 0) report.warnings.push_back(fmt::format("{} {}: {} warnings", sat.to_string(), sig.code(), r->warnings.size()));
    }
    auto* raw = p.get();
    streams[key] = std::move(p);
    return raw;
  }

  Channel* channel(const ChannelState& cs) {
    auto key = std::make_pair(cs.sat, cs.sig);
    auto it = channels.find(key);
    if (it != channels.end()) return it->second.get();
    auto ch = std::make_unique<Channel>();
    ch->sat = cs.sat;
    ch->sig = cs.sig;
    ch->carrier_hz = cs.sig.carrier_hz();
    auto spec = sdr::signal_spec(cs.sat, cs.sig);
    if (!spec) {
      report.warnings.push_back("no code for " + cs.sat.to_string() + " " + cs.sig.to_string());
      channels[key] = nullptr;
      return nullptr;
    }
    ch->spec = std::move(*spec);
    ch->units_per_s = std::llround(ch->spec.slot_rate_hz);
    bool has_data = false;
    for (const auto& c : ch->spec.components) {
      const bool data = c.kind == sdr::Component::kData;
      ch->comps.push_back({&c.table, static_cast<float>(c.amplitude), data});
      if (data) has_data = true, ch->units_per_symbol = std::llround(*c.symbol_period_s * ch->spec.slot_rate_hz);
    }
    if (has_data) ch->symbols = stream(cs.sat, cs.sig);
    if (ch->symbols) {
      ch->u_sym0 = unit_pos(ch->symbols->t_first(), epoch, ch->units_per_s).whole;
      // E1-B and CM symbols last one primary code period: start them at the code period that
      // holds t_first (robust to t_first rounding a unit below a period boundary)
      const int64_t period = ch->spec.primary_period_slots();
      if (ch->units_per_symbol == period) ch->u_sym0 = floor_div(ch->u_sym0, period) * period;
    }
    report.signals.push_back(cs.sat.to_string() + " " + cs.sig.code());
    auto* raw = ch.get();
    channels[key] = std::move(ch);
    return raw;
  }

  inline float level(const Channel& ch, int64_t sym_index) const {
    if (!ch.symbols || sym_index < 0 || sym_index >= static_cast<int64_t>(ch.symbols->size())) return 1.0f;  // no data modulation
    return ch.symbols->symbols()[static_cast<size_t>(sym_index)] ? -1.0f : 1.0f;
  }

  // Fills vals[k] = amplitude x sum over components of (data symbol) x table value, for units
  // (slots) u0 .. u0+count-1: s = A sum_k a_k d_k T_k (common/sdr/replica.hpp).
  void build_vals(const Channel& ch, int64_t u0, int count, float amp) {
    vals.assign(static_cast<size_t>(count) + detail::kMaxLanes, 0.0f);  // padded: detail::RenderArgs
    float* v = vals.data();
    const int64_t rel = u0 - ch.u_sym0;
    const int64_t ups = ch.units_per_symbol;
    int64_t si = floor_div(rel, ups), sc = rel - si * ups;
    float lv = level(ch, si);
    const auto& c0 = ch.comps[0];
    const int8_t* t0 = c0.table->slots.data();
    const auto len0 = static_cast<int64_t>(c0.table->slots.size());
    int64_t i0 = pos_mod(u0, len0);
    const float a0 = amp * c0.amplitude;
    float w0 = c0.data ? a0 * lv : a0;
    const bool two = ch.comps.size() > 1;
    const auto& c1 = ch.comps[two ? 1 : 0];
    const int8_t* t1 = c1.table->slots.data();
    const auto len1 = static_cast<int64_t>(c1.table->slots.size());
    int64_t i1 = pos_mod(u0, len1);
    const float a1 = amp * c1.amplitude;
    float w1 = c1.data ? a1 * lv : a1;
    // In runs without a table wrap or a symbol edge (plain loops the compiler vectorises; the same
    // products and sums per unit as one unit at a time).
    for (int k = 0; k < count;) {
      int64_t run = std::min<int64_t>({count - k, len0 - i0, ups - sc});
      if (two) run = std::min(run, len1 - i1);
      const int r = static_cast<int>(run);
      const int8_t* p0 = t0 + i0;
      if (two) {
        const int8_t* p1 = t1 + i1;
        for (int j = 0; j < r; ++j) v[k + j] = w0 * static_cast<float>(p0[j]) + w1 * static_cast<float>(p1[j]);
      } else {
        for (int j = 0; j < r; ++j) v[k + j] = w0 * static_cast<float>(p0[j]);
      }
      k += r;
      if ((i0 += run) == len0) i0 = 0;
      if (two && (i1 += run) == len1) i1 = 0;
      if ((sc += run) == ups) {
        sc = 0, lv = level(ch, ++si);
        w0 = c0.data ? a0 * lv : a0, w1 = c1.data ? a1 * lv : a1;
      }
    }
  }

  void render_path(const Channel& ch, const GpsTime& t0, const SignalPath& p0, const SignalPath& p1, float amp) {
    const GpsTime t1 = t0 + 1e-3;
    const UnitPos c0 = unit_pos(t0 - p0.delay_s, epoch, ch.units_per_s);
    const UnitPos c1 = unit_pos(t1 - p1.delay_s, epoch, ch.units_per_s);
    const double span = static_cast<double>(c1.whole - c0.whole) + (c1.frac - c0.frac);
    if (!(span > 0) || span > 1e5) return;
    const int count = static_cast<int>(std::ceil(c0.frac + span)) + 2;
    build_vals(ch, c0.whole, count, amp);
    // carrier: baseband phase psi = (f_sig - f_c)(t - start) - phi
    const double df = ch.carrier_hz - opt.center_frequency_hz;
    const double tt = t0 - start;
    const double lo0 = df * tt - std::floor(df * tt);
    const double psi0 = lo0 - (p0.carrier_phase_cyc - std::floor(p0.carrier_phase_cyc));
    const double dpsi = df * 1e-3 - (p1.carrier_phase_cyc - p0.carrier_phase_cyc);
    const double two32 = 4294967296.0;
    uint32_t ph = static_cast<uint32_t>(static_cast<int64_t>(std::floor((psi0 - std::floor(psi0)) * two32)) & 0xFFFFFFFF);
    const auto pstep = static_cast<uint32_t>(static_cast<int64_t>(std::llround(dpsi / n * two32)));
    uint64_t acc = static_cast<uint64_t>(c0.frac * two32);
    const auto step = static_cast<uint64_t>(span / n * two32);
    // per sample: x = vals[acc >> 32]; I += x cos(ph), Q += x sin(ph) (ifgen_kernel.hpp)
    detail::RenderArgs ra;
    ra.vals = vals.data();
    ra.acc = acc, ra.step = step, ra.ph = ph, ra.pstep = pstep;
    ra.cos_t = cos_t.data(), ra.sin_t = sin_t.data();
    ra.I = bi.data() + (taps.size() - 1);
    ra.Q = bq.data() + (taps.size() - 1);
    ra.n = static_cast<size_t>(n);
    detail::render_path(ra);
  }

  static const ChannelState* find(const std::vector<ChannelState>& v, const ChannelState& c) {
    for (const auto& x : v)
      if (x.sat == c.sat && x.sig == c.sig) return &x;
    return nullptr;
  }

  void render_block() {
    // Signals are rendered ahead by the FIR group delay so that output sample k is the antenna
    // signal at start + k / fs.
    const GpsTime t0 = start + static_cast<double>(block) * 1e-3 + group_delay_s;
    std::vector<ChannelState> s0 = have_next ? std::move(next_states) : src.channels_at(t0);
    next_states = src.channels_at(t0 + 1e-3);
    have_next = true;
    const size_t h = taps.size() - 1;
    float* I = bi.data() + h;
    float* Q = bq.data() + h;
    // noise
    if (opt.noise) {
      const float* g = gauss.data();
      constexpr uint64_t kMask = (1u << kGaussBits) - 1;
      for (int i = 0; i + 1 < n; i += 2) {
        rng_state ^= rng_state >> 12;
        rng_state ^= rng_state << 25;
        rng_state ^= rng_state >> 27;
        const uint64_t r = rng_state * 0x2545F4914F6CDD1Dull;
        I[i] = g[r & kMask];
        Q[i] = g[(r >> 16) & kMask];
        I[i + 1] = g[(r >> 32) & kMask];
        Q[i + 1] = g[(r >> 48) & kMask];
      }
      if (n % 2) I[n - 1] = Q[n - 1] = 0.0f;
    } else {
      std::fill(I, I + n, 0.0f);
      std::fill(Q, Q + n, 0.0f);
    }
    int rendered = 0;
    const double noise_n0 = 2.0 / opt.sample_rate_hz;  // sigma = 1 per component
    for (const auto& cs : s0) {
      if (cs.state == PathState::kBlocked || cs.paths.empty()) continue;
      if (std::abs(cs.sig.carrier_hz() - opt.center_frequency_hz) > 0.5 * opt.sample_rate_hz) continue;
      const ChannelState* c1 = find(next_states, cs);
      Channel* ch = channel(cs);
      if (!ch) continue;
      const double a = std::sqrt(noise_n0 * std::pow(10.0, cs.cn0_dbhz / 10.0));
      for (size_t p = 0; p < cs.paths.size(); ++p) {
        // A path without a counterpart at the block end (signal setting, path vanishing) is
        // extrapolated over the block with its Doppler.
        SignalPath p_end = cs.paths[p];
        if (c1 && p < c1->paths.size()) {
          p_end = c1->paths[p];
        } else {
          p_end.delay_s -= cs.paths[p].doppler_hz / ch->carrier_hz * 1e-3;
          p_end.carrier_phase_cyc -= cs.paths[p].doppler_hz * 1e-3;
        }
        render_path(*ch, t0, cs.paths[p], p_end, static_cast<float>(a * cs.paths[p].amplitude));
      }
      ++rendered;
    }
    report.max_signals = std::max(report.max_signals, rendered);
    // filter
    const int nt = static_cast<int>(taps.size());
    const float* hk = taps.data();
    double pow_sum = 0;
    detail::fir(bi.data(), hk, static_cast<size_t>(nt), fi.data(), static_cast<size_t>(n));
    detail::fir(bq.data(), hk, static_cast<size_t>(nt), fq.data(), static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const float si = fi[static_cast<size_t>(i)], sq = fq[static_cast<size_t>(i)];
      pow_sum += static_cast<double>(si) * si + static_cast<double>(sq) * sq;
    }
    std::copy(bi.end() - static_cast<long>(h), bi.end(), bi.begin());
    std::copy(bq.end() - static_cast<long>(h), bq.end(), bq.begin());
    // AGC
    const double rms = std::sqrt(pow_sum / (2.0 * n));
    if (rms > 0) {
      const double g = target_rms / rms;
      gain = (block == 0 || gain == 0) ? g : gain + 0.05 * (g - gain);
    }
    report.final_agc_gain = gain;
    ++block;
    report.samples += n;
  }

  template <class T>
  void quantise(std::vector<T>& out, float lim) {
    const auto m = 2 * static_cast<size_t>(n);
    out.resize(m);
    rounded.resize(m);
    report.clipped_samples += detail::quantise(fi.data(), fq.data(), static_cast<float>(gain), lim, rounded.data(), static_cast<size_t>(n));
    for (size_t j = 0; j < m; ++j) out[j] = static_cast<T>(rounded[j]);  // within lim: exact
  }
};

IfGenerator::IfGenerator(const ChannelSource& src, const nav::NavStore& nav, const IfOptions& opt, const GpsTime& start,
                         double duration_s)
    : impl_(std::make_unique<Impl>(src, nav, opt, start, duration_s)) {}
IfGenerator::~IfGenerator() = default;
int IfGenerator::samples_per_block() const { return impl_->n; }
void IfGenerator::next_block(std::vector<int8_t>& out) {
  impl_->render_block();
  impl_->quantise(out, 127.0f);
}
void IfGenerator::next_block(std::vector<int16_t>& out) {
  impl_->render_block();
  impl_->quantise(out, 32767.0f);
}
GpsTime IfGenerator::next_block_time() const { return impl_->start + static_cast<double>(impl_->block) * 1e-3; }
const IfReport& IfGenerator::report() const { return impl_->report; }
std::vector<const nav::SymbolStream*> IfGenerator::symbol_streams() const {
  std::vector<const nav::SymbolStream*> v;
  for (const auto& [k, s] : impl_->streams)
    if (s) v.push_back(s.get());
  return v;
}

std::string sigmf_meta_json(const IfOptions& opt, const GpsTime& start, const IfReport& report) {
  const auto utc = gnss::utc_from_gps(start);
  const std::string dt = fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:06.3f}Z", utc.year, utc.month, utc.day, utc.hour,
                                     utc.minute, utc.second);
  nlohmann::ordered_json j;
  j["global"]["core:datatype"] = to_string(opt.format);
  j["global"]["core:sample_rate"] = opt.sample_rate_hz;
  j["global"]["core:version"] = "1.0.0";
  j["global"]["core:recorder"] = "ldrn_ifgen";
  j["global"]["core:description"] = opt.description.empty() ? "LDRN simulated GNSS IF" : opt.description;
  j["global"]["ldrn:start_gpst_week"] = start.week();
  j["global"]["ldrn:start_gpst_tow_s"] = start.tow_s();
  j["global"]["ldrn:agc_target_rms"] = opt.agc_target_rms.value_or(opt.format == SampleFormat::kCi8 ? 24.0 : 2000.0);
  j["global"]["ldrn:filter_bandwidth_hz"] = opt.filter_bandwidth_hz;
  j["global"]["ldrn:noise_seed"] = opt.noise_seed;
  j["global"]["ldrn:signals"] = report.signals;
  nlohmann::ordered_json cap;
  cap["core:sample_start"] = 0;
  cap["core:frequency"] = opt.center_frequency_hz;
  cap["core:datetime"] = dt;
  j["captures"] = nlohmann::ordered_json::array({cap});
  j["annotations"] = nlohmann::ordered_json::array();
  return j.dump(2) + "\n";
}

gnss::Result<IfReport> generate_if(const ChannelSource& src, const nav::NavStore& nav, const IfOptions& opt,
                                   const GpsTime& start, double duration_s, const std::string& out_base_path) {
  if (opt.sample_rate_hz < 1e5 || std::fmod(opt.sample_rate_hz, 1000.0) != 0)
    return gnss::Error{"IfOptions.sample_rate_hz", "must be a multiple of 1 kHz and at least 100 kHz"};
  if (!(duration_s > 0)) return gnss::Error{"duration_s", "must be positive"};
  const bool to_stdout = out_base_path == "-";
  std::ofstream data;
  if (!to_stdout) {
    data.open(out_base_path + ".sigmf-data", std::ios::binary);
    if (!data) return gnss::Error{out_base_path + ".sigmf-data", "cannot open for writing"};
  }
  IfGenerator gen(src, nav, opt, start, duration_s);
  const auto blocks = static_cast<int64_t>(std::llround(duration_s * 1000.0));
  std::vector<int8_t> b8;
  std::vector<int16_t> b16;
  for (int64_t k = 0; k < blocks; ++k) {
    const char* p;
    size_t bytes;
    if (opt.format == SampleFormat::kCi8) {
      gen.next_block(b8);
      p = reinterpret_cast<const char*>(b8.data());
      bytes = b8.size();
    } else {
      gen.next_block(b16);  // host little-endian (x86/ARM)
      p = reinterpret_cast<const char*>(b16.data());
      bytes = b16.size() * 2;
    }
    if (to_stdout) {
      if (std::fwrite(p, 1, bytes, stdout) != bytes) return gnss::Error{"stdout", "write failed (pipe closed?)"};
    } else {
      data.write(p, static_cast<std::streamsize>(bytes));
      if (!data) return gnss::Error{out_base_path + ".sigmf-data", "write failed"};
    }
  }
  if (to_stdout) {
    std::fflush(stdout);
    return gen.report();
  }
  std::ofstream meta(out_base_path + ".sigmf-meta");
  meta << sigmf_meta_json(opt, start, gen.report());
  if (!meta) return gnss::Error{out_base_path + ".sigmf-meta", "write failed"};
  if (opt.write_symbols) {
    auto st = write_symbol_log(out_base_path + ".navsym.txt", gen.symbol_streams(), start, start + duration_s);
    if (!st) return st.error();
  }
  return gen.report();
}

}  // namespace ldrn::sim
