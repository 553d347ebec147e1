#pragma once
// SBAS symbols as the station's receiver demodulated them, cut into small batches for publishing
// as observed symbol streams (../shared/notes/bit-prediction.md: SBAS must be observed; raw
// decisions minimise the age of data, the Viterbi-corrected re-encoding minimises errors).
//
// Raw decisions (sdr::SbasSymbolDecision): only those with a transmit time (polarity known and a
// message dated, i.e. the receiver's time solution has named the second) are used; the others
// are counted (dropped_before_time_known). Batches lie on a GPS-time grid shared by every station:
// batch b of a satellite holds the symbols whose leading edge t satisfies
//   b · N · T ≤ t < (b + 1) · N · T,   N = batch_symbols, T = 2 ms,
// so two stations that demodulated the same symbols publish streams with the same key (first
// symbol time, period, length) and the server votes them symbol by symbol. A batch is due
//   * complete: when its N-th symbol has arrived;
//   * incomplete: when its oldest symbol ended max_latency_s ago in stream time (the sample
//     position the receiver has been pushed to): the symbols held are published as their
//     contiguous runs (a loss of lock, a symbol slip) and counted; symbols of that batch that
//     arrive later are dropped and counted (late).
// So a symbol is published at most max(N · T, max_latency_s) plus one pushed block after its last
// sample was pushed (stream time; a paced source makes that wall time).
// Corrected symbols (sdr::SbasCorrectedSymbols, option corrected): one stream of 500 symbols per
// decoded message, due as soon as the receiver hands it over.
// Fault injection (extra_error_rate): each published raw symbol flipped with that probability
// (seeded), for a station the vote must outvote.
// Pure: no clocks, no DDS; times are sample indices of the SBAS band's stream.
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/nav/symbol_stream.hpp"
#include "common/sdr/receiver/receiver.hpp"

namespace ldrn::station {

inline constexpr int64_t kSbasSymbolPeriodNs = 2'000'000;

struct SbasBatchOptions {
  int batch_symbols = 25;         // N: divides 500 (so batches tile each message second), 1..250
  double max_latency_s = 0.1;     // >= N · 2 ms, <= 2 s
  bool corrected = false;         // also the re-encoded messages
  double extra_error_rate = 0;    // [0, 0.5], raw symbols only
  uint64_t seed = 1;
};
// Errors name the field ("symbols.batch_symbols", "symbols.max_latency_s", ...).
gnss::Status validate(const SbasBatchOptions& o);

// A stream due for publishing, with the sample index (SBAS band) at the end of each symbol.
struct SymbolBatch {
  nav::SymbolStream stream;
  std::vector<int64_t> end_samples;  // one per symbol
  bool corrected = false;
};

struct SbasBatchCounts {
  uint64_t decisions = 0;                  // raw decisions handed in
  uint64_t dropped_before_time_known = 0;  // ... without a transmit time
  uint64_t dropped_late = 0;               // ... for a batch already published
  uint64_t duplicates = 0;                 // ... for a symbol already held (ignored)
  uint64_t batches = 0;                    // raw streams due (complete or not)
  uint64_t incomplete_batches = 0;         // ... of those, runs of an incomplete batch
  uint64_t symbols = 0;                    // raw symbols in them
  uint64_t symbols_flipped = 0;            // by extra_error_rate
  uint64_t corrected_streams = 0;
  uint64_t corrected_symbols = 0;
};

class SbasSymbolBatcher {
 public:
  // Preconditions: validate(opt) passed. station_id seeds the fault injection with opt.seed.
  SbasSymbolBatcher(SbasBatchOptions opt, const std::string& station_id);
  void add(const sdr::SbasSymbolDecision& d);
  void add(const sdr::SbasCorrectedSymbols& c);
  // The batches due once the SBAS band's stream has been pushed up to sample now_sample
  // (exclusive) at fs_hz samples per second, in order of their first symbol per satellite.
  std::vector<SymbolBatch> take_due(int64_t now_sample, double fs_hz);
  // Everything held (the end of the stream).
  std::vector<SymbolBatch> take_all();
  const SbasBatchCounts& counts() const { return n_; }
  const SbasBatchOptions& options() const { return opt_; }

 private:
  struct Open {
    std::vector<uint8_t> symbols;      // N entries
    std::vector<int64_t> end_samples;  // N entries
    std::vector<bool> held;            // N entries
    int count = 0;
    int64_t oldest_end_sample = 0;
  };
  using Key = std::pair<gnss::SatId, int64_t>;  // (satellite, batch index b)
  void close(const Key& k, Open& o, std::vector<SymbolBatch>& out);
  SbasBatchOptions opt_;
  int64_t batch_ns_;
  std::map<Key, Open> open_;
  std::map<gnss::SatId, int64_t> closed_through_;  // highest batch index published per satellite
  std::vector<SymbolBatch> corrected_;
  std::mt19937_64 rng_;
  SbasBatchCounts n_;
};

// Fixed-bin latency histogram (0.1 ms bins up to 2 s, then an overflow bin): p50/p99/max of a
// long-running station in bounded memory. Quantiles are the upper edge of the bin holding the
// nearest-rank sample (max: the largest value added).
class LatencyHistogram {
 public:
  void add(double latency_s);
  uint64_t count() const { return n_; }
  std::optional<double> quantile_s(double p) const;  // p in (0, 1]
  std::optional<double> max_s() const;

 private:
  static constexpr double kBin_s = 1e-4;
  static constexpr size_t kBins = 20000;
  std::vector<uint64_t> bins_ = std::vector<uint64_t>(kBins + 1, 0);
  uint64_t n_ = 0;
  double max_s_ = 0;
};

}  // namespace ldrn::station
