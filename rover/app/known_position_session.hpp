#pragma once
// The command-line part shared by the `ldrn_rover` commands that run the engine over a session
// whose rover antenna position is known (calibrate-noise, consistency): the input files, the
// known rover position and an optional base position (ECEF X,Y,Z in metres, or LAT,LON,H in
// degrees and ellipsoidal metres), the engine options (--profile, --config, --set) and the output
// prefix. Each command adds its own options and its own per-epoch work.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/gnss/frames.hpp"
#include "rover/app/rtk_postprocess.hpp"

namespace ldrn::rover {

struct KnownPositionSession {
  PostprocessArgs pp;
  std::string rover_ecef, rover_llh, base_ecef, base_llh, config, profile, out;
  std::vector<std::string> sets;
};

// Registers --rover, --base, --nav, --base-ecef|--base-llh, --rover-ecef|--rover-llh, --config,
// --set and --profile on cmd, bound to s (which must outlive the parse).
void add_known_position_options(CLI::App& cmd, KnownPositionSession& s);

// Resolves the engine options (the profile first, then s.sets, then extra_sets), the base
// position and the known rover position into s.pp (quiet, no progress, .pos to <out>.pos).
// Returns the known rover position (ECEF, m), or an error naming the option that is wrong.
gnss::Result<gnss::Vec3> prepare_known_position_session(KnownPositionSession& s, const std::string& command,
                                                        const std::vector<std::string>& extra_sets = {});

}  // namespace ldrn::rover
