#pragma once
// rover/output: the one path from an engine epoch result (rtk::EpochSolution) to what the rover
// reports, shared by `ldrn_rover rtk` (post-processing) and `ldrn_rover live` (DDS):
//
//   <out>           RTKLIB .pos record per epoch with a solution (status != none)
//   <out>.diag.csv  one row per epoch, every epoch (diag_csv_header() names the columns)
//   <out>.nmea      one NMEA GGA sentence per .pos record (CR LF)
//   <out>.fixed_dd.csv  every DD integer of every fixed epoch (fixed_dd_csv_rows), for scoring
//                   fixes by the true integers on simulator output (ldrn_eval --fixed-integers)
//
// Reported position: the engine estimates the antenna reference point (ARP); the .pos, NMEA
// and the DDS Solution report the rover's marker, ARP minus the rover's RINEX ANTENNA: DELTA
// H/E/N (rinex::marker_from_arp). Age of data: the engine's (rover time − base epoch time,
// 0 without a usable base). Covariance: written for fixed and float records (a single
// solution has none from the engine). Ratio: q2/q1 for fixed records, capped at 999.9 (the
// .pos column width), 0 otherwise.
//
// No DDS here: the DDS Solution message is built in rover/live from reported_position() and
// the EpochSolution.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "common/gnss/frames.hpp"
#include "common/gnss/result.hpp"
#include "common/solution/pos_file.hpp"
#include "rover/rtk/engine.hpp"

namespace ldrn::rover {

// RTKLIB Q flag of an engine status; nullopt for kNone (no record).
std::optional<solution::Quality> pos_quality(rtk::FixStatus s);
// The marker position of an epoch: s.r_ecef_m (ARP) minus the rover's antenna delta.
gnss::Vec3 reported_position(const rtk::EpochSolution& s, const gnss::Vec3& rover_delta_hen_m);
// The .pos record of an epoch; nullopt when the engine gave no solution.
std::optional<solution::PosRecord> pos_record(const rtk::EpochSolution& s, const gnss::Vec3& rover_delta_hen_m);

// Diagnostics CSV: header line and one row per epoch (each ends in '\n'). Columns:
// gps_week,gps_tow_s,status,n_candidates,n_screened,n_dd,nis_per_dof,nis_threshold,float_trials,
// aperture_trials,ils_dim,q1,q2,mu,pf_ils,reset,float_test_failed,fit_rejected,age_s,
// time_update_failed,wtest_groups_skipped,…,variance_factor_code,variance_factor_phase (the factors
// the variances were scaled by, 1 with variance_factor off),fit_stat (the integer-fit test's statistic of the
// last trial: q1, or the current-epoch fit χ² of a carried trial),carried_confirmed (ambiguity_mode
// = confirmed: 0 for the epoch engine's solution, else the persistent engine's, and the number of
// consecutive confirmations it rests on),excluded,screened — excluded as "sat:freq:stage" and
// screened as "sat:code:reason", space-separated.
std::string diag_csv_header();
std::string diag_csv_row(const rtk::EpochSolution& s);

// Fixed DD integers: header "gps_week,gps_tow_s,sat,ref,band,n_cyc" and one row per DD of a
// fixed epoch ("" for other epochs): sat/ref "G05" (the DD is sat − ref, rover − base), band the
// carrier band digit, n_cyc the integer (rtk::DdResidual::n_fixed_cyc).
std::string fixed_dd_csv_header();
std::string fixed_dd_csv_rows(const rtk::EpochSolution& s);

struct SolutionOutputOptions {
  std::string pos_path;                             // required
  std::string diag_path;                            // "" = <pos_path>.diag.csv
  std::string nmea_path;                            // "" = <pos_path>.nmea
  std::string fixed_dd_path;                        // "" = <pos_path>.fixed_dd.csv
  solution::PosWriteOptions pos_format;             // llh (default) or xyz, time form
  gnss::Vec3 rover_delta_hen_m{0, 0, 0};            // rover RINEX ANTENNA: DELTA H/E/N
};

// Counts of the epochs written, by engine status.
struct OutputCounts {
  size_t epochs = 0, fixed = 0, floats = 0, single = 0, none = 0;
};

class SolutionOutput {
 public:
  // Creates the four files and writes the .pos header and the CSV header.
  // Errors: a file cannot be created ("path: cannot open for writing").
  static gnss::Result<SolutionOutput> open(const SolutionOutputOptions& o, const solution::PosHeaderInfo& header);
  // One epoch: the diagnostics row always, the .pos record and GGA sentence when it has a
  // solution. Returns the record written (nullopt for none). Errors: a write failed.
  gnss::Result<std::optional<solution::PosRecord>> write(const rtk::EpochSolution& s);
  // Flushes everything to disk. Errors: a write failed.
  gnss::Status flush();

  const OutputCounts& counts() const { return counts_; }
  const std::string& pos_path() const { return pos_.path(); }
  const std::string& diag_path() const { return diag_path_; }
  const std::string& nmea_path() const { return nmea_path_; }
  const std::string& fixed_dd_path() const { return fixed_dd_path_; }
  const gnss::Vec3& rover_delta_hen_m() const { return delta_hen_m_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  using File = std::unique_ptr<std::FILE, FileCloser>;
  SolutionOutput(solution::PosWriter pos, File diag, File nmea, File fixed_dd, std::string diag_path,
                 std::string nmea_path, std::string fixed_dd_path, gnss::Vec3 delta)
      : pos_(std::move(pos)), diag_(std::move(diag)), nmea_(std::move(nmea)), fixed_dd_(std::move(fixed_dd)),
        diag_path_(std::move(diag_path)), nmea_path_(std::move(nmea_path)), fixed_dd_path_(std::move(fixed_dd_path)),
        delta_hen_m_(delta) {}

  solution::PosWriter pos_;
  File diag_, nmea_, fixed_dd_;
  std::string diag_path_, nmea_path_, fixed_dd_path_;
  gnss::Vec3 delta_hen_m_;
  OutputCounts counts_;
};

}  // namespace ldrn::rover
