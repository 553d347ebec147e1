// Highway kernel of sdr::correlate (see correlator.hpp for the maths and the fixed-point
// formats). Compiled once per target by foreach_target.h; correlate_kernel dispatches at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "common/sdr/correlator_hwy.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <vector>

#include "common/sdr/correlator_kernel.hpp"

HWY_BEFORE_NAMESPACE();
namespace ldrn::sdr::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

namespace {
// Window of a chunk: 1 + span + (chunk - 1) dc + 3 slots < kWindowMax - 16 (chunk 256 where that
// holds; chunk 128 always holds: 1 + 32 + 127 x 1.5 + 3 = 226.5).
constexpr int kWindowMax = 256;

template <class D>
hn::RebindToUnsigned<D> du_of(D) {
  return {};
}
// round half away from zero without a libm call
inline int64_t round_i64(double v) { return static_cast<int64_t>(v + (v >= 0 ? 0.5 : -0.5)); }

// Widens table slots [start, start + w) (mod len) into window[0, w).
template <class D>
HWY_INLINE void widen_window(D di, const std::vector<int8_t>& slots, int64_t start, int w, int32_t* HWY_RESTRICT window) {
  const hn::Rebind<int8_t, D> d8;
  const size_t lanes = hn::Lanes(di);
  const auto len = static_cast<int64_t>(slots.size());
  const auto w_pad = static_cast<int64_t>((static_cast<size_t>(w) + lanes - 1) / lanes * lanes);
  if (start + w_pad <= len) {
    for (int64_t q = 0; q < w_pad; q += static_cast<int64_t>(lanes))
      hn::Store(hn::PromoteTo(di, hn::LoadU(d8, slots.data() + start + q)), di, window + q);
    return;
  }
  int64_t j = start;
  for (int q = 0; q < w; ++q) {
    window[q] = slots[static_cast<size_t>(j)];
    if (++j == len) j = 0;
  }
}

// Sums over the samples of one chunk of y * code for K taps of T tables at once: the taps share
// the wiped-off samples and, per table, the window; the tables share the taps' code positions
// (one code phase for every table). pos0[k] = Q8.24 window position of tap k at sample 0;
// out[t * K + k]. Permute path: every index of a vector lies within `lanes` of its first lane's
// index (pos_first: the earliest position over the taps), so one unaligned load of each window
// and an in-register table lookup replace the gathers. The integer sums are those of one tap and
// one table at a time (the same lanes, the same order): fusing changes no result bit.
struct Sum {
  double re, im;
};
// How a vector's code values are fetched: a gather per tap and table; one window load per table
// shared by the taps (a vector's indices over every tap lie within `lanes` of the first); or one
// window load per tap and table (each tap's indices lie within `lanes` of its own first: the
// code step near one slot per sample, e.g. E1 at 2.1 Msps, where the shared load does not fit).
enum class Lookup { kGather, kSharedWindow, kTapWindow };
template <Lookup kLookup, size_t T, size_t K, class D>
HWY_INLINE void tap_sums(D di, const int32_t* HWY_RESTRICT yre, const int32_t* HWY_RESTRICT yim,
                         const int32_t* const* windows, size_t m_pad, const uint32_t* pos0, uint32_t pos_first0,
                         uint32_t dpos, Sum* HWY_RESTRICT out) {
  using V = hn::Vec<D>;
  const auto du = du_of(di);
  using VU = hn::Vec<decltype(du)>;
  const size_t lanes = hn::Lanes(di);
  const uint32_t vstep = static_cast<uint32_t>(lanes) * dpos;
  const auto v_lane_pos = hn::Mul(hn::Iota(du, 0), hn::Set(du, dpos));
  VU v_pos[K];
  HWY_UNROLL(8) for (size_t k = 0; k < K; ++k) v_pos[k] = hn::Add(hn::Set(du, pos0[k]), v_lane_pos);
  const auto v_vstep = hn::Set(du, vstep);
  V acc_re[T * K], acc_im[T * K];
  HWY_UNROLL(8) for (size_t j = 0; j < T * K; ++j) acc_re[j] = hn::Zero(di), acc_im[j] = hn::Zero(di);
  uint32_t pos_first = pos_first0;
  uint32_t pos_tap[K];
  HWY_UNROLL(8) for (size_t k = 0; k < K; ++k) pos_tap[k] = pos0[k];
  for (size_t i = 0; i < m_pad; i += lanes) {
    const auto y_re = hn::Load(di, yre + i);
    const auto y_im = hn::Load(di, yim + i);
    V reg[T];
    int32_t first = 0;
    if constexpr (kLookup == Lookup::kSharedWindow) {
      first = static_cast<int32_t>(pos_first >> kCodeFracBits);
      HWY_UNROLL(8) for (size_t t = 0; t < T; ++t) reg[t] = hn::LoadU(di, windows[t] + first);
      pos_first += vstep;
    }
    HWY_UNROLL(8) for (size_t k = 0; k < K; ++k) {
      const auto idx = hn::BitCast(di, hn::ShiftRight<kCodeFracBits>(v_pos[k]));
      v_pos[k] = hn::Add(v_pos[k], v_vstep);
      if constexpr (kLookup == Lookup::kTapWindow) {
        first = static_cast<int32_t>(pos_tap[k] >> kCodeFracBits);
        pos_tap[k] += vstep;
        HWY_UNROLL(8) for (size_t t = 0; t < T; ++t) reg[t] = hn::LoadU(di, windows[t] + first);
      }
      if constexpr (kLookup != Lookup::kGather) {
        const auto ind = hn::IndicesFromVec(di, hn::Sub(idx, hn::Set(di, first)));
        HWY_UNROLL(8) for (size_t t = 0; t < T; ++t) {
          const auto code = hn::TableLookupLanes(reg[t], ind);
          acc_re[t * K + k] = hn::Add(acc_re[t * K + k], hn::Mul(y_re, code));
          acc_im[t * K + k] = hn::Add(acc_im[t * K + k], hn::Mul(y_im, code));
        }
      } else {
        HWY_UNROLL(8) for (size_t t = 0; t < T; ++t) {
          const auto code = hn::GatherIndex(di, windows[t], idx);
          acc_re[t * K + k] = hn::Add(acc_re[t * K + k], hn::Mul(y_re, code));
          acc_im[t * K + k] = hn::Add(acc_im[t * K + k], hn::Mul(y_im, code));
        }
      }
    }
  }
  HWY_UNROLL(8) for (size_t j = 0; j < T * K; ++j) {
    out[j] = {static_cast<double>(hn::GetLane(hn::SumOfLanes(di, acc_re[j]))),
              static_cast<double>(hn::GetLane(hn::SumOfLanes(di, acc_im[j])))};
  }
}

// The chunk's sums of every table and tap, out[t * n_taps + k]: the channel's shapes (one or two
// tables, three taps) fused; other shapes tap by tap (two tables fused) or one by one.
template <Lookup kPermute, class D>
HWY_INLINE void chunk_sums(D di, const int32_t* HWY_RESTRICT yre, const int32_t* HWY_RESTRICT yim,
                           const int32_t* const* windows, size_t n_tables, size_t n_taps, size_t m_pad,
                           const uint32_t* pos0, uint32_t pos_first, uint32_t dpos, Sum* HWY_RESTRICT out) {
  if (n_taps == 3 && n_tables == 1) return tap_sums<kPermute, 1, 3>(di, yre, yim, windows, m_pad, pos0, pos_first, dpos, out);
  if (n_taps == 3 && n_tables == 2) return tap_sums<kPermute, 2, 3>(di, yre, yim, windows, m_pad, pos0, pos_first, dpos, out);
  size_t t = 0;
  for (; t + 2 <= n_tables; t += 2)
    for (size_t k = 0; k < n_taps; ++k) {
      Sum s[2];
      tap_sums<kPermute, 2, 1>(di, yre, yim, windows + t, m_pad, pos0 + k, pos_first, dpos, s);
      out[t * n_taps + k] = s[0];
      out[(t + 1) * n_taps + k] = s[1];
    }
  for (; t < n_tables; ++t)
    for (size_t k = 0; k < n_taps; ++k)
      tap_sums<kPermute, 1, 1>(di, yre, yim, windows + t, m_pad, pos0 + k, pos_first, dpos, out + t * n_taps + k);
}
}  // namespace

