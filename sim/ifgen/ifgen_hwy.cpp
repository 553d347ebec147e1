// Highway kernels of the IF generator (ifgen_kernel.hpp): the per-sample path rendering and the
// band-limiting FIR. Compiled once per target by foreach_target.h, dispatched at run time.
// Bit-identical to the scalar loops they replace: per sample the same float operations in the
// same order (a product rounded, then added: this file is compiled with -ffp-contract=off so no
// target fuses them), only several samples at a time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sim/ifgen/ifgen_hwy.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sim/ifgen/ifgen_kernel.hpp"

HWY_BEFORE_NAMESPACE();
namespace ldrn::sim::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void RenderPath(const detail::RenderArgs& a) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const hn::RebindToUnsigned<decltype(df)> du;
  const size_t lanes = hn::Lanes(df);
  // lane offsets j * step (Q32.32, split into whole and fraction) and j * pstep (mod 2^32)
  HWY_ALIGN uint32_t off_hi[detail::kMaxLanes], off_lo[detail::kMaxLanes], off_ph[detail::kMaxLanes];
  for (size_t j = 0; j < lanes; ++j) {
    const uint64_t o = a.step * j;
    off_hi[j] = static_cast<uint32_t>(o >> 32);
    off_lo[j] = static_cast<uint32_t>(o);
    off_ph[j] = static_cast<uint32_t>(a.pstep * j);
  }
  const auto v_off_hi = hn::Load(du, off_hi), v_off_lo = hn::Load(du, off_lo), v_off_ph = hn::Load(du, off_ph);
  uint64_t acc = a.acc;
  uint32_t ph = a.ph;
  const uint64_t vstep = a.step * lanes;
  const uint32_t vpstep = a.pstep * static_cast<uint32_t>(lanes);
  // Fewer than one unit per sample: a vector's unit indices lie within `lanes` of its first one,
  // so one load of vals and an in-register lookup replace the gather (vals padded by kMaxLanes).
  const bool permute = a.step < (uint64_t{1} << 32);
  size_t i = 0;
  for (; permute && i + lanes <= a.n; i += lanes) {
    const auto lo = hn::Add(hn::Set(du, static_cast<uint32_t>(acc)), v_off_lo);
    const auto carry = hn::Lt(lo, v_off_lo);
    const auto rel = hn::Sub(v_off_hi, hn::VecFromMask(du, carry));  // index - first index
    const auto k = hn::ShiftRight<32 - detail::kTrigBits>(hn::Add(hn::Set(du, ph), v_off_ph));
    const auto x = hn::TableLookupLanes(hn::LoadU(df, a.vals + (acc >> 32)), hn::IndicesFromVec(df, hn::BitCast(di, rel)));
    const auto c = hn::GatherIndex(df, a.cos_t, hn::BitCast(di, k));
    const auto s = hn::GatherIndex(df, a.sin_t, hn::BitCast(di, k));
    hn::StoreU(hn::Add(hn::LoadU(df, a.I + i), hn::Mul(x, c)), df, a.I + i);
    hn::StoreU(hn::Add(hn::LoadU(df, a.Q + i), hn::Mul(x, s)), df, a.Q + i);
    acc += vstep;
    ph += vpstep;
  }
  for (; i + lanes <= a.n; i += lanes) {
    // unit index (acc + j step) >> 32 = hi(acc) + hi(j step) + carry(lo(acc) + lo(j step))
    const auto lo = hn::Add(hn::Set(du, static_cast<uint32_t>(acc)), v_off_lo);
    const auto carry = hn::Lt(lo, v_off_lo);  // wrapped
    auto idx = hn::Add(hn::Set(du, static_cast<uint32_t>(acc >> 32)), v_off_hi);
    idx = hn::Sub(idx, hn::VecFromMask(du, carry));  // all-ones mask = -1: adds the carry
    const auto k = hn::ShiftRight<32 - detail::kTrigBits>(hn::Add(hn::Set(du, ph), v_off_ph));
    const auto x = hn::GatherIndex(df, a.vals, hn::BitCast(di, idx));
    const auto c = hn::GatherIndex(df, a.cos_t, hn::BitCast(di, k));
    const auto s = hn::GatherIndex(df, a.sin_t, hn::BitCast(di, k));
    hn::StoreU(hn::Add(hn::LoadU(df, a.I + i), hn::Mul(x, c)), df, a.I + i);
    hn::StoreU(hn::Add(hn::LoadU(df, a.Q + i), hn::Mul(x, s)), df, a.Q + i);
    acc += vstep;
    ph += vpstep;
  }
  for (; i < a.n; ++i) {
    const float x = a.vals[acc >> 32];
    const uint32_t k = ph >> (32 - detail::kTrigBits);
    a.I[i] += x * a.cos_t[k];
    a.Q[i] += x * a.sin_t[k];
    acc += a.step;
    ph += a.pstep;
  }
}

