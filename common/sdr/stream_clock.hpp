#pragma once
// The receiver's time base (CONVENTIONS 3): inside the receiver, time is a sample index of one
// stream and that stream's sample rate; GPS time is a mapping, known approximately from the
// recording's start time (SigMF metadata) and exactly once the receiver has solved its clock.
//
//   nominal:  t(n) = t_start + n / f_s
//   solved:   t(n) = t_ref + (n − n_ref) / (f_s · (1 + d))
//
// where d is the receiver clock's rate error (s/s: positive when the sample clock runs fast, so
// more samples than f_s arrive per GPS second) and (n_ref, t_ref) a sample whose GPS time the
// position-velocity-time solution gave. Fractional indices address instants between samples (a
// code phase). index_at() inverts the mapping. Index differences are exact in double up to 2^53
// samples (about 28 years at 10 Msps).
#include <cstdint>
#include <optional>

#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::sdr {

enum class ClockState { kNominal, kSolved };
const char* to_string(ClockState s);

struct StreamTime {
  gnss::GpsTime t;
  ClockState state = ClockState::kNominal;
};

class StreamClock {
 public:
  // Errors: sample rate not finite and positive.
  static gnss::Result<StreamClock> create(double sample_rate_hz, std::optional<gnss::GpsTime> start_of_sample0);

  double sample_rate_hz() const { return fs_hz_; }
  bool solved() const { return solution_.has_value(); }
  // Seconds of nominal sample time from index a to index b.
  double seconds_between(double a, double b) const { return (b - a) / fs_hz_; }

  // The receiver's clock solution: sample n_ref was at GPS time t_ref; rate error d (|d| < 1e-3,
  // a crystal is within 1e-5; an error otherwise).
  gnss::Status set_solution(double n_ref, const gnss::GpsTime& t_ref, double rate_error_s_per_s);

  // GPS time of (fractional) sample index n: solved when a solution is set, else nominal; nullopt
  // when neither a solution nor a start time is known.
  std::optional<StreamTime> time_of(double n) const;
  // The (fractional) sample index at GPS time t, by the same mapping; nullopt as above.
  std::optional<double> index_at(const gnss::GpsTime& t) const;

 private:
  struct Solution {
    double n_ref;
    gnss::GpsTime t_ref;
    double rate_hz;  // f_s · (1 + d)
  };
  StreamClock(double fs_hz, std::optional<gnss::GpsTime> start) : fs_hz_(fs_hz), start_(start) {}
  double fs_hz_;
  std::optional<gnss::GpsTime> start_;
  std::optional<Solution> solution_;
};

}  // namespace ldrn::sdr