// (rc + j rs)[l] = round(kCarrierAmplitude exp(j 2 pi dphi l)), l < n (a multiple of the lanes of
// a double vector): lane phasors by a double recurrence, then vectors advanced by exp(j 2 pi dphi L).
HWY_INLINE void carrier_phasors(double dphi, size_t n, int32_t* HWY_RESTRICT rc, int32_t* HWY_RESTRICT rs) {
  const hn::CappedTag<double, 8> dd;
  const hn::Rebind<int32_t, decltype(dd)> d32;
  const size_t lanes = hn::Lanes(dd);
  HWY_ALIGN double lr[8], li[8];
  for (size_t l = 0; l < lanes; ++l) {
    lr[l] = std::cos(2 * M_PI * dphi * static_cast<double>(l));
    li[l] = std::sin(2 * M_PI * dphi * static_cast<double>(l));
  }
  auto pr = hn::Load(dd, lr), pi = hn::Load(dd, li);
  const auto wr = hn::Set(dd, std::cos(2 * M_PI * dphi * static_cast<double>(lanes)));
  const auto wi = hn::Set(dd, std::sin(2 * M_PI * dphi * static_cast<double>(lanes)));
  const auto amp = hn::Set(dd, static_cast<double>(kCarrierAmplitude));
  for (size_t l = 0; l < n; l += lanes) {
    hn::Store(hn::DemoteTo(d32, hn::Round(hn::Mul(pr, amp))), d32, rc + l);
    hn::Store(hn::DemoteTo(d32, hn::Round(hn::Mul(pi, amp))), d32, rs + l);
    const auto r = hn::NegMulAdd(pi, wi, hn::Mul(pr, wr));
    pi = hn::MulAdd(pr, wi, hn::Mul(pi, wr));
    pr = r;
  }
}

