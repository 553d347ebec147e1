#pragma once
// When a paced receiver (ldrn_receiver --realtime) sheds work, and when it takes it back.
//
// Input, after every processed block: the backlog lag_s = now - due time of the newest sample
// pushed (how far the receiver is behind a front end delivering at the sample rate; 0 to a few
// ms when it keeps up), the busy fraction (1 - the share of the last second spent waiting for
// the source: 1 = it never caught up) and the number of channels it runs.
// A backlog with idle time in between is scheduling (another process on the core), which no
// channel shed would cure; channels are shed only when the receiver is also never idle. Output: sdr::Shedding, in the order
// of sdr::Shedding (receiver.hpp):
//   lag > pause_lag_s                        -> acquisition searches paused, until lag <
//                                               resume_lag_s (searches run in the slack only: a
//                                               4 ms search never piles onto a backlog);
//   lag > cap_lag_s and busy > cap_busy,
//     still, every cap_step_s                -> channel cap one below the channels running, down
//                                               to min_channels (lowest C/N0 released first;
//                                               never with min_channels or fewer running);
//   lag < recover_lag_s for recover_hold_s   -> cap + 1 (a cap at max_channels is lifted).
// Counters say what was shed and for how long. Pure: time comes in as numbers.
#include <cstdint>
#include <optional>

#include "common/sdr/receiver/receiver.hpp"

namespace ldrn::receiver_app {

struct LoadSheddingOptions {
  double pause_lag_s = 0.005;
  double resume_lag_s = 0.002;
  double cap_lag_s = 0.1;
  double cap_step_s = 0.5;
  double cap_busy = 0.9;
  int min_channels = 4;
  int max_channels = 12;  // the configured channels per band
  double recover_lag_s = 0.02;
  double recover_hold_s = 5.0;
};

struct LoadSheddingStats {
  int64_t pause_events = 0;     // times searches were paused
  double searches_paused_s = 0; // time of the pauses already ended
  int64_t cap_steps = 0;        // times the channel cap was lowered
  std::optional<int> lowest_cap;
  double max_lag_s = 0;
};

class LoadShedder {
 public:
  explicit LoadShedder(const LoadSheddingOptions& opt) : opt_(opt) {}
  // now_s: a steady clock, s; channels: channels running now. Returns the shedding to apply.
  sdr::Shedding update(double now_s, double lag_s, double busy, int channels);
  const sdr::Shedding& current() const { return cur_; }
  const LoadSheddingStats& stats() const { return stats_; }
  // Total time searches were paused, including a pause still running at now_s.
  double searches_paused_s(double now_s) const;

 private:
  LoadSheddingOptions opt_;
  sdr::Shedding cur_;
  LoadSheddingStats stats_;
  std::optional<double> last_step_s_;   // last time the cap was lowered
  std::optional<double> calm_since_s_;  // lag below recover_lag_s since
  std::optional<double> paused_since_s_;
};

}  // namespace ldrn::receiver_app
