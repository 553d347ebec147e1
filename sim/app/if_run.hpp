#pragma once
// `ldrn_sim run --if`: IF recordings (SigMF) of the rover and the written stations through the IF
// helper's generator (sim/ifgen, generate_if), fed by ScenarioChannelSource. Built only when the
// ldrn_ifgen target exists (LDRN_SIM_HAVE_IFGEN).
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "sim/run/run.hpp"

namespace ldrn::sim {

struct IfRunOptions {
  std::string out_dir;
  double seconds = 10;        // recorded span from the scenario start (bounded by its duration)
  double sample_rate_hz = 5e6;
  bool l2 = true;             // also the L2 band (GPS L2C) when it is simulated
};

gnss::Result<std::vector<ManifestEntry>> run_if(World& w, const IfRunOptions& opt);

}  // namespace ldrn::sim
