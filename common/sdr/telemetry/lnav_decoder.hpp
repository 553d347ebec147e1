#pragma once
// GPS L1 C/A LNAV telemetry (IS-GPS-200 20.3.2-20.3.5): 50 bps symbols from a tracking channel →
// subframes with their transmit-time anchor → ephemeris, almanac, ionosphere and UTC.
//
// Input: one soft symbol per 20 ms bit (symbol_history.hpp: sign = decision, positive = bit 0,
// with the sample index of the bit's end), after the channel's bit synchronisation.
//
// Frame synchronisation rule (LnavFrameSync):
//   candidate at symbol p: bits p..p+7 equal the preamble 10001011 (upright) or 01110100
//     (inverted); after polarity correction, words 1 (TLM) and 2 (HOW) pass parity (Table 20-XIV,
//     with D29* = D30* = 0 before the TLM, which word 10's t bits guarantee), the HOW subframe ID
//     is 1..5, the TOW count < 100800, and — when symbols p−2, p−1 are held — those two
//     (corrected) bits are 0 0 (end of the previous subframe's word 10).
//   sync:      a second candidate exactly 300 symbols later with the same polarity, the next
//     subframe ID (id mod 5 + 1) and the TOW count + 1 (mod 100800).
//   time-assisted sync (set_time_hint): when the receiver already knows its time, the satellite's
//     transmit time at the candidate's first sample is predicted (receiver time − predicted travel
//     time); a candidate whose subframe start (HOW TOW − 6 s) is within kLnavHintTolerance_s of
//     the prediction is synced at once, 60 symbols into the subframe instead of 360: its TOW
//     and polarity are known 6 s earlier (anchor(), inverted()); the subframe itself is decoded
//     and emitted at its end as in sync. A random candidate also matching the hint: one TOW
//     value in 100800 at most, on top of the 2.3e-7 per symbol below.
//   A random 60-bit window passes one candidate test with probability about
//   2·2^-8·2^-12·(5/8)·(100800/131072)·(1/4) ≈ 2.3e-7 per symbol, and sync needs a second,
//   TOW-consistent candidate 300 symbols later (a further ≈ 2^-8·2^-12·2^-17·(1/5)): no false
//   sync expected in the life of a receiver; the unit test runs 2e6 noise symbols (11 h) and
//   counts preamble matches, candidates and syncs.
//   In sync: every 300 symbols the subframe is decoded (codecs::decode_lnav_subframe: preamble +
//   all ten parities). All pass and TOW continues → emitted. TLM/HOW good but a data word fails
//   → not emitted, counted (subframe_parity_failures), sync kept. TLM/HOW bad under the current
//   polarity but good inverted with TOW continuing → a half-cycle slip: polarity flipped,
//   counted. TLM/HOW bad → missed; more than max_missed_subframes consecutive misses → sync lost
//   (counted), the search restarts over the symbols still held.
//
// Transmit time: a subframe starts at GPS TOW = HOW TOW − 6 s (the HOW carries the next
// subframe's start). With the frame's start_sample, symbol k of the subframe starts at transmit
// time tow_start_s + k · 20 ms (TowAnchor).
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "common/gnss/time.hpp"
#include "common/nav/codecs/lnav.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/sdr/telemetry/symbol_history.hpp"

