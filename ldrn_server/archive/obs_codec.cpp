#include "ldrn_server/archive/obs_codec.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <fmt/format.h>

namespace ldrn::server::obs_codec {

namespace {

enum Field : int { kPr = 0, kPh, kDop, kCn0, kLock, kNumFields };
constexpr std::array<double, kNumFields> kScale{1e3, 1e4, 1e3, 1e3, 1e3};  // 1 / resolution
constexpr std::array<const char*, kNumFields> kFieldName{"pseudorange_m", "carrier_cyc", "doppler_hz", "cn0_dbhz",
                                                         "lock_stat"};
constexpr double kMaxScaled = 4503599627370496.0;  // 2^52: every integer below is exact in a double

std::optional<double>& field(gnss::SignalObs& o, int f) {
  switch (f) {
    case kPr: return o.pseudorange_m;
    case kPh: return o.carrier_cyc;
    case kDop: return o.doppler_hz;
    case kCn0: return o.cn0_dbhz;
    default: return o.lock_stat;
  }
}
const std::optional<double>& field(const gnss::SignalObs& o, int f) { return field(const_cast<gnss::SignalObs&>(o), f); }

uint8_t tracking_code(const gnss::TrackingFlags& t) {
  return static_cast<uint8_t>((t.coherent_code ? 1u : 0u) | (static_cast<unsigned>(t.wipeoff) << 1));
}

uint64_t zigzag(int64_t v) { return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63); }
int64_t unzigzag(uint64_t u) { return static_cast<int64_t>(u >> 1) ^ -static_cast<int64_t>(u & 1); }

// The predictors (identical expressions on both sides; IEEE double arithmetic is deterministic).
int64_t phase_prediction(const gnss::Signal& s, int64_t pr_mm) {
  const double lambda_m = s.wavelength_m(0);
  return lambda_m > 0.0 ? std::llround(static_cast<double>(pr_mm) * 10.0 / lambda_m) : 0;
}
int64_t doppler_prediction(const gnss::Signal& base, const gnss::Signal& s, int64_t base_mhz) {
  const double fb = base.carrier_hz(0), fs = s.carrier_hz(0);
  const double r = (fb > 0.0 && fs > 0.0) ? fs / fb : 1.0;
  return std::llround(static_cast<double>(base_mhz) * r);
}

class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
  void put(uint64_t v, int w) {
    while (w > 0) {
      const int take = std::min(w, 32);
      acc_ |= (v & ((uint64_t{1} << take) - 1)) << n_;
      n_ += take;
      while (n_ >= 8) out_.push_back(static_cast<uint8_t>(acc_)), acc_ >>= 8, n_ -= 8;
      v = take < 64 ? v >> take : 0;
      w -= take;
    }
  }
  void uvar(uint64_t v) {
    const int w = static_cast<int>(std::bit_width(v));
    put(static_cast<uint64_t>(w), 7);
    put(v, w);
  }
  // Frame of reference: min (zigzag uvar), width (7 bits), then value - min in width bits each.
  void for_pack(const std::vector<int64_t>& v) {
    if (v.empty()) return;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    const int w = static_cast<int>(std::bit_width(static_cast<uint64_t>(*hi) - static_cast<uint64_t>(*lo)));
    uvar(zigzag(*lo));
    put(static_cast<uint64_t>(w), 7);
    for (int64_t x : v) put(static_cast<uint64_t>(x) - static_cast<uint64_t>(*lo), w);
  }
  void finish() {
    if (n_ > 0) out_.push_back(static_cast<uint8_t>(acc_));
    acc_ = 0, n_ = 0;
  }

 private:
  std::vector<uint8_t>& out_;
  uint64_t acc_ = 0;
  int n_ = 0;
};

