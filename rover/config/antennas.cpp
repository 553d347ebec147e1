#include "rover/config/antennas.hpp"

#include "common/antex/antex.hpp"
#include "common/antex/elevation_pcv.hpp"
#include "common/gnss/frames.hpp"

namespace ldrn::rover {

gnss::Result<AntennaSetup> load_antenna_models(const rtk::RtkOptions& opt, const std::string& header_type) {
  AntennaSetup out;
  if (!opt.antenna_calibration) {
    out.notes.push_back("antenna calibration off");
    return out;
  }
  if (!opt.antex_file.empty()) {
    auto atx = antex::read_antex(opt.antex_file);
    if (!atx) return atx.error();
    const std::string type = opt.base_antenna_type.empty() ? header_type : opt.base_antenna_type;
    const auto lk = atx->lookup(type);
    if (!lk.antenna) {
      out.notes.push_back("base antenna '" + type + "' not in " + opt.antex_file + ": no base PCO/PCV applied");
    } else {
      auto ant = std::make_shared<antex::Antenna>(*lk.antenna);
      out.notes.push_back("base antenna " + ant->type + " " + ant->radome + " from " + opt.antex_file +
                          (lk.radome_fallback ? " (radome NONE used)" : ""));
      out.models.base = [ant](const gnss::Signal& sig, double el, double az) {
        const auto p = antex::find_pattern(*ant, sig);
        if (!p.pattern) return 0.0;
        return antex::los_correction_m(*p.pattern, gnss::AzEl{az, el});
      };
    }
  }
  if (!opt.rover_pcv_file.empty()) {
    auto pcv = antex::read_elevation_pcv_csv(opt.rover_pcv_file);
    if (!pcv) return pcv.error();
    auto table = std::make_shared<std::map<char, antex::ElevationPcv>>(std::move(*pcv));
    out.notes.push_back("rover elevation PCV from " + opt.rover_pcv_file);
    out.models.rover = [table](const gnss::Signal& sig, double el, double) {
      const auto it = table->find(sig.band);
      return it == table->end() ? 0.0 : it->second.at(el);
    };
  }
  return out;
}

}  // namespace ldrn::rover