namespace ldrn::sdr::telemetry {

inline constexpr double kLnavSymbolPeriod_s = 0.02;
inline constexpr double kLnavHintTolerance_s = 0.01;  // time-assisted sync: |predicted − candidate| transmit time

struct LnavFrameSyncOptions {
  int max_missed_subframes = 1;  // consecutive TLM/HOW failures tolerated in sync (≥ 0)
};

// One subframe that passed every parity check.
struct LnavFrame {
  nav::codecs::LnavSubframe subframe;  // decoded words (inversion removed), ID, HOW TOW, page SV ID
  nav::codecs::Bits bits;              // the 300 symbols as transmitted (polarity of the input removed)
  int64_t first_symbol = 0;            // index (since the last reset) of the subframe's first symbol
  int64_t start_sample = 0;            // sample index at the start of the first symbol
  int64_t end_sample = 0;              // sample index at the end of the last symbol
  int tow_start_s = 0;                 // transmit time at start_sample, s of GPS week (HOW TOW − 6)
  std::optional<int> page;             // SF4/5 page number 1..25 ((tow_start_s / 30) mod 25 + 1)
  bool inverted = false;               // the pushed symbols were the negated transmitted levels
  TowAnchor anchor() const { return {start_sample, tow_start_s, kLnavSymbolPeriod_s}; }
};

struct LnavSyncDiagnostics {
  uint64_t symbols = 0;
  uint64_t preamble_matches = 0;         // 8-bit preamble (either polarity) seen while searching
  uint64_t candidates = 0;               // ... that also passed TLM/HOW parity and HOW range checks
  uint64_t candidates_unconfirmed = 0;   // candidates with no follow-up 300 symbols later
  uint64_t syncs = 0;                    // sync declared
  uint64_t syncs_time_assisted = 0;      // ... of them on one candidate that matched the time hint
  uint64_t sync_losses = 0;              // sync lost after missed TLM/HOW
  uint64_t subframes_ok = 0;             // emitted
  uint64_t subframe_parity_failures = 0; // TLM/HOW good, a data word failed parity: not emitted
  uint64_t tlm_how_misses = 0;           // in sync, TLM/HOW failed (or TOW did not continue)
  uint64_t polarity_flips = 0;           // in sync, the polarity reversed (half-cycle slip)
  uint64_t resets = 0;                   // reset() calls (loss of lock reported by the channel)
};

class LnavFrameSync {
 public:
  explicit LnavFrameSync(const LnavFrameSyncOptions& opt = {});
  // Pushes one symbol; returns the subframe that completed (at most one per call: when a re-sync
  // over held symbols completes two at once, the second comes with the next symbol).
  std::optional<LnavFrame> push(float soft, int64_t end_sample);
  // Loss of lock reported by the channel: symbols, candidates and sync dropped.
  void reset();
  // Time-assisted sync: the predicted transmit time (s of GPS week, satellite time) at a sample
  // index, nullopt when the receiver cannot predict it (no solved time, position or ephemeris).
  using TimeHint = std::function<std::optional<double>(int64_t sample)>;
  void set_time_hint(TimeHint hint) { hint_ = std::move(hint); }

  SyncState state() const { return state_; }
  // Polarity of the input while synced (true: negated; the channel's Costas loop sits on the
  // other half cycle), nullopt while searching.
  std::optional<bool> inverted() const;
  // Start of the last subframe whose TLM/HOW passed, while synced.
  std::optional<TowAnchor> anchor() const;
  const LnavSyncDiagnostics& diagnostics() const { return diag_; }

 private:
  struct Candidate {
    int64_t start;
    bool inverted;
    int tow_count;
    int subframe_id;
  };
  std::optional<Candidate> check_tlm_how(int64_t p, bool inverted) const;
  std::optional<LnavFrame> search_at(int64_t p);
  std::optional<LnavFrame> in_sync();
  std::optional<LnavFrame> decode_at(int64_t p, bool inverted);
  void process();
  uint8_t corrected(int64_t k, bool inverted) const { return static_cast<uint8_t>(hist_.bit(k) ^ (inverted ? 1 : 0)); }