class BitReader {
 public:
  BitReader(const uint8_t* p, size_t n) : p_(p), end_(p + n) {}
  bool ok() const { return ok_; }
  uint64_t get(int w) {
    uint64_t v = 0;
    int shift = 0;
    while (w > 0 && ok_) {
      const int take = std::min(w, 32);
      while (n_ < take) {
        if (p_ == end_) {
          ok_ = false;
          return 0;
        }
        acc_ |= static_cast<uint64_t>(*p_++) << n_;
        n_ += 8;
      }
      v |= (acc_ & ((uint64_t{1} << take) - 1)) << shift;
      acc_ >>= take, n_ -= take, shift += take, w -= take;
    }
    return v;
  }
  uint64_t uvar() {
    const int w = static_cast<int>(get(7));
    if (w > 64) ok_ = false;
    return ok_ ? get(w) : 0;
  }
  std::vector<int64_t> for_unpack(size_t n) {
    std::vector<int64_t> v;
    if (n == 0) return v;
    const uint64_t lo = static_cast<uint64_t>(unzigzag(uvar()));
    const int w = static_cast<int>(get(7));
    if (w > 64) ok_ = false;
    // Each value takes w bits (at least one bit per value when w > 0): refuse counts the blob
    // cannot hold before allocating.
    if (!ok_ || (w > 0 && n > static_cast<size_t>(end_ - p_) * 8 / static_cast<size_t>(w) + 64)) {
      ok_ = false;
      return v;
    }
    v.reserve(n);
    for (size_t i = 0; i < n && ok_; ++i) v.push_back(static_cast<int64_t>(lo + get(w)));
    return v;
  }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
  uint64_t acc_ = 0;
  int n_ = 0;
  bool ok_ = true;
};

struct Code {
  char band, attr;
  auto operator<=>(const Code&) const = default;
};

// Sorted, empty satellites dropped; error on a repeated satellite or signal.
gnss::Result<std::vector<gnss::SatObs>> sorted(const std::vector<gnss::SatObs>& in, const std::string& where) {
  std::vector<gnss::SatObs> s;
  s.reserve(in.size());
  for (const auto& so : in)
    if (!so.signals.empty()) s.push_back(so);
  std::sort(s.begin(), s.end(), [](const auto& a, const auto& b) { return a.sat < b.sat; });
  for (size_t i = 0; i < s.size(); ++i) {
    if (i > 0 && s[i].sat == s[i - 1].sat) return gnss::Error{where, "satellite " + s[i].sat.to_string() + " twice"};
    auto& v = s[i].signals;
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
      return Code{a.sig.band, a.sig.attr} < Code{b.sig.band, b.sig.attr};
    });
    for (size_t k = 1; k < v.size(); ++k)
      if (v[k].sig.band == v[k - 1].sig.band && v[k].sig.attr == v[k - 1].sig.attr)
        return gnss::Error{where, fmt::format("{} signal {} twice", s[i].sat.to_string(), v[k].sig.code())};
  }
  return s;
}

}  // namespace