int32_t CorrelateKernel(const detail::KernelArgs& a) {
  const hn::CappedTag<int32_t, 16> di;  // <= 16 lanes: kChunkSamples is a multiple of the lane count
  const size_t lanes = hn::Lanes(di);

  HWY_ALIGN int32_t rc[kChunkSamples];
  HWY_ALIGN int32_t rs[kChunkSamples];
  HWY_ALIGN int32_t yre[kChunkSamples];
  HWY_ALIGN int32_t yim[kChunkSamples];
  // the windows of the tables, widened per chunk
  HWY_ALIGN int32_t window_store[detail::kMaxTables][kWindowMax + 16];
  int32_t* windows[detail::kMaxTables];
  for (size_t t = 0; t < a.n_tables; ++t) {
    windows[t] = window_store[t];
    std::fill(window_store[t], window_store[t] + kWindowMax + 16, 0);
  }
  HWY_ALIGN int16_t xpad[2 * kChunkSamples];

  const size_t n_taps = a.n_taps;
  double off_min = a.offsets_slots[0], off_max = a.offsets_slots[0];
  for (size_t k = 1; k < n_taps; ++k) off_min = std::min(off_min, a.offsets_slots[k]), off_max = std::max(off_max, a.offsets_slots[k]);

  // chunk length: 256 samples where the window of a chunk stays below kWindowMax - 16 slots, else 128
  const double c0 = a.nco.code_phase_slots, dc = a.nco.code_step_slots;
  const size_t chunk_len = 1 + (off_max - off_min) + 255 * dc + 3 < kWindowMax - 16 ? kChunkSamples : kChunkSamples / 2;

  // chunk-relative carrier: (rc + j rs)[l] = round(A exp(j 2 pi dphi l)), the same in every chunk
  const double dphi = a.nco.carrier_step_cyc;
  carrier_phasors(dphi, chunk_len, rc, rs);
#if HWY_TARGET != HWY_SCALAR
  // the same carrier as int16 pairs for the madd wipe-off: (rc, rs) and (-rs, rc) per sample
  const hn::Repartition<int16_t, decltype(di)> d16;
  HWY_ALIGN int16_t cs[2 * kChunkSamples];
  HWY_ALIGN int16_t sc[2 * kChunkSamples];
  for (size_t l = 0; l < chunk_len; ++l) {
    cs[2 * l] = static_cast<int16_t>(rc[l]), cs[2 * l + 1] = static_cast<int16_t>(rs[l]);
    sc[2 * l] = static_cast<int16_t>(-rs[l]), sc[2 * l + 1] = static_cast<int16_t>(rc[l]);
  }
  auto v16_max = hn::Set(d16, int16_t{0}), v16_min = hn::Set(d16, int16_t{0});
#endif
  // chunk start phasor exp(-j 2 pi (phi0 + n0 dphi)) by recurrence, re-anchored every 32 chunks
  const double w_re = std::cos(2 * M_PI * dphi * static_cast<double>(chunk_len));
  const double w_im = -std::sin(2 * M_PI * dphi * static_cast<double>(chunk_len));
  double z_re = 1, z_im = 0;
  double* acc = a.acc;  // [2 (t * n_taps + k) + {0, 1}]

  // code positions: tap k at sample n is i_min + p_k(n) / 2^40 slots, p_k(n) = p_k(0) + n step40
  const double i_min = std::floor(c0 + off_min);
  const auto step40 = round_i64(dc * 0x1p40);
  int64_t p0[detail::kMaxTaps] = {};
  for (size_t k = 0; k < n_taps; ++k) p0[k] = round_i64(((c0 + a.offsets_slots[k]) - i_min) * 0x1p40);
  int64_t p0_min = p0[0];
  for (size_t k = 1; k < n_taps; ++k) p0_min = std::min(p0_min, p0[k]);
  const auto dpos = static_cast<uint32_t>((step40 + (1 << 15)) >> 16);
  const bool permute = static_cast<double>(lanes - 1) * dc + (off_max - off_min) + 1.01 < static_cast<double>(lanes);
  const bool permute_per_tap = static_cast<double>(lanes - 1) * dc + 1.01 < static_cast<double>(lanes);
  int64_t start[detail::kMaxTables];  // window start per table (slot index mod its length), advanced chunk by chunk
  int64_t base_prev = 0;
  for (size_t t = 0; t < a.n_tables; ++t)
    start[t] = detail::pos_mod(static_cast<int64_t>(i_min), static_cast<int64_t>(a.tables[t]->slots.size()));

  auto v_max = hn::Zero(di);
  size_t chunk = 0;
  for (size_t n0 = 0; n0 < a.n; n0 += chunk_len, ++chunk) {
    const size_t m = std::min<size_t>(chunk_len, a.n - n0);
    const size_t m_pad = (m + lanes - 1) / lanes * lanes;
    const int16_t* xp = a.x_iq + 2 * n0;
    if (m < m_pad) {
      std::memset(xpad, 0, sizeof xpad);
      std::memcpy(xpad, xp, 2 * m * sizeof(int16_t));
      xp = xpad;
    }
    if (chunk % 32 == 0) {
      const double ph = 2 * M_PI * (a.nco.carrier_phase_cyc + static_cast<double>(n0) * dphi);
      z_re = std::cos(ph), z_im = -std::sin(ph);
    } else {
      const double r = z_re * w_re - z_im * w_im;
      z_im = z_re * w_im + z_im * w_re;
      z_re = r;
    }
    // carrier wipe-off, chunk-relative: y = x (rc - j rs)
#if HWY_TARGET == HWY_SCALAR
    for (size_t i = 0; i < m_pad; i += lanes) {
      // one I/Q pair per int32 lane (Highway loads through memcpy / may_alias intrinsics)
      const auto v = hn::LoadU(di, reinterpret_cast<const int32_t*>(xp + 2 * i));
      const auto xi = hn::ShiftRight<16>(hn::ShiftLeft<16>(v));
      const auto xq = hn::ShiftRight<16>(v);
      v_max = hn::Max(v_max, hn::Max(hn::Abs(xi), hn::Abs(xq)));
      const auto c = hn::Load(di, rc + i);
      const auto s = hn::Load(di, rs + i);
      hn::Store(hn::Add(hn::Mul(xi, c), hn::Mul(xq, s)), di, yre + i);
      hn::Store(hn::Sub(hn::Mul(xq, c), hn::Mul(xi, s)), di, yim + i);
    }
#else
    // The same integers by pairwise int16 products (x86 madd): y_re = (xi, xq) . (rc, rs),
    // y_im = (xi, xq) . (-rs, rc); the input bound from the int16 lanes' max and min.
    for (size_t i = 0; i < m_pad; i += lanes) {
      const auto v = hn::LoadU(d16, xp + 2 * i);
      v16_max = hn::Max(v16_max, v);
      v16_min = hn::Min(v16_min, v);
      auto unused = hn::Zero(di);
      const auto re = hn::ReorderWidenMulAccumulate(di, v, hn::Load(d16, cs + 2 * i), hn::Zero(di), unused);
      hn::Store(hn::RearrangeToOddPlusEven(re, unused), di, yre + i);
      unused = hn::Zero(di);
      const auto im = hn::ReorderWidenMulAccumulate(di, v, hn::Load(d16, sc + 2 * i), hn::Zero(di), unused);
      hn::Store(hn::RearrangeToOddPlusEven(im, unused), di, yim + i);
    }
#endif
    // code: window = the slots this chunk touches (from the earliest position of the latest tap)
    const auto nn = static_cast<int64_t>(n0);
    const int64_t pmin = p0_min + nn * step40;
    const int64_t base = pmin >> 40;  // slots after i_min
    const int64_t base40 = base << 40;
    const double span_slots = static_cast<double>(p0_min - base40 + nn * step40) * 0x1p-40 + (off_max - off_min) +
                              static_cast<double>(m_pad - 1) * dc;
    const int w = std::min(kWindowMax - 16, static_cast<int>(span_slots) + 3);
    const auto pos_first = static_cast<uint32_t>((pmin - base40 + (1 << 15)) >> 16);
    uint32_t pos0[detail::kMaxTaps];
    for (size_t k = 0; k < n_taps; ++k) pos0[k] = static_cast<uint32_t>((p0[k] + nn * step40 - base40 + (1 << 15)) >> 16);
    for (size_t t = 0; t < a.n_tables; ++t) {
      const auto& slots = a.tables[t]->slots;
      const auto len = static_cast<int64_t>(slots.size());
      start[t] += base - base_prev;
      while (start[t] >= len) start[t] -= len;
      widen_window(di, slots, start[t], w, windows[t]);
    }
    Sum sums[detail::kMaxTables * detail::kMaxTaps];
    if (permute)
      chunk_sums<Lookup::kSharedWindow>(di, yre, yim, windows, a.n_tables, n_taps, m_pad, pos0, pos_first, dpos, sums);
    else if (permute_per_tap)
      chunk_sums<Lookup::kTapWindow>(di, yre, yim, windows, a.n_tables, n_taps, m_pad, pos0, pos_first, dpos, sums);
    else
      chunk_sums<Lookup::kGather>(di, yre, yim, windows, a.n_tables, n_taps, m_pad, pos0, pos_first, dpos, sums);
    for (size_t j = 0; j < a.n_tables * n_taps; ++j) {
      double* o = acc + 2 * j;
      o[0] += z_re * sums[j].re - z_im * sums[j].im;
      o[1] += z_re * sums[j].im + z_im * sums[j].re;
    }
    base_prev = base;
  }
#if HWY_TARGET == HWY_SCALAR
  return hn::GetLane(hn::MaxOfLanes(di, v_max));
#else
  (void)v_max;
  const int32_t hi = hn::GetLane(hn::MaxOfLanes(d16, v16_max)), lo = hn::GetLane(hn::MinOfLanes(d16, v16_min));
  return std::max(hi, -lo);
#endif
}

}  // namespace ldrn::sdr::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace ldrn::sdr::detail {
HWY_EXPORT(CorrelateKernel);
int32_t correlate_kernel(const KernelArgs& a) { return HWY_DYNAMIC_DISPATCH(CorrelateKernel)(a); }
}  // namespace ldrn::sdr::detail
#endif
