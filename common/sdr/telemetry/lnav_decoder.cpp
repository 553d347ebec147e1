#include "common/sdr/telemetry/lnav_decoder.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::sdr::telemetry {
namespace codecs = nav::codecs;

namespace {
constexpr int kSubframe = 300;
constexpr int kTowCounts = 100800;  // HOW TOW count modulus (one week in 6 s units)
constexpr int kWeek_s = 604800;
constexpr size_t kHistory = 2 * kSubframe + 64;

// n-bit field at 1-based bit position pos of a 24-bit LNAV data word.
inline uint32_t field(uint32_t word, int pos, int n) { return (word >> (24 - pos - n + 1)) & ((1u << n) - 1u); }
inline int64_t sfield(uint64_t v, int n) { return (v >> (n - 1)) & 1u ? static_cast<int64_t>(v) - (int64_t{1} << n) : static_cast<int64_t>(v); }
}  // namespace

const char* to_string(SyncState s) {
  switch (s) {
    case SyncState::kSearching: return "searching";
    case SyncState::kSynced: return "synced";
  }
  return "?";
}

LnavFrameSync::LnavFrameSync(const LnavFrameSyncOptions& opt) : opt_(opt), hist_(kHistory) {}

void LnavFrameSync::reset() {
  hist_.reset();
  candidates_.clear();
  state_ = SyncState::kSearching;
  anchor_.reset();
  missed_ = 0;
  ++diag_.resets;
}

std::optional<bool> LnavFrameSync::inverted() const {
  if (state_ != SyncState::kSynced) return std::nullopt;
  return inverted_;
}

std::optional<TowAnchor> LnavFrameSync::anchor() const {
  if (state_ != SyncState::kSynced) return std::nullopt;
  return anchor_;
}

std::optional<LnavFrameSync::Candidate> LnavFrameSync::check_tlm_how(int64_t p, bool inv) const {
  if (!hist_.holds(p) || !hist_.holds(p + 59)) return std::nullopt;
  auto word = [&](int64_t off) {
    uint32_t w = 0;
    for (int64_t k = 0; k < 30; ++k) w = (w << 1) | corrected(off + k, inv);
    return w;
  };
  const uint32_t w1 = word(p), w2 = word(p + 30);
  const uint32_t d1 = w1 >> 6;
  if ((d1 >> 16) != 0x8B || codecs::lnav_parity(d1, 0, 0) != (w1 & 63u)) return std::nullopt;
  const int d29s = static_cast<int>((w1 >> 1) & 1u), d30s = static_cast<int>(w1 & 1u);
  uint32_t d2 = (w2 >> 6) & 0xFFFFFFu;
  if (d30s) d2 = ~d2 & 0xFFFFFFu;
  if (codecs::lnav_parity(d2, d29s, d30s) != (w2 & 63u)) return std::nullopt;
  const int tow_count = static_cast<int>(d2 >> 7), id = static_cast<int>((d2 >> 2) & 7u);
  if (id < 1 || id > 5 || tow_count >= kTowCounts) return std::nullopt;
  if (hist_.holds(p - 2) && (corrected(p - 2, inv) | corrected(p - 1, inv))) return std::nullopt;
  return Candidate{p, inv, tow_count, id};
}

std::optional<LnavFrame> LnavFrameSync::decode_at(int64_t p, bool inv) {
  codecs::Bits b(kSubframe);
  for (int k = 0; k < kSubframe; ++k) b[static_cast<size_t>(k)] = corrected(p + k, inv);
  auto r = codecs::decode_lnav_subframe(b, 0, 0, 0);
  if (!r) {
    ++diag_.subframe_parity_failures;
    return std::nullopt;
  }
  LnavFrame f;
  f.subframe = *r;
  f.bits = std::move(b);
  f.first_symbol = p;
  f.start_sample = hist_.start_sample(p).value_or(hist_.end_sample(p));
  f.end_sample = hist_.end_sample(p + kSubframe - 1);
  f.tow_start_s = (r->tow_next_s - 6 + kWeek_s) % kWeek_s;
  if (r->subframe_id >= 4) f.page = (f.tow_start_s / 30) % 25 + 1;
  f.inverted = inv;
  ++diag_.subframes_ok;
  return f;
}