gnss::Result<std::vector<uint8_t>> encode(const std::vector<gnss::SatObs>& in, const std::string& where) {
  auto srt = sorted(in, where);
  if (!srt) return srt.error();
  const auto& sats = *srt;
  // Quantise every value (errors name the satellite, signal and field).
  struct Q {
    gnss::Signal sig;
    std::array<bool, kNumFields> has{};
    std::array<int64_t, kNumFields> v{};
    uint8_t lli = 0;
    std::optional<uint8_t> tracking;  // coherent | wipeoff << 1
  };
  std::vector<std::vector<Q>> q(sats.size());
  std::vector<Code> codes;
  for (size_t i = 0; i < sats.size(); ++i) {
    if (sats[i].sat.prn < 0 || sats[i].sat.prn > 255)
      return gnss::Error{where, fmt::format("satellite PRN {} outside 0..255", sats[i].sat.prn)};
    for (const auto& o : sats[i].signals) {
      Q x;
      x.sig = o.sig;
      x.lli = o.lli;
      if (o.tracking) x.tracking = tracking_code(*o.tracking);
      for (int f = 0; f < kNumFields; ++f) {
        const auto& v = field(o, f);
        if (!v) continue;
        const double s = *v * kScale[static_cast<size_t>(f)];
        if (!std::isfinite(s) || std::abs(s) >= kMaxScaled)
          return gnss::Error{where + "." + sats[i].sat.to_string() + "." + o.sig.code() + "." + kFieldName[static_cast<size_t>(f)],
                             fmt::format("{} is not finite or out of range for the archive", *v)};
        x.has[static_cast<size_t>(f)] = true;
        x.v[static_cast<size_t>(f)] = std::llround(s);
      }
      codes.push_back({o.sig.band, o.sig.attr});
      q[i].push_back(x);
    }
  }
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  if (codes.size() > 64) return gnss::Error{where, fmt::format("{} signal codes in one epoch (at most 64)", codes.size())};

  bool any_tracking = false;
  for (const auto& sq : q)
    for (const auto& x : sq) any_tracking |= x.tracking.has_value();
  // Version 1 while no signal has tracking flags (the records of RINEX-replay stations stay
  // readable by builds that know only version 1).
  std::vector<uint8_t> out{any_tracking ? kCodecVersion : kCodecVersionNoTracking};
  BitWriter w(out);
  w.uvar(codes.size());
  for (const auto& c : codes) w.put(static_cast<uint8_t>(c.band), 8), w.put(static_cast<uint8_t>(c.attr), 8);
  w.uvar(sats.size());
  std::vector<int64_t> keys;
  int64_t prev = 0;
  for (const auto& s : sats) {
    const int64_t k = static_cast<int64_t>(s.sat.sys) * 256 + s.sat.prn;
    keys.push_back(k - prev);
    prev = k;
  }
  w.for_pack(keys);
  const int kbits = static_cast<int>(codes.size());
  for (const auto& sq : q) {
    uint64_t mask = 0;
    for (const auto& x : sq) {
      const auto it = std::lower_bound(codes.begin(), codes.end(), Code{x.sig.band, x.sig.attr});
      mask |= uint64_t{1} << (it - codes.begin());
    }
    w.put(mask, kbits);
  }
  // Presence.
  for (size_t f = 0; f < kNumFields; ++f) {
    size_t n = 0, total = 0;
    for (const auto& sq : q)
      for (const auto& x : sq) n += x.has[f], ++total;
    const uint64_t mode = n == 0 ? 0 : (n == total ? 1 : 2);
    w.put(mode, 2);
    if (mode == 2)
      for (const auto& sq : q)
        for (const auto& x : sq) w.put(x.has[f] ? 1 : 0, 1);
  }
  if (any_tracking) {
    size_t n = 0, total = 0;
    for (const auto& sq : q)
      for (const auto& x : sq) n += x.tracking.has_value(), ++total;
    w.put(n == total ? 1 : 2, 2);
    if (n != total)
      for (const auto& sq : q)
        for (const auto& x : sq) w.put(x.tracking ? 1 : 0, 1);
  }
  // Values.
  std::vector<int64_t> lli, pr_base, pr_diff, ph_pred, ph_raw, dop_base, dop_diff, cn0, lock, tracking;
  for (size_t i = 0; i < sats.size(); ++i) {
    const Q* pr0 = nullptr;
    const Q* dop0 = nullptr;
    for (const auto& x : q[i]) {
      lli.push_back(x.lli);
      if (x.has[kPr]) {
        if (!pr0) pr0 = &x, pr_base.push_back(x.v[kPr]);
        else pr_diff.push_back(x.v[kPr] - pr0->v[kPr]);
      }
      if (x.has[kPh]) {
        if (x.has[kPr]) ph_pred.push_back(x.v[kPh] - phase_prediction(x.sig, x.v[kPr]));
        else ph_raw.push_back(x.v[kPh]);
      }
      if (x.has[kDop]) {
        if (!dop0) dop0 = &x, dop_base.push_back(x.v[kDop]);
        else dop_diff.push_back(x.v[kDop] - doppler_prediction(dop0->sig, x.sig, dop0->v[kDop]));
      }
      if (x.has[kCn0]) cn0.push_back(x.v[kCn0]);
      if (x.has[kLock]) lock.push_back(x.v[kLock]);
      if (x.tracking) tracking.push_back(*x.tracking);
    }
  }
  for (const auto* v : {&lli, &pr_base, &pr_diff, &ph_pred, &ph_raw, &dop_base, &dop_diff, &cn0, &lock, &tracking}) w.for_pack(*v);
  w.finish();
  return out;
}

