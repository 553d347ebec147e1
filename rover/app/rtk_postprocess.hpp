#pragma once
// `ldrn_rover rtk`: post-processing from RINEX, like rnx2rtkp. The node wiring: read files,
// run the engine epoch by epoch, write what rover/output writes (.pos, <out>.diag.csv,
// <out>.nmea), the same files `ldrn_rover live` writes from the same epochs.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/observation.hpp"
#include "common/nav/nav_store.hpp"
#include "rover/rtk/engine.hpp"
#include "rover/rtk/options.hpp"

namespace ldrn::rover {

// What the engine was given for one epoch, and what it made of it (PostprocessArgs::on_epoch_context).
struct EpochContext {
  const gnss::ObsEpoch& rover;
  const gnss::ObsEpoch* base;  // nullptr: no base epoch within max_age_s
  const rtk::EpochSolution& solution;
  const nav::NavStore& nav;
  const gnss::Vec3& base_ecef_m;  // the base antenna position the engine differences against
  const rtk::AntennaModels& antennas;
};

struct PostprocessArgs {
  std::string rover_obs, base_obs;
  std::vector<std::string> nav_files;
  std::optional<gnss::Vec3> base_ecef_m;  // else the base header's APPROX POSITION XYZ
  rtk::RtkOptions options;
  std::string config_desc;                // for the .pos header
  std::string out_pos;
  std::string out_diag;                   // "" = <out_pos>.diag.csv
  std::string out_nmea;                   // "" = <out_pos>.nmea
  bool llh = true;                        // .pos as lat/lon/height (RTKLIB llh) or ECEF
  bool progress = true;
  bool quiet = false;
  // Added age of data, s: rover epoch t is processed with the newest base epoch at or before
  // t − added_age_s (still within max_age_s of t), as a live rover receives base data this late
  // (the server's added age, ldrn_server age_of_data_ms; the paper's Table 1 rows 6-9).
  double added_age_s = 0;
  std::function<void(const rtk::EpochSolution&)> on_epoch;  // e.g. to collect residuals
  std::function<void(const EpochContext&)> on_epoch_context;  // the same with the engine's inputs
};

struct PostprocessSummary {
  size_t epochs = 0, fixed = 0, floats = 0, single = 0, none = 0;
  size_t rover_skipped = 0, base_skipped = 0;
  double wall_s = 0;
};

// Returns 0 on success; prints errors to stderr (file:line:field) and returns non-zero.
int run_rtk_postprocess(const PostprocessArgs& a, PostprocessSummary* summary = nullptr);

}  // namespace ldrn::rover
