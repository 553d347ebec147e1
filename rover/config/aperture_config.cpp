#include "rover/config/aperture_config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace ldrn::rover {

gnss::Result<rtk::DifferenceTestTable> load_difference_table(const rtk::RtkOptions& opt) {
  rtk::DifferenceTestTable t;
  if (opt.aperture_table_file.empty()) {
    t = rtk::default_difference_table();
  } else {
    std::ifstream f(opt.aperture_table_file);
    if (!f) return gnss::Error{opt.aperture_table_file, "cannot open difference-test table"};
    std::stringstream ss;
    ss << f.rdbuf();
    auto r = rtk::parse_difference_table(ss.str(), opt.aperture_table_file);
    if (!r) return r.error();
    t = std::move(*r);
  }
  if (std::abs(t.target_pf - opt.pf_bar) > 1e-12 * std::max(1.0, opt.pf_bar))
    return gnss::Error{"rtk.pf_bar", "the difference-test table was generated for a failure rate of " +
                                         std::to_string(t.target_pf) + ", not " + std::to_string(opt.pf_bar) +
                                         ": generate one with ldrn_aperture_table --pf and set rtk.aperture_table_file"};
  return t;
}

}  // namespace ldrn::rover