gnss::Result<std::vector<gnss::SatObs>> decode(const uint8_t* data, size_t size, const std::string& where) {
  if (size < 1) return gnss::Error{where, "empty observation record"};
  if (data[0] != kCodecVersion && data[0] != kCodecVersionNoTracking)
    return gnss::Error{where, fmt::format("observation record codec version {} (this build reads {} and {})", data[0],
                                          kCodecVersionNoTracking, kCodecVersion)};
  const bool with_tracking = data[0] == kCodecVersion;
  BitReader r(data + 1, size - 1);
  auto bad = [&](const char* what) { return gnss::Error{where, std::string("malformed observation record: ") + what}; };
  const uint64_t ncodes = r.uvar();
  if (!r.ok() || ncodes > 64) return bad("code table");
  std::vector<Code> codes;
  for (uint64_t i = 0; i < ncodes; ++i) {
    const char b = static_cast<char>(r.get(8)), a = static_cast<char>(r.get(8));
    codes.push_back({b, a});
  }
  const uint64_t nsats = r.uvar();
  if (!r.ok() || nsats > 4096) return bad("satellite count");
  const auto keys = r.for_unpack(nsats);
  if (!r.ok()) return bad("satellites");
  std::vector<gnss::SatObs> sats(nsats);
  int64_t key = 0;
  size_t nsig = 0;
  for (size_t i = 0; i < nsats; ++i) {
    key += keys[i];
    const int64_t sys = key / 256;
    if (key < 0 || sys >= gnss::kNumSystems) return bad("satellite system");
    sats[i].sat = gnss::SatId{static_cast<gnss::System>(sys), static_cast<int>(key % 256)};
    const uint64_t mask = r.get(static_cast<int>(ncodes));
    for (size_t c = 0; c < ncodes; ++c)
      if (mask >> c & 1) {
        gnss::SignalObs o;
        o.sig = gnss::Signal{sats[i].sat.sys, codes[c].band, codes[c].attr};
        sats[i].signals.push_back(o);
        ++nsig;
      }
  }
  if (!r.ok()) return bad("signal masks");
  std::array<std::vector<bool>, kNumFields> has;
  for (size_t f = 0; f < kNumFields; ++f) {
    const uint64_t mode = r.get(2);
    if (mode == 3) return bad("presence mode");
    has[f].assign(nsig, mode == 1);
    if (mode == 2)
      for (size_t k = 0; k < nsig; ++k) has[f][k] = r.get(1) != 0;
  }
  std::vector<bool> has_tracking(nsig, false);
  if (with_tracking) {
    const uint64_t mode = r.get(2);
    if (mode == 3) return bad("tracking presence mode");
    has_tracking.assign(nsig, mode == 1);
    if (mode == 2)
      for (size_t k = 0; k < nsig; ++k) has_tracking[k] = r.get(1) != 0;
  }
  if (!r.ok()) return bad("presence");
  const size_t n_tracking = static_cast<size_t>(std::count(has_tracking.begin(), has_tracking.end(), true));
  // Counts of each value stream, in the encoder's order.
  size_t n_prb = 0, n_prd = 0, n_php = 0, n_phr = 0, n_db = 0, n_dd = 0, n_cn0 = 0, n_lock = 0;
  {
    size_t k = 0;
    for (const auto& s : sats) {
      bool pr0 = false, d0 = false;
      for (size_t j = 0; j < s.signals.size(); ++j, ++k) {
        if (has[kPr][k]) (pr0 ? n_prd : n_prb)++, pr0 = true;
        if (has[kPh][k]) (has[kPr][k] ? n_php : n_phr)++;
        if (has[kDop][k]) (d0 ? n_dd : n_db)++, d0 = true;
        n_cn0 += has[kCn0][k], n_lock += has[kLock][k];
      }
    }
  }
  const auto lli = r.for_unpack(nsig);
  const auto pr_base = r.for_unpack(n_prb), pr_diff = r.for_unpack(n_prd);
  const auto ph_pred = r.for_unpack(n_php), ph_raw = r.for_unpack(n_phr);
  const auto dop_base = r.for_unpack(n_db), dop_diff = r.for_unpack(n_dd);
  const auto cn0 = r.for_unpack(n_cn0), lock = r.for_unpack(n_lock);
  const auto tracking = r.for_unpack(n_tracking);
  if (!r.ok()) return bad("values");
  size_t k = 0, i_prb = 0, i_prd = 0, i_php = 0, i_phr = 0, i_db = 0, i_dd = 0, i_cn0 = 0, i_lock = 0, i_tr = 0;
  for (auto& s : sats) {
    std::optional<int64_t> pr0, d0;
    const gnss::Signal* d0_sig = nullptr;
    for (auto& o : s.signals) {
      if (lli[k] < 0 || lli[k] > 255) return bad("lli");
      o.lli = static_cast<uint8_t>(lli[k]);
      std::optional<int64_t> pr;
      if (has[kPr][k]) {
        pr = pr0 ? *pr0 + pr_diff[i_prd++] : pr_base[i_prb++];
        if (!pr0) pr0 = pr;
        o.pseudorange_m = static_cast<double>(*pr) / kScale[kPr];
      }
      if (has[kPh][k]) {
        const int64_t ph = pr ? ph_pred[i_php++] + phase_prediction(o.sig, *pr) : ph_raw[i_phr++];
        o.carrier_cyc = static_cast<double>(ph) / kScale[kPh];
      }
      if (has[kDop][k]) {
        int64_t d;
        if (!d0) d = dop_base[i_db++], d0 = d, d0_sig = &o.sig;
        else d = dop_diff[i_dd++] + doppler_prediction(*d0_sig, o.sig, *d0);
        o.doppler_hz = static_cast<double>(d) / kScale[kDop];
      }
      if (has[kCn0][k]) o.cn0_dbhz = static_cast<double>(cn0[i_cn0++]) / kScale[kCn0];
      if (has[kLock][k]) o.lock_stat = static_cast<double>(lock[i_lock++]) / kScale[kLock];
      if (has_tracking[k]) {
        const int64_t t = tracking[i_tr++];
        if (t < 0 || t > 7) return bad("tracking");
        o.tracking = gnss::TrackingFlags{(t & 1) != 0, static_cast<gnss::Wipeoff>(t >> 1)};
      }
      ++k;
    }
  }
  return sats;
}

std::vector<gnss::SatObs> canonical(const std::vector<gnss::SatObs>& in) {
  auto s = sorted(in, "canonical");
  if (!s) return {};
  for (auto& so : *s)
    for (auto& o : so.signals)
      for (int f = 0; f < kNumFields; ++f) {
        auto& v = field(o, f);
        if (v) v = static_cast<double>(std::llround(*v * kScale[static_cast<size_t>(f)])) / kScale[static_cast<size_t>(f)];
      }
  return std::move(*s);
}

}  // namespace ldrn::server::obs_codec
