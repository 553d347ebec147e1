#include "common/sdr/correlator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/gnss/constants.hpp"
#include "common/sdr/correlator_kernel.hpp"

namespace ldrn::sdr {
static_assert(sizeof(std::complex<int16_t>) == 2 * sizeof(int16_t), "complex<int16_t> must be two packed int16");

namespace {

// A message literal, not a std::string: the checks run on every call (a few thousand per channel
// and second), and building the strings cost more than the checks.
void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("sdr::correlate: ") + what);
}

void validate(const NcoSegment& nco, std::span<const CodeTable* const> tables, std::span<const double> offsets,
              std::span<std::complex<double>> out) {
  check(out.size() == tables.size() * offsets.size(), "out.size() != tables x taps");
  check(std::isfinite(nco.carrier_phase_cyc) && std::isfinite(nco.carrier_step_cyc) &&
            std::isfinite(nco.code_phase_slots) && std::isfinite(nco.code_step_slots),
        "non-finite NCO value");
  check(nco.code_step_slots > 0 && nco.code_step_slots <= kMaxCodeStepSlots, "code_step_slots outside (0, 1.5]");
  check(std::abs(nco.carrier_step_cyc) < 0.5, "|carrier_step_cyc| >= 0.5");
  for (const CodeTable* t : tables) check(t != nullptr && !t->slots.empty(), "empty code table");
  check(tables.size() <= detail::kMaxTables, "more than 8 tables");
  check(offsets.size() <= detail::kMaxTaps, "more than 16 taps");
  if (offsets.empty()) return;
  double lo = offsets[0], hi = offsets[0];
  for (double o : offsets) {
    check(std::isfinite(o), "non-finite tap offset");
    lo = std::min(lo, o), hi = std::max(hi, o);
  }
  check(hi - lo <= kMaxTapSpanSlots, "tap offsets span more than kMaxTapSpanSlots");
}

}  // namespace

double carrier_error_bound() {
  // each component of round(A exp(j 2 pi dphi l)) is within 1/2 of A cos, A sin; the double
  // recurrences of the phasors add ~1e-13
  return std::sqrt(0.5) / kCarrierAmplitude + 1e-12;
}

void correlate_reference(std::span<const std::complex<int16_t>> x, const NcoSegment& nco,
                         std::span<const CodeTable* const> tables, std::span<const double> offsets,
                         std::span<std::complex<double>> out) {
  validate(nco, tables, offsets, out);
  const size_t taps = offsets.size();
  std::vector<std::complex<double>> acc(out.size());
  for (size_t n = 0; n < x.size(); ++n) {
    const double nd = static_cast<double>(n);
    const double theta = 2 * gnss::kPi * (nco.carrier_phase_cyc + nd * nco.carrier_step_cyc);
    const std::complex<double> y = std::complex<double>(x[n].real(), x[n].imag()) * std::polar(1.0, -theta);
    for (size_t t = 0; t < tables.size(); ++t) {
      const auto& slots = tables[t]->slots;
      const auto len = static_cast<int64_t>(slots.size());
      for (size_t k = 0; k < taps; ++k) {
        const auto i = static_cast<int64_t>(std::floor(nco.code_phase_slots + offsets[k] + nd * nco.code_step_slots));
        const int64_t m = ((i % len) + len) % len;
        acc[t * taps + k] += y * static_cast<double>(slots[static_cast<size_t>(m)]);
      }
    }
  }
  for (size_t i = 0; i < out.size(); ++i) out[i] = acc[i];
}

void correlate(std::span<const std::complex<int16_t>> x, const NcoSegment& nco, std::span<const CodeTable* const> tables,
               std::span<const double> offsets, std::span<std::complex<double>> out) {
  validate(nco, tables, offsets, out);
  std::array<double, 2 * detail::kMaxTables * detail::kMaxTaps> acc{};
  if (x.empty() || out.empty()) {
    std::fill(out.begin(), out.end(), std::complex<double>{});
    return;
  }
  int32_t max_abs = 0;
  for (size_t n0 = 0; n0 < x.size(); n0 += detail::kMaxKernelSamples) {  // a part at a time
    detail::KernelArgs a;
    a.x_iq = reinterpret_cast<const int16_t*>(x.data() + n0);
    a.n = std::min(detail::kMaxKernelSamples, x.size() - n0);
    a.nco = nco;
    a.nco.carrier_phase_cyc += static_cast<double>(n0) * nco.carrier_step_cyc;
    a.nco.code_phase_slots += static_cast<double>(n0) * nco.code_step_slots;
    a.tables = tables.data();
    a.n_tables = tables.size();
    a.offsets_slots = offsets.data();
    a.n_taps = offsets.size();
    a.acc = acc.data();
    max_abs = std::max(max_abs, detail::correlate_kernel(a));
  }
  if (max_abs > kMaxInputAbs)
    throw std::invalid_argument("sdr::correlate: input sample magnitude " + std::to_string(max_abs) + " > kMaxInputAbs");
  for (size_t i = 0; i < out.size(); ++i)
    out[i] = std::complex<double>(acc[2 * i], acc[2 * i + 1]) / static_cast<double>(kCarrierAmplitude);
}

}  // namespace ldrn::sdr
