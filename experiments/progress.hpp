// A progress line on stderr for long commands (experiment, soak, reproduce): a bar redrawn at
// most every 0.2 s on a terminal, a plain line at most every 10 s otherwise (logs, CI), and
// always the last one. Only stderr: results never depend on it.
#pragma once

#include <chrono>
#include <cstddef>
#include <ostream>
#include <string>

namespace asymtre::experiments {

class Progress {
 public:
  // `done` of `total` are already done (a resumed run); `unit` names what is counted.
  Progress(std::ostream& err, std::string name, std::size_t total, std::size_t done = 0, std::string unit = "trials");
  static constexpr std::size_t kSame = static_cast<std::size_t>(-1);
  void tick() { set(done_ + 1); }
  // `total` changes the total (a run stopped early by its budget ends at what ran).
  void set(std::size_t done, std::size_t total = kSame);

 private:
  std::ostream& err_;
  std::string name_, unit_;
  std::size_t total_, done_, start_done_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace asymtre::experiments
