#pragma once
// Multi-correlator: one segment of complex baseband samples, one carrier NCO and one code NCO
// shared by several code tables (E1-B and E1-C, or L2C CM and CL, in one pass) and several taps
// (E/P/L, VE/VL) per table (docs/receiver.md; Kaplan & Hegarty, "Understanding GPS/GNSS", 3rd ed.,
// §8.8 correlators; GNSS-SDR volk_gnsssdr "16ic_xn_resampler" + "16ic_x2_dot_prod_16ic_xn" for
// the same job).
//
// For samples n = 0 .. N-1 of the segment, table t (length L_t) and tap k:
//   out[t * K + k] = sum_n x[n] * exp(-j 2 pi (phi0 + n dphi)) * T_t[floor(c0 + off_k + n dc) mod L_t]
// phi0 = carrier_phase_cyc, dphi = carrier_step_cyc (baseband carrier: cycles, cycles/sample),
// c0 = code_phase_slots, dc = code_step_slots (slots, slots/sample), off_k = tap_offsets_slots[k]
// (a positive offset is an EARLY tap: it reads the replica ahead). The mod is the positive one.
// All tables share c0: it is the code phase in the longest table (e.g. within the 100 ms E1-C or
// the 1.5 s CL period); shorter tables (E1-B 4 ms, CM 20 ms) wrap at their own length, which
// divides it.
// Output units: input units x a unit-amplitude carrier x table values, as complex<double>. The fast
// kernel sums exactly in integers per chunk and rotates/scales the chunk sums in double, so both
// implementations return the same quantity; int32 would overflow (2^11 x N at 20 Msps over 4 ms)
// and the loops work in doubles anyway.
//
// Fast kernel (Google Highway, runtime dispatch to the best target of the CPU): the segment is cut
// into chunks of kChunkSamples samples (half as many where a chunk's code window would exceed the
// kernel's 240-slot buffer: high code step or wide taps).
//  - carrier: exp(-j 2 pi (phi0 + n dphi)) = z_c r_l with n = n0 + l; r_l = round(kCarrierAmplitude
//    exp(-j 2 pi dphi l)) as int32 (the same for every chunk, computed once per call) wipes the
//    samples in integer lanes; z_c = exp(-j 2 pi (phi0 + n0 dphi)) (double, by recurrence,
//    re-derived exactly every 32 chunks) rotates each chunk's integer sums;
//  - code: per tap a 64-bit Q.40 slot position (exact integer steps), and within a chunk a uint32
//    Q8.24 position relative to the chunk's table window (the slots the chunk touches, widened
//    once per table and chunk); the code values are looked up in-register (one window load and a
//    lane permutation per vector) when a vector's taps span fewer slots than lanes, one window
//    load per tap when only each tap's indices do (a code step near one slot per sample: E1 at
//    2.1 Msps), else gathered;
//  - products x r_l T in int32 lanes (|.| <= 2^11 x 2^11 x sqrt(2) = 2^22.5), summed exactly per
//    chunk (256 x 2^22.5 < 2^31 even in one lane). The wipe-off x r_l is one pairwise int16
//    multiply-add per component (x86 madd: (x_i, x_q) . (re r_l, -im r_l) and its twin); the taps
//    and tables of a call are summed in one pass over the chunk (the channel's shapes, 1 or 2
//    tables x 3 taps, fully fused; others tap by tap), sharing the wiped samples, the window
//    loads and the code positions. Same integers as one tap of one table at a time.
// Quantisation (what separates the fast kernel from the reference, tested in
// tests/correlator_test.cpp): per sample the carrier phasor differs from exp(-j theta) by at most
// carrier_error_bound() (the rounding of r_l); a code index differs only for a sample whose exact
// slot position lies within kCodePositionErrorSlots of a slot boundary.
//
// Preconditions (std::invalid_argument): out.size() == tables.size() * tap_offsets_slots.size();
// every table non-empty; |x_i|, |x_q| <= kMaxInputAbs (fast kernel); 0 < code_step_slots <=
// kMaxCodeStepSlots; |carrier_step_cyc| < 0.5; max - min tap offset <= kMaxTapSpanSlots; at most
// 8 tables and 16 taps; all values finite. Segments longer than 2^21 samples are correlated in
// parts. Pure: no state, no threads, no I/O, no allocation (scratch on the stack).
#include <complex>
#include <cstdint>
#include <span>

#include "common/sdr/replica.hpp"

namespace ldrn::sdr {

struct NcoSegment {  // replica over the segment's samples n = 0 .. N-1
  double carrier_phase_cyc = 0;  // baseband carrier phase at n = 0, cycles
  double carrier_step_cyc = 0;   // cycles per sample: (f_if + f_doppler) / f_s
  double code_phase_slots = 0;   // code phase at n = 0, slots (any real; wrapped per table)
  double code_step_slots = 0;    // slots per sample: slot_rate (1 + f_doppler / f_carrier) / f_s
};

inline constexpr int kMaxInputAbs = 2048;             // 2^11: ci8 widened (<= 128) fits with margin
inline constexpr int kCarrierAmplitude = 2048;        // 2^11, fixed-point carrier amplitude
inline constexpr int kChunkSamples = 256;             // fast kernel re-anchoring interval (max)
inline constexpr int kCodeFracBits = 24;              // uint32 Q8.24 slot position within a chunk
inline constexpr double kMaxCodeStepSlots = 1.5;      // >= 1.37 Msps for 2.046e6 slots/s
inline constexpr double kMaxTapSpanSlots = 32;
// |fixed - exact| slot position of the fast kernel: Q.40 steps over <= 2^21 samples (2^-20), then
// Q8.24 within a chunk ((kChunkSamples + 1) x 2^-(kCodeFracBits + 1)).
inline constexpr double kCodePositionErrorSlots = (kChunkSamples + 1) * 0x1p-25 + 0x1p-20;

// Bound of |z_c r_l / kCarrierAmplitude - exp(-j theta)| per sample of the fast kernel:
// sqrt(2) / 2 / kCarrierAmplitude (3.5e-4) plus the double recurrences' rounding.
double carrier_error_bound();

// Fast: Highway kernel, dispatched at run time.
void correlate(std::span<const std::complex<int16_t>> x, const NcoSegment& nco,
               std::span<const CodeTable* const> tables, std::span<const double> tap_offsets_slots,
               std::span<std::complex<double>> out);

// Reference: the equation above in plain double maths, one sample at a time.
void correlate_reference(std::span<const std::complex<int16_t>> x, const NcoSegment& nco,
                         std::span<const CodeTable* const> tables, std::span<const double> tap_offsets_slots,
                         std::span<std::complex<double>> out);

}  // namespace ldrn::sdr
