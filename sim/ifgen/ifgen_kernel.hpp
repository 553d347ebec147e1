#pragma once
// Internal interface between ifgen.cpp and its Highway kernels (ifgen_hwy.cpp, runtime dispatch).
// Both kernels give the same floats as the plain loops written beside each declaration.
#include <cstddef>
#include <cstdint>

namespace ldrn::sim::detail {

inline constexpr int kTrigBits = 12;  // sin/cos table of 2^kTrigBits entries
inline constexpr size_t kMaxLanes = 64;

// One signal path over a block, added to the block's raw I/Q sums:
//   for i < n: x = vals[acc >> 32]; k = ph >> (32 - kTrigBits);
//              I[i] += x * cos_t[k]; Q[i] += x * sin_t[k]; acc += step; ph += pstep (mod 2^32)
// acc: Q32.32 unit position relative to vals[0]; vals must hold every index reached plus
// kMaxLanes readable (padding) values after the last.
struct RenderArgs {
  const float* vals = nullptr;
  uint64_t acc = 0, step = 0;
  uint32_t ph = 0, pstep = 0;
  const float* cos_t = nullptr;
  const float* sin_t = nullptr;
  float* I = nullptr;
  float* Q = nullptr;
  size_t n = 0;
};
void render_path(const RenderArgs& a);

// FIR: out[i] = sum over k = 0 .. n_taps-1 (in that order) of taps[k] * x[i + n_taps - 1 - k], i < n.
void fir(const float* x, const float* taps, size_t n_taps, float* out, size_t n);

// Gain, clamp to [-lim, lim] and round to nearest (ties to even, std::lrint's default):
//   out_iq[2i] = lrint(clamp(fi[i] g)), out_iq[2i + 1] = lrint(clamp(fq[i] g)), i < n.
// Returns the count of samples with a component outside [-lim, lim] before the clamp.
int64_t quantise(const float* fi, const float* fq, float g, float lim, int32_t* out_iq, size_t n);

}  // namespace ldrn::sim::detail