// out[i] = sum_k taps[k] x[i + nt - 1 - k], k = 0 .. nt-1 in order (products rounded, then summed).
void Fir(const float* HWY_RESTRICT x, const float* HWY_RESTRICT taps, size_t nt, float* HWY_RESTRICT out, size_t n) {
  const hn::ScalableTag<float> df;
  const size_t lanes = hn::Lanes(df);
  size_t i = 0;
  for (; i + lanes <= n; i += lanes) {
    auto s = hn::Zero(df);
    for (size_t k = 0; k < nt; ++k) s = hn::Add(s, hn::Mul(hn::Set(df, taps[k]), hn::LoadU(df, x + i + nt - 1 - k)));
    hn::StoreU(s, df, out + i);
  }
  for (; i < n; ++i) {
    float s = 0;
    for (size_t k = 0; k < nt; ++k) s += taps[k] * x[i + nt - 1 - k];
    out[i] = s;
  }
}

// out_iq[2i] = round(clamp(fi[i] g)), out_iq[2i + 1] = round(clamp(fq[i] g)) (nearest, ties to
// even: std::lrint in the default rounding mode); returns the samples with a component beyond lim.
int64_t Quantise(const float* HWY_RESTRICT fi, const float* HWY_RESTRICT fq, float g, float lim, int32_t* HWY_RESTRICT out_iq,
                 size_t n) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const size_t lanes = hn::Lanes(df);
  const auto vg = hn::Set(df, g), vlim = hn::Set(df, lim), vneg = hn::Set(df, -lim);
  int64_t clipped = 0;
  size_t i = 0;
  for (; i + lanes <= n; i += lanes) {
    const auto x = hn::Mul(hn::LoadU(df, fi + i), vg), y = hn::Mul(hn::LoadU(df, fq + i), vg);
    const auto out = hn::Or(hn::Or(hn::Gt(x, vlim), hn::Lt(x, vneg)), hn::Or(hn::Gt(y, vlim), hn::Lt(y, vneg)));
    clipped += static_cast<int64_t>(hn::CountTrue(df, out));
    const auto xi = hn::NearestInt(hn::Min(hn::Max(x, vneg), vlim));
    const auto yi = hn::NearestInt(hn::Min(hn::Max(y, vneg), vlim));
    hn::StoreInterleaved2(xi, yi, di, out_iq + 2 * i);
  }
  for (; i < n; ++i) {
    const float x = fi[i] * g, y = fq[i] * g;
    if (x > lim || x < -lim || y > lim || y < -lim) ++clipped;
    out_iq[2 * i] = static_cast<int32_t>(std::lrint(std::clamp(x, -lim, lim)));
    out_iq[2 * i + 1] = static_cast<int32_t>(std::lrint(std::clamp(y, -lim, lim)));
  }
  return clipped;
}

}  // namespace ldrn::sim::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace ldrn::sim::detail {
HWY_EXPORT(RenderPath);
HWY_EXPORT(Fir);
HWY_EXPORT(Quantise);
int64_t quantise(const float* fi, const float* fq, float g, float lim, int32_t* out_iq, size_t n) {
  return HWY_DYNAMIC_DISPATCH(Quantise)(fi, fq, g, lim, out_iq, n);
}
void render_path(const RenderArgs& a) { HWY_DYNAMIC_DISPATCH(RenderPath)(a); }
void fir(const float* x, const float* taps, size_t n_taps, float* out, size_t n) {
  HWY_DYNAMIC_DISPATCH(Fir)(x, taps, n_taps, out, n);
}
}  // namespace ldrn::sim::detail
#endif
