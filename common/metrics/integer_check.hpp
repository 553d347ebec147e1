#pragma once
// Wrong fixes by the true integers (simulator output): beside the 0.30 m proxy of the scorer,
// a fixed epoch is an INTEGER failure when any of its double differences was fixed to an
// integer other than the true one, however small the position error it caused (a wrong
// integer on a well-conditioned geometry can move the position by only a few cm).
//
// Truth (the simulator's ambiguities.csv, sim/obs/observer.hpp LockEvent): per receiver,
// satellite and band, the undifferenced integer N carried from the epoch of each lock event
// until the next event, with the path state. The true DD integer of (sat − ref) between rover
// and base at t is  (N_rover,sat − N_rover,ref) − (N_base,sat − N_base,ref),  the latest event at
// or before t + tolerance of each of the four. It is unknown (the DD is not judged) when one of
// the four has no event yet or is reflected-only (its carrier holds a half cycle and the excess
// path: no integer is true).
//
// Per fixed scored epoch (Score::per_epoch, state success or failure) the rover's fixed DD
// integers tagged within the tolerance of the epoch are compared with the truth:
//   integer failure  = at least one judged DD wrong;
//   checked          = at least one DD judged; unchecked = fixed but none judged (no rows, or
//                      all unknown): neither a failure nor a success by this test.
// P_F_integer = integer failures / N (N = Score::epochs, the denominator of P_F), and
// integer_failures_within_threshold counts the integer failures the 0.30 m proxy calls successes.
// Pure functions: no I/O (tools/ldrn_eval reads the files).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/time.hpp"
#include "common/metrics/scorer.hpp"

namespace ldrn::metrics {

struct LockRow {  // one lock event of the truth
  std::string receiver;  // "ROVR", "MAST", ...
  gnss::GpsTime t;
  gnss::SatId sat;
  char band = '1';
  std::int64_t n_cyc = 0;
  bool line_of_sight = true;  // false: reflected-only, no true integer
};

struct FixedDdRow {  // one fixed DD of the rover (rover/app/fixed_integers_log.hpp)
  gnss::GpsTime t;
  gnss::SatId sat, ref;
  char band = '1';
  std::int64_t n_cyc = 0;
};

class AmbiguityTruth {
 public:
  explicit AmbiguityTruth(std::vector<LockRow> rows);
  // Undifferenced integer of rx/sat/band at t (see the header comment), nullopt when unknown.
  std::optional<std::int64_t> at(const std::string& rx, const gnss::SatId& sat, char band, const gnss::GpsTime& t,
                                 double tolerance_s) const;
  std::optional<std::int64_t> dd(const std::string& rover, const std::string& base, const gnss::SatId& sat,
                                 const gnss::SatId& ref, char band, const gnss::GpsTime& t, double tolerance_s) const;

 private:
  using Key = std::tuple<std::string, gnss::SatId, char>;
  std::map<Key, std::vector<LockRow>> by_key_;  // each sorted by time
};

struct IntegerScore {
  std::size_t fixed_checked = 0;    // fixed scored epochs with at least one judged DD
  std::size_t fixed_unchecked = 0;  // fixed scored epochs with none
  std::size_t failures = 0;         // fixed epochs with a wrong judged DD
  std::size_t failures_within_threshold = 0;  // of which the 0.30 m proxy calls successes
  std::size_t dd_judged = 0, dd_wrong = 0, dd_unknown = 0;
  std::optional<double> p_f_integer;  // failures / N; nullopt when N = 0
};

IntegerScore score_integers(const Score& score, const std::vector<FixedDdRow>& fixed, const AmbiguityTruth& truth,
                            const std::string& rover_id, const std::string& base_id, double tolerance_s);

}  // namespace ldrn::metrics
