#include "vfsim/world/progress.hpp"

#include <algorithm>
#include <cstdio>

namespace vfsim::world {

namespace {
std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, s < 10 ? "%.2f s" : "%.1f s", s);
  return b;
}
}  // namespace

Progress::Progress(std::ostream& out, std::string command, bool live, bool enabled)
    : out_(out), command_(std::move(command)), live_(live), enabled_(enabled),
      start_(std::chrono::steady_clock::now()), phase_start_(start_) {}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::end_phase() {
  if (phase_.empty()) return;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - phase_start_).count();
  phase_times_.emplace_back(phase_, s);
  if (enabled_ && live_ && total_ > 0) out_ << "\n" << std::flush;
  phase_.clear();
}

void Progress::phase(const std::string& name, int total) {
  std::lock_guard<std::mutex> lock(mutex_);
  end_phase();
  phase_ = name;
  total_ = total;
  finished_ = 0;
  phase_start_ = std::chrono::steady_clock::now();
  last_line_s_ = -1e9;
}

void Progress::done(const std::string& item, double wall_s, const std::string& note) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int d = ++finished_;
  if (!enabled_) return;
  const std::string count = "[" + std::to_string(d) + "/" + std::to_string(total_) + "]";
  if (live_) {
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? std::min(kWidth, d * kWidth / total_) : kWidth;
    std::string last = item + " " + seconds(wall_s);
    if (last.size() > 40) last = last.substr(0, 40);
    out_ << "\r" << command_ << ": " << phase_ << " [" << std::string(static_cast<std::size_t>(filled), '#')
         << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] " << d << "/" << total_ << "  "
         << last << std::string(40 - last.size(), ' ') << std::flush;
    return;
  }
  const double now = elapsed_s();
  if (d != total_ && now - last_line_s_ < min_line_interval_s_) return;
  last_line_s_ = now;
  out_ << command_ << ": " << phase_ << " " << count << " " << item << " " << seconds(wall_s)
       << (note.empty() ? "" : " (" + note + ")") << "\n"
       << std::flush;
}

void Progress::finish(const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  end_phase();
  if (!enabled_) return;
  out_ << command_ << ": " << what << " in " << seconds(elapsed_s());
  if (!phase_times_.empty()) {
    out_ << " (";
    for (std::size_t i = 0; i < phase_times_.size(); ++i)
      out_ << (i ? ", " : "") << phase_times_[i].first << " " << seconds(phase_times_[i].second);
    out_ << ")";
  }
  out_ << "\n" << std::flush;
}

}  // namespace vfsim::world