std::optional<LnavFrame> LnavFrameSync::search_at(int64_t p) {
  if (!hist_.holds(p) || !hist_.holds(p + 59)) return std::nullopt;
  uint32_t pre = 0;
  for (int64_t k = 0; k < 8; ++k) pre = (pre << 1) | hist_.bit(p + k);
  if (pre != 0x8B && pre != 0x74) return std::nullopt;
  ++diag_.preamble_matches;
  const bool inv = pre == 0x74;
  auto c = check_tlm_how(p, inv);
  // Candidates more than one subframe old can no longer be confirmed.
  auto stale = [&](const Candidate& q) { return q.start < p - kSubframe; };
  diag_.candidates_unconfirmed += static_cast<uint64_t>(std::count_if(candidates_.begin(), candidates_.end(), stale));
  std::erase_if(candidates_, stale);
  if (!c) return std::nullopt;
  ++diag_.candidates;
  if (hint_) {
    const int64_t start = hist_.start_sample(p).value_or(hist_.end_sample(p));
    const int tow_start = (c->tow_count * 6 - 6 + kWeek_s) % kWeek_s;
    if (const auto predicted = hint_(start);
        predicted && std::abs(std::remainder(*predicted - tow_start, static_cast<double>(kWeek_s))) <= kLnavHintTolerance_s) {
      ++diag_.syncs;
      ++diag_.syncs_time_assisted;
      state_ = SyncState::kSynced;
      inverted_ = inv;
      next_start_ = p;  // decoded by in_sync() once the subframe is complete
      expected_tow_count_ = c->tow_count;
      expected_id_ = c->subframe_id;
      missed_ = 0;
      candidates_.clear();
      anchor_ = TowAnchor{start, tow_start, kLnavSymbolPeriod_s};
      return std::nullopt;
    }
  }
  for (const auto& q : candidates_) {
    if (q.start != p - kSubframe || q.inverted != inv || (q.tow_count + 1) % kTowCounts != c->tow_count ||
        q.subframe_id % 5 + 1 != c->subframe_id)
      continue;
    ++diag_.syncs;
    state_ = SyncState::kSynced;
    inverted_ = inv;
    next_start_ = p;
    expected_tow_count_ = c->tow_count;
    expected_id_ = c->subframe_id;
    missed_ = 0;
    candidates_.clear();
    anchor_ = TowAnchor{hist_.start_sample(q.start).value_or(hist_.end_sample(q.start)),
                        (q.tow_count * 6 - 6 + kWeek_s) % kWeek_s, kLnavSymbolPeriod_s};
    return decode_at(q.start, inv);
  }
  candidates_.push_back(*c);
  return std::nullopt;
}

std::optional<LnavFrame> LnavFrameSync::in_sync() {
  if (hist_.size() < next_start_ + kSubframe) return std::nullopt;
  const int64_t s = next_start_;
  auto continues = [&](const std::optional<Candidate>& c) {
    return c && c->tow_count == expected_tow_count_ && c->subframe_id == expected_id_;
  };
  auto c = check_tlm_how(s, inverted_);
  if (!continues(c)) {
    auto flipped = check_tlm_how(s, !inverted_);
    if (continues(flipped)) {
      inverted_ = !inverted_;
      ++diag_.polarity_flips;
      c = flipped;
    }
  }
  const bool ok = continues(c);
  next_start_ += kSubframe;
  expected_tow_count_ = (expected_tow_count_ + 1) % kTowCounts;
  expected_id_ = expected_id_ % 5 + 1;
  if (ok) {
    missed_ = 0;
    anchor_ = TowAnchor{hist_.start_sample(s).value_or(hist_.end_sample(s)), (c->tow_count * 6 - 6 + kWeek_s) % kWeek_s,
                        kLnavSymbolPeriod_s};
    return decode_at(s, inverted_);
  }
  ++diag_.tlm_how_misses;
  if (++missed_ <= opt_.max_missed_subframes) return std::nullopt;
  // Sync lost: search again over the symbols still held.
  ++diag_.sync_losses;
  state_ = SyncState::kSearching;
  anchor_.reset();
  candidates_.clear();
  std::optional<LnavFrame> out;
  for (int64_t p = hist_.first(); p + 60 <= hist_.size() && state_ == SyncState::kSearching; ++p) out = search_at(p);
  return out;
}

void LnavFrameSync::process() {
  auto keep = [&](std::optional<LnavFrame> f) {
    if (f) pending_.push_back(std::move(*f));
  };
  if (state_ == SyncState::kSearching) keep(search_at(hist_.size() - 60));
  // A sync found by the re-search over held symbols may leave a whole subframe ready.
  while (state_ == SyncState::kSynced && hist_.size() >= next_start_ + kSubframe) keep(in_sync());
}

std::optional<LnavFrame> LnavFrameSync::push(float soft, int64_t end_sample) {
  hist_.push(soft, end_sample);
  ++diag_.symbols;
  process();
  if (pending_.empty()) return std::nullopt;
  LnavFrame f = std::move(pending_.front());
  pending_.pop_front();
  return f;
}

std::optional<codecs::LnavUtc> lnav_utc(const codecs::LnavSubframe& sf) {
  if (sf.subframe_id != 4 || sf.page_id != 56) return std::nullopt;
  const auto& w = sf.words;  // w[i] = word i+1
  codecs::LnavUtc u;
  u.a1_sps = static_cast<double>(sfield(w[5], 24)) * std::ldexp(1.0, -50);
  const uint64_t a0 = (static_cast<uint64_t>(w[6]) << 8) | field(w[7], 1, 8);
  u.a0_s = static_cast<double>(sfield(a0, 32)) * std::ldexp(1.0, -30);
  u.tot_s = static_cast<int>(field(w[7], 9, 8)) * 4096;
  u.wnt = static_cast<int>(field(w[7], 17, 8));
  u.dt_ls_s = static_cast<int>(sfield(field(w[8], 1, 8), 8));
  u.wn_lsf = static_cast<int>(field(w[8], 9, 8));
  u.dn = static_cast<int>(field(w[8], 17, 8));
  u.dt_lsf_s = static_cast<int>(sfield(field(w[9], 1, 8), 8));
  return u;
}

