#include "asymtre/experiments/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace asymtre::experiments {

Progress::Progress(std::ostream& err, std::string name, std::size_t total, std::size_t done, std::string unit)
    : err_(err),
      name_(std::move(name)),
      unit_(std::move(unit)),
      total_(total),
      done_(done),
      start_done_(done),
      tty_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::set(std::size_t done, std::size_t total) {
  done_ = done;
  if (total != kSame) total_ = total;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const bool last = done_ >= total_;
  if (!last && since < (tty_ ? 0.2 : 10.0)) return;
  last_ = now;
  const double el = std::chrono::duration<double>(now - start_).count();
  const double rate = el > 0 ? static_cast<double>(done_ - start_done_) / el : 0.0;
  const double eta = rate > 0 && !last ? static_cast<double>(total_ - done_) / rate : 0.0;
  char buf[200];
  if (tty_) {
    const int width = 30;
    const int fill = total_ ? static_cast<int>(width * done_ / total_) : width;
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(width, '.');
    std::snprintf(buf, sizeof buf, "\r%s [%s] %zu/%zu %.1f %s/s ETA %.0f s  ", name_.c_str(), bar.c_str(), done_, total_, rate,
                  unit_.c_str(), eta);
    err_ << buf << (last ? "\n" : "") << std::flush;
  } else {
    std::snprintf(buf, sizeof buf, "%s: %zu/%zu %s (%.1f/s, ETA %.0f s)", name_.c_str(), done_, total_, unit_.c_str(), rate, eta);
    err_ << buf << "\n" << std::flush;
  }
}

}  // namespace asymtre::experiments
