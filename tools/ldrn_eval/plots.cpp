#include "tools/ldrn_eval/plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace ldrn::eval {

namespace fs = std::filesystem;
using metrics::EpochState;

namespace {

std::string quote_gp(const std::string& s) {  // gnuplot single-quoted string
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string quote_sh(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string file_stem(std::size_t k, const std::string& label) {
  std::string s = fmt::format("{}_", k);
  for (const char c : label) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
  return s;
}

// Writes sorted values with their empirical CDF (i / n); false if there are none.
bool write_cdf(const fs::path& path, std::vector<double> v, double scale, double floor_value) {
  if (v.empty()) return false;
  std::sort(v.begin(), v.end());
  std::ofstream out(path);
  for (std::size_t i = 0; i < v.size(); ++i)
    out << fmt::format("{:.6g} {:.6f}\n", std::max(v[i] * scale, floor_value),
                       static_cast<double>(i + 1) / static_cast<double>(v.size()));
  return static_cast<bool>(out);
}

std::string plot_list(const std::vector<std::pair<fs::path, std::string>>& series, const std::string& style) {
  std::string s;
  for (const auto& [p, title] : series)
    s += (s.empty() ? "" : ", ") + quote_gp(p.string()) + " using 1:2 " + style + " title " + quote_gp(title);
  return s;
}

}  // namespace

bool gnuplot_available() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

gnss::Status write_plots(const std::string& dir_s, const std::vector<ScoredSolution>& rows) {
  const fs::path dir = fs::absolute(dir_s);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return gnss::Error{dir_s, "cannot create plot directory: " + ec.message()};

  std::vector<std::pair<fs::path, std::string>> h_cdf, v_cdf, gap_cdf;
  std::string gp = "set terminal png size 1000,650\nset grid\nset key bottom right noenhanced\n";
  std::string time_plots;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& r = rows[k];
    const std::string stem = file_stem(k, r.label);
    std::vector<double> h, v;
    std::vector<std::string> by_state(4);  // success, failure, float, other
    const auto t0 = r.score.per_epoch.empty() ? gnss::GpsTime{} : r.score.per_epoch.front().t;
    for (const auto& e : r.score.per_epoch) {
      if (!e.err_enu_m) continue;
      if (metrics::is_fixed(e.state)) {
        h.push_back(std::hypot(e.err_enu_m->x(), e.err_enu_m->y()));
        v.push_back(std::abs(e.err_enu_m->z()));
      }
      const int idx = e.state == EpochState::kSuccess ? 0 : e.state == EpochState::kFailure ? 1
                      : e.state == EpochState::kFloat ? 2 : 3;
      by_state[idx] += fmt::format("{:.3f} {:.6g}\n", e.t - t0, std::max(e.err_enu_m->norm(), 1e-5));
    }
    const fs::path hp = dir / (stem + "_err_h.dat"), vp = dir / (stem + "_err_v.dat");
    if (write_cdf(hp, h, 100.0, 1e-3)) h_cdf.emplace_back(hp, r.label);
    if (write_cdf(vp, v, 100.0, 1e-3)) v_cdf.emplace_back(vp, r.label);
    std::vector<double> gaps;
    if (r.score.epoch_interval_s)
      for (const auto n : r.score.gaps.lengths_epochs) gaps.push_back(static_cast<double>(n) * *r.score.epoch_interval_s);
    const fs::path gpth = dir / (stem + "_gaps.dat");
    if (write_cdf(gpth, gaps, 1.0, 0.0)) gap_cdf.emplace_back(gpth, r.label);

    static const char* kNames[4] = {"fixed, correct", "fixed, wrong", "float", "other"};
    static const char* kColors[4] = {"#2ca02c", "#d62728", "#ff7f0e", "#7f7f7f"};
    std::string series;
    for (int s = 0; s < 4; ++s) {
      if (by_state[s].empty()) continue;
      const fs::path p = dir / fmt::format("{}_time_{}.dat", stem, s);
      std::ofstream out(p);
      out << by_state[s];
      if (!out) return gnss::Error{p.string(), "cannot write plot data"};
      series += (series.empty() ? "" : ", ") + quote_gp(p.string()) +
                fmt::format(" using 1:2 with points pt 7 ps 0.6 lc rgb '{}' title '{}'", kColors[s], kNames[s]);
    }
    if (!series.empty()) {
      time_plots += "set output " + quote_gp((dir / ("error_time_" + stem + ".png")).string()) + "\n";
      time_plots += "set title " + quote_gp("3D error vs time: " + r.label) + " noenhanced\n";
      time_plots += "set xlabel 'time since first epoch (s)'\nset ylabel '3D error (m)'\nset logscale y\n";
      time_plots += "unset logscale x\nset key top right\nplot " + series + "\n";
    }
  }
  if (!h_cdf.empty()) {
    gp += "set output " + quote_gp((dir / "error_cdf.png").string()) + "\n";
    gp += "set multiplot layout 1,2 title 'Fixed-epoch error CDF'\nset logscale x\nset yrange [0:1]\n";
    gp += "set xlabel 'horizontal error (cm)'\nset ylabel 'fraction of fixed epochs'\n";
    gp += "plot " + plot_list(h_cdf, "with steps lw 2") + "\n";
    gp += "set xlabel 'vertical error (cm)'\nplot " + plot_list(v_cdf, "with steps lw 2") + "\n";
    gp += "unset multiplot\nunset logscale x\nset autoscale y\n";
  }
  if (!gap_cdf.empty()) {
    gp += "set output " + quote_gp((dir / "gap_cdf.png").string()) + "\n";
    gp += "set title 'Availability gaps (runs of unfixed epochs)'\nset xlabel 'gap length (s)'\n";
    gp += "set ylabel 'fraction of gaps'\nset yrange [0:1]\nset logscale x\n";
    gp += "plot " + plot_list(gap_cdf, "with steps lw 2") + "\n";
    gp += "unset logscale x\nset autoscale y\n";
  }
  gp += time_plots;
  const fs::path script = dir / "plots.gp";
  {
    std::ofstream out(script);
    out << gp;
    if (!out) return gnss::Error{script.string(), "cannot write gnuplot script"};
  }
  const std::string cmd = "gnuplot " + quote_sh(script.string()) + " 2>" + quote_sh((dir / "gnuplot.log").string());
  if (std::system(cmd.c_str()) != 0)
    return gnss::Error{script.string(), "gnuplot failed; see " + (dir / "gnuplot.log").string()};
  return {};
}

}  // namespace ldrn::eval