  LnavFrameSyncOptions opt_;
  SymbolHistory hist_;
  SyncState state_ = SyncState::kSearching;
  std::vector<Candidate> candidates_;
  std::deque<LnavFrame> pending_;  // decoded, not yet returned
  int64_t next_start_ = 0;  // in sync: first symbol of the subframe being received
  bool inverted_ = false;
  int expected_tow_count_ = 0;  // in sync: HOW TOW count expected in the next subframe
  int expected_id_ = 0;
  int missed_ = 0;
  std::optional<TowAnchor> anchor_;
  TimeHint hint_;
  LnavSyncDiagnostics diag_;
};

// UTC parameters from SF4 page 18 (SV ID 56; 20.3.3.5.1.6): A0, A1, tot, WNt, ΔtLS, WNLSF, DN,
// ΔtLSF (WNt/WNLSF as their 8 transmitted LSBs); nullopt for other subframes/pages.
std::optional<nav::codecs::LnavUtc> lnav_utc(const nav::codecs::LnavSubframe& sf);

struct LnavDecoderOptions {
  int prn = 0;                      // the channel's PRN (LNAV does not carry it), 1..32
  gnss::GpsTime week_reference;     // any time within ±512 weeks, resolves the 10-bit week
  LnavFrameSyncOptions sync;
};

// What one push changed.
struct LnavUpdate {
  std::optional<LnavFrame> frame;  // the subframe that completed with this symbol
  bool ephemeris = false;          // ephemeris() is new (first, or new IODE/IODC/toe)
  bool almanac = false;            // an almanac entry (or the almanac reference time) changed
  bool iono = false;               // klobuchar() changed
  bool utc = false;                // utc() changed
};

struct LnavDecoderDiagnostics {
  uint64_t ephemerides = 0;        // distinct ephemerides assembled
  uint64_t iod_mismatches = 0;     // subframes 1-3 held but IODE/IODC disagreed (waiting)
};

// Frame sync + assembly for one satellite. Keeps the last copy of every subframe (1-5) and of
// every SF4/SF5 page (by page number 1..25), across losses of lock.
class LnavDecoder {
 public:
  explicit LnavDecoder(const LnavDecoderOptions& opt);
  LnavUpdate push(float soft, int64_t end_sample);
  // Loss of lock: sync restarts; decoded content is kept.
  void reset_lost_lock() { sync_.reset(); }
  void set_time_hint(LnavFrameSync::TimeHint hint) { sync_.set_time_hint(std::move(hint)); }

  const LnavFrameSync& sync() const { return sync_; }
  const std::optional<nav::KeplerEph>& ephemeris() const { return eph_; }
  const std::optional<nav::KlobucharCoeffs>& klobuchar() const { return iono_; }
  // UTC parameters of SF4 page 18, WNt and WN_LSF resolved to full weeks.
  const std::optional<nav::codecs::LnavUtc>& utc() const { return utc_; }
  // Almanac entries by PRN (SF4 pages 2-5, 7-10; SF5 pages 1-24), health 63 = SV not available.
  const std::map<int, nav::codecs::LnavAlmanac>& almanac() const { return almanac_; }
  // Almanac reference time from SF5 page 25 (toa s, 8-bit WNa resolved to a full week).
  std::optional<gnss::GpsTime> almanac_reference() const { return almanac_ref_; }
  // Full GPS week from the last subframe 1 (10-bit WN resolved against week_reference).
  std::optional<int> week() const { return week_; }
  // Latest copy of subframe 1..5 (nullopt before the first one, or id out of range).
  const std::optional<LnavFrame>& last_subframe(int subframe_id) const;
  // Latest copy of SF4 (subframe_id 4) or SF5 (5) page 1..25.
  const std::optional<LnavFrame>& last_page(int subframe_id, int page) const;
  const LnavDecoderDiagnostics& diagnostics() const { return diag_; }

 private:
  void assemble(const LnavFrame& f, LnavUpdate& u);

  LnavDecoderOptions opt_;
  LnavFrameSync sync_;
  std::array<std::optional<LnavFrame>, 5> subframes_;
  std::array<std::array<std::optional<LnavFrame>, 25>, 2> pages_;
  std::optional<nav::KeplerEph> eph_;
  std::optional<nav::KlobucharCoeffs> iono_;
  std::optional<nav::codecs::LnavUtc> utc_;
  std::map<int, nav::codecs::LnavAlmanac> almanac_;
  std::optional<gnss::GpsTime> almanac_ref_;
  std::optional<int> week_;
  LnavDecoderDiagnostics diag_;
  static const std::optional<LnavFrame> kNone;
};

}  // namespace ldrn::sdr::telemetry
