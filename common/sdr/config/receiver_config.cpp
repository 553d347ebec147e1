#include "common/sdr/config/receiver_config.hpp"

namespace ldrn::sdr {

namespace {

void load_channel(config::Table t, sdr::ChannelOptions& c) {
  t.get("accumulation_s", c.accumulation_s, 1e-3, 0.1);
  t.get("pll_bw_hz", c.pll_bw_hz, 0.0, 50.0);
  t.get("dll_bw_hz", c.dll_bw_hz, 0.0, 10.0);
  t.get("dll_transient1_bw_hz", c.dll_transient1_bw_hz, 0.0, 10.0);
  t.get("dll_transient1_s", c.dll_transient1_s, 0.0, 600.0);
  t.get("dll_transient2_bw_hz", c.dll_transient2_bw_hz, 0.0, 10.0);
  t.get("dll_transient2_s", c.dll_transient2_s, 0.0, 600.0);
  t.get("dll_noncoherent_bw_hz", c.dll_noncoherent_bw_hz, 0.0, 10.0);
  t.get("pullin_pll_bw_hz", c.pullin_pll_bw_hz, 0.0, 100.0);
  t.get("pullin_fll_bw_hz", c.pullin_fll_bw_hz, 0.0, 100.0);
  t.get("pullin_dll_bw_hz", c.pullin_dll_bw_hz, 0.0, 20.0);
  t.get("pullin_min_s", c.pullin_min_s, 0.0, 60.0);
  t.get("pullin_max_s", c.pullin_max_s, 0.01, 600.0);
  t.get("lock_intervals", c.lock_intervals, 1, 1000);
  t.get("coherent_lock_min", c.coherent_lock_min, -1.0, 1.0);
  t.get("loss_cn0_dbhz", c.loss_cn0_dbhz, 0.0, 60.0);
  t.get("loss_lock_min", c.loss_lock_min, -1.0, 1.0);
  t.get("loss_after_s", c.loss_after_s, 0.0, 600.0);
  t.get("early_late_spacing_chips", c.early_late_spacing_chips, 0.05, 2.0);
  t.get("boc_spacing_chips", c.boc_spacing_chips, 0.05, 0.6);
  t.finish();
}

void load_acquisition(config::Table t, sdr::AcquisitionPolicy& a) {
  t.get("threshold", a.threshold, 1.0, 1000.0);
  t.get("doppler_max_hz", a.doppler_max_hz, 100.0, 50000.0);
  t.get("doppler_step_hz", a.doppler_step_hz, 10.0, 2000.0);
  t.get("noncoherent", a.noncoherent, 1, 1000);
  t.get("retry_s", a.retry_s, 0.0, 3600.0);
  t.get("assisted_window_hz", a.assisted_window_hz, 10.0, 50000.0);
  t.get("searches_per_block", a.searches_per_block, 1, 1000);
  t.finish();
}

// Data wipeoff (WipeoffOptions in receiver.hpp): the paper's "bit prediction" switch of Table 1.
void load_wipeoff(config::Table t, sdr::WipeoffOptions& w) {
  t.get("enabled", w.enabled);
  t.get("sbas_lag_s", w.sbas_lag_s, 0.0, 0.499);
  t.get("own_decisions", w.own_decisions);
  t.get("contradiction_sigma", w.contradiction_sigma, 0.5, 20.0);
  t.finish();
}

}  // namespace

gnss::Status load_receiver_options(config::Table root, sdr::ReceiverOptions& opt) {
  root.get("channels", opt.max_channels_per_band, 1, 256);
  root.get("epoch_interval_s", opt.epoch_interval_s, 0.01, 60.0);
  if (root.has("signals")) {
    std::vector<std::string> names;
    root.get("signals", names);
    std::vector<gnss::Signal> sigs;
    for (const auto& n : names) {
      const auto sys = n.size() == 3 ? gnss::system_from_rinex_char(n[0]) : std::nullopt;
      if (!sys) {
        root.fail("signals", "'" + n + "' is not a RINEX system letter + signal code (e.g. G1C, E1X, S1C, G2X)");
        break;
      }
      sigs.push_back(gnss::Signal{*sys, n[1], n[2]});
    }
    if (names.empty()) root.fail("signals", "no signal named");
    opt.signals = sigs;
  }
  if (root.has("sbas_prns")) {
    root.get("sbas_prns", opt.sbas_prns);
    for (int p : opt.sbas_prns)
      if (p < 120 || p > 158) root.fail("sbas_prns", "PRN " + std::to_string(p) + " is not an SBAS PRN (120-158)");
  }
  load_channel(root.sub("channel"), opt.channel);
  load_acquisition(root.sub("acquisition"), opt.acquisition);
  load_wipeoff(root.sub("wipeoff"), opt.wipeoff);
  root.finish();
  return root.status();
}

gnss::Result<sdr::ReceiverOptions> receiver_options(const std::string& config_path, const std::vector<std::string>& sets) {
  sdr::ReceiverOptions opt;
  if (!config_path.empty()) {
    auto text = config::Table::read_file(config_path);
    if (!text) return text.error();
    if (auto st = load_receiver_options(config::Table::parse(*text, config_path), opt); !st.ok()) return st.error();
  }
  std::string doc;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) return gnss::Error{"--set " + s, "expected key=value"};
    doc += s.substr(0, eq) + " = " + s.substr(eq + 1) + "\n";
  }
  if (!doc.empty())
    if (auto st = load_receiver_options(config::Table::parse(doc, "--set"), opt); !st.ok()) return st.error();
  return opt;
}

}  // namespace ldrn::sdr