const std::optional<LnavFrame> LnavDecoder::kNone;

LnavDecoder::LnavDecoder(const LnavDecoderOptions& opt) : opt_(opt), sync_(opt.sync) {}

const std::optional<LnavFrame>& LnavDecoder::last_subframe(int id) const {
  if (id < 1 || id > 5) return kNone;
  return subframes_[static_cast<size_t>(id - 1)];
}

const std::optional<LnavFrame>& LnavDecoder::last_page(int id, int page) const {
  if (id < 4 || id > 5 || page < 1 || page > 25) return kNone;
  return pages_[static_cast<size_t>(id - 4)][static_cast<size_t>(page - 1)];
}

LnavUpdate LnavDecoder::push(float soft, int64_t end_sample) {
  LnavUpdate u;
  u.frame = sync_.push(soft, end_sample);
  if (u.frame) assemble(*u.frame, u);
  return u;
}

namespace {
bool same_words(const std::optional<LnavFrame>& a, const LnavFrame& b) {
  return a && std::equal(a->subframe.words.begin() + 2, a->subframe.words.end(), b.subframe.words.begin() + 2);
}
bool same(const nav::KlobucharCoeffs& a, const nav::KlobucharCoeffs& b) {
  return std::equal(a.alpha, a.alpha + 4, b.alpha) && std::equal(a.beta, a.beta + 4, b.beta);
}
bool same(const codecs::LnavUtc& a, const codecs::LnavUtc& b) {
  return a.a0_s == b.a0_s && a.a1_sps == b.a1_sps && a.tot_s == b.tot_s && a.wnt == b.wnt && a.dt_ls_s == b.dt_ls_s &&
         a.wn_lsf == b.wn_lsf && a.dn == b.dn && a.dt_lsf_s == b.dt_lsf_s;
}
}  // namespace

void LnavDecoder::assemble(const LnavFrame& f, LnavUpdate& u) {
  const int id = f.subframe.subframe_id;
  const auto& w = f.subframe.words;
  const gnss::GpsTime ref = week_ ? gnss::GpsTime::from_week_tow(*week_, f.tow_start_s) : opt_.week_reference;
  auto& slot = subframes_[static_cast<size_t>(id - 1)];
  bool ephemeris_words_changed = id <= 3 && !same_words(slot, f);
  slot = f;
  if (id == 1) week_ = gnss::resolve_week(static_cast<int>(field(w[2], 1, 10)), 1024, ref);
  if (id >= 4) {
    auto& page = pages_[static_cast<size_t>(id - 4)][static_cast<size_t>(*f.page - 1)];
    const bool changed = !same_words(page, f);
    page = f;
    if (auto a = codecs::lnav_almanac(f.subframe); a && changed) {
      almanac_[a->prn] = *a;
      u.almanac = true;
    }
    if (id == 5 && f.subframe.page_id == 51) {
      const gnss::GpsTime t = gnss::GpsTime::from_week_tow(gnss::resolve_week(static_cast<int>(field(w[2], 17, 8)), 256, ref),
                                                           static_cast<double>(field(w[2], 9, 8)) * 4096.0);
      if (!almanac_ref_ || *almanac_ref_ != t) u.almanac = true;
      almanac_ref_ = t;
    }
    if (auto k = codecs::lnav_iono(f.subframe); k && (!iono_ || !same(*iono_, *k))) {
      iono_ = *k;
      u.iono = true;
    }
    if (auto c = lnav_utc(f.subframe)) {
      c->wnt = gnss::resolve_week(c->wnt, 256, ref);
      c->wn_lsf = gnss::resolve_week(c->wn_lsf, 256, ref);
      if (!utc_ || !same(*utc_, *c)) {
        utc_ = *c;
        u.utc = true;
      }
    }
    return;
  }
  if (!subframes_[0] || !subframes_[1] || !subframes_[2]) return;
  if (eph_ && !ephemeris_words_changed) return;
  auto e = codecs::lnav_ephemeris(subframes_[0]->subframe, subframes_[1]->subframe, subframes_[2]->subframe, ref, opt_.prn);
  if (!e) {
    ++diag_.iod_mismatches;
    return;
  }
  if (eph_ && eph_->iode == e->iode && eph_->iodc == e->iodc && eph_->toe == e->toe && eph_->toc == e->toc) return;
  eph_ = *e;
  ++diag_.ephemerides;
  u.ephemeris = true;
}

}  // namespace ldrn::sdr::telemetry
