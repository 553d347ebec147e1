#include "common/source/paced_source.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>
#include <thread>

namespace ldrn::source {

namespace {
using Clock = std::chrono::system_clock;

double unix_now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }
}  // namespace

PacedSource::PacedSource(std::unique_ptr<ObservationSource> inner, PacingOptions opt, const std::atomic<bool>* stop)
    : inner_(std::move(inner)), opt_(std::move(opt)), stop_(stop) {}

gnss::Status PacedSource::begin_timeline(const gnss::GpsTime& first) {
  if (!opt_.ready_file.empty()) {
    std::ofstream f(opt_.ready_file);
    f << first.to_string() << ' ' << fmt::format("{:.3f}", unix_now_s()) << '\n';
    if (!f) return gnss::Error{opt_.ready_file, "cannot write the ready file"};
  }
  double wall_s = unix_now_s();
  if (opt_.sync_wall_s) {
    wall_s = *opt_.sync_wall_s;
  } else if (!opt_.sync_wall_file.empty()) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(opt_.sync_wait_timeout_s));
    for (;;) {
      if (stop_ && stop_->load()) return gnss::Error{opt_.sync_wall_file, "stopped while waiting for the sync file"};
      std::ifstream f(opt_.sync_wall_file);
      std::string text;
      if (f && std::getline(f, text) && !text.empty()) {
        std::istringstream in(text);
        double v = 0, speed = 0;
        std::string rest;
        if (!(in >> v) || !(v > 0))
          return gnss::Error{opt_.sync_wall_file + ":1", "\"" + text + "\": expected a UNIX time in seconds [and a speed]"};
        if (in >> speed) {
          if (!(speed > 0) || speed > 1000 || (in >> rest))
            return gnss::Error{opt_.sync_wall_file + ":1", "\"" + text + "\": the speed must be in (0, 1000], nothing after it"};
          opt_.speed = speed;
        } else if (!in.eof()) {
          return gnss::Error{opt_.sync_wall_file + ":1", "\"" + text + "\": expected a UNIX time in seconds [and a speed]"};
        }
        wall_s = v;
        break;
      }
      if (Clock::now() > deadline)
        return gnss::Error{opt_.sync_wall_file, fmt::format("not written within {} s", opt_.sync_wait_timeout_s)};
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  clock_ = gnss::ReplayClock{opt_.start.value_or(first), gnss::wall_from_unix_s(wall_s), opt_.speed};
  return {};
}

gnss::Result<std::optional<SourceEpoch>> PacedSource::next() {
  if (!opt_.active()) return inner_->next();
  for (;;) {
    auto r = inner_->next();
    if (!r || !*r) return r;
    SourceEpoch& se = **r;
    if (opt_.start && se.epoch.time < *opt_.start - 1e-6) {
      ++stats_.warmup_epochs;
      continue;
    }
    if (!clock_) {
      if (auto st = begin_timeline(se.epoch.time); !st) return st.error();
      stats_.first_time = se.epoch.time;
    }
    se.due_wall = clock_->wall_at(se.epoch.time + formation_lag_s_);
    const auto now = Clock::now();
    if (now > se.due_wall) {
      ++stats_.late_epochs;
      stats_.max_late_s = std::max(stats_.max_late_s, std::chrono::duration<double>(now - se.due_wall).count());
    }
    ++stats_.paced_epochs;
    return r;
  }
}

std::vector<std::string> PacedSource::summary_lines(size_t symbol_streams_published) const {
  auto v = inner_->summary_lines(symbol_streams_published);
  if (opt_.active())
    v.push_back(fmt::format("paced at {}x from {}: {} warm-up epochs not published, {} paced, {} formed after their due "
                            "time (at most {:.3f} s late)",
                            opt_.speed, stats_.first_time ? stats_.first_time->to_string() : std::string("(none)"),
                            stats_.warmup_epochs, stats_.paced_epochs, stats_.late_epochs, stats_.max_late_s));
  return v;
}

std::string PacedSource::describe() const {
  if (!opt_.active()) return inner_->describe();
  std::string s = inner_->describe() + fmt::format(", published at {}x", opt_.speed);
  if (opt_.start) s += " from " + opt_.start->to_string();
  if (opt_.sync_wall_s) s += fmt::format(" (due at UNIX {:.3f})", *opt_.sync_wall_s);
  if (!opt_.sync_wall_file.empty()) s += " (start time from " + opt_.sync_wall_file + ")";
  return s;
}

}  // namespace ldrn::source
