#include "rover/rtk/numerics/aperture.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

namespace ldrn::rtk {
namespace {

#include "rover/rtk/numerics/aperture_table_default.inc"

constexpr double kInf = std::numeric_limits<double>::infinity();

// μ of one row at pf (target < pf ≤ bins.back()), linear in log10(pf).
double row_threshold(const DifferenceTestTable& t, const std::vector<double>& row, double pf) {
  const auto& b = t.pf_ils_bins;
  double x0 = std::log10(t.target_pf);
  double y0 = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double x1 = std::log10(b[i]);
    if (pf <= b[i]) {
      if (b[i] <= t.target_pf) return row[i];
      const double lx = std::log10(pf);
      const double w = x1 > x0 ? std::clamp((lx - x0) / (x1 - x0), 0.0, 1.0) : 1.0;
      return y0 + w * (row[i] - y0);
    }
    x0 = x1;
    y0 = row[i];
  }
  return kInf;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const auto pos = line.find(',', start);
    out.push_back(trim(line.substr(start, pos == std::string_view::npos ? pos : pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
}

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> to_int(std::string_view s) {
  int v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

DifferenceTestTable make_default() {
  DifferenceTestTable t;
  t.target_pf = kDefaultTargetPf;
  t.dims.assign(std::begin(kDefaultDims), std::end(kDefaultDims));
  t.pf_ils_bins.assign(std::begin(kDefaultPfBins), std::end(kDefaultPfBins));
  for (const auto& row : kDefaultMu) t.mu.emplace_back(std::begin(row), std::end(row));
  return t;
}

}  // namespace

double difference_threshold(const DifferenceTestTable& t, int dim, double pf_ils_bound) {
  if (dim < 1 || t.dims.empty() || t.pf_ils_bins.empty() || std::isnan(pf_ils_bound)) return kInf;
  if (pf_ils_bound <= t.target_pf) return 0.0;
  if (pf_ils_bound > t.pf_ils_bins.back()) return kInf;
  const auto& d = t.dims;
  if (dim <= d.front()) return row_threshold(t, t.mu.front(), pf_ils_bound);
  if (dim >= d.back()) return row_threshold(t, t.mu.back(), pf_ils_bound);
  const auto hi = static_cast<std::size_t>(std::upper_bound(d.begin(), d.end(), dim) - d.begin());
  const std::size_t lo = hi - 1;
  const double m0 = row_threshold(t, t.mu[lo], pf_ils_bound);
  if (d[lo] == dim) return m0;
  const double m1 = row_threshold(t, t.mu[hi], pf_ils_bound);
  const double w = static_cast<double>(dim - d[lo]) / static_cast<double>(d[hi] - d[lo]);
  return m0 + w * (m1 - m0);
}

gnss::Result<DifferenceTestTable> parse_difference_table(std::string_view text,
                                                         std::string_view source) {
  DifferenceTestTable t;
  bool have_target = false;
  bool have_bins = false;
  int line_no = 0;
  auto err = [&](std::string_view field, std::string what) {
    return gnss::Error{std::string(source) + ":" + std::to_string(line_no) + ":" +
                           std::string(field),
                       std::move(what)};
  };
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto eol = text.find('\n', pos);
    const std::string_view raw =
        text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    pos = eol == std::string_view::npos ? text.size() + 1 : eol + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const auto f = split(line);
    if (f[0] == "target_pf") {
      if (f.size() != 2) return err("target_pf", "expected one value");
      const auto v = to_double(f[1]);
      if (!v || *v <= 0.0 || *v >= 1.0) return err("target_pf", "must be a number in (0, 1)");
      t.target_pf = *v;
      have_target = true;
    } else if (f[0] == "pf_bins") {
      if (f.size() < 2) return err("pf_bins", "expected at least one bin");
      for (std::size_t i = 1; i < f.size(); ++i) {
        const auto v = to_double(f[i]);
        if (!v || *v <= 0.0 || *v >= 1.0) return err("pf_bins", "bin must be a number in (0, 1)");
        if (!t.pf_ils_bins.empty() && *v <= t.pf_ils_bins.back())
          return err("pf_bins", "bins must be strictly increasing");
        t.pf_ils_bins.push_back(*v);
      }
      have_bins = true;
    } else {
      if (!have_bins) return err("dim", "pf_bins must precede the rows");
      const auto dim = to_int(f[0]);
      if (!dim || *dim < 1) return err("dim", "expected a positive integer dimension");
      if (!t.dims.empty() && *dim <= t.dims.back())
        return err("dim", "dimensions must be strictly increasing");
      if (f.size() != t.pf_ils_bins.size() + 1)
        return err("mu", "expected one value per pf bin");
      std::vector<double> row;
      for (std::size_t i = 1; i < f.size(); ++i) {
        const auto v = to_double(f[i]);
        if (!v || *v < 0.0) return err("mu", "must be a finite number >= 0");
        row.push_back(*v);
      }
      t.dims.push_back(*dim);
      t.mu.push_back(std::move(row));
    }
  }
  line_no = 0;
  if (!have_target) return err("target_pf", "missing");
  if (!have_bins) return err("pf_bins", "missing");
  if (t.dims.empty()) return err("dim", "no rows");
  return t;
}

std::string format_difference_table(const DifferenceTestTable& t,
                                    std::string_view header_comment) {
  std::string out;
  if (!header_comment.empty()) {
    std::size_t pos = 0;
    while (pos < header_comment.size()) {
      const auto eol = header_comment.find('\n', pos);
      out += "# ";
      out += header_comment.substr(pos, eol == std::string_view::npos ? eol : eol - pos);
      out += '\n';
      if (eol == std::string_view::npos) break;
      pos = eol + 1;
    }
  }
  char buf[64];
  auto num = [&](double v) {  // shortest representation that round-trips exactly
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  };
  // Appended piecewise: GCC 12 at -O2/-O3 reports a false -Wrestrict on `out += "," + num(v)`.
  out += "target_pf,";
  out += num(t.target_pf);
  out += "\npf_bins";
  for (double b : t.pf_ils_bins) {
    out += ',';
    out += num(b);
  }
  out += '\n';
  for (std::size_t i = 0; i < t.dims.size(); ++i) {
    out += std::to_string(t.dims[i]);
    for (double v : t.mu[i]) {
      out += ',';
      out += num(v);
    }
    out += '\n';
  }
  return out;
}

const DifferenceTestTable& default_difference_table() {
  static const DifferenceTestTable table = make_default();
  return table;
}

DefaultTableProvenance default_difference_table_provenance() {
  return {kDefaultSeed, kDefaultGeometries, kDefaultSamplesPerGeometry, kDefaultConfidenceZ};
}

}  // namespace ldrn::rtk
