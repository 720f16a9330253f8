// The robot processes of one `asymtre team run`, in a process group of their own: spawned with
// execv, reaped, and never left behind. A child also dies when this process dies (Linux
// PR_SET_PDEATHSIG), so not even kill -9 of the command leaves robots running.
#pragma once

#include <sys/types.h>
#include <csignal>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace asymtre::experiments {

class ProcessGroup {
 public:
  ProcessGroup() = default;
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  // Kills (SIGKILL) and reaps whatever still runs.
  ~ProcessGroup();

  // Starts `argv[0]` (a path) with `argv` in the group; its stdout goes to /dev/null, its stderr
  // is this process's. Returns its index. Throws std::runtime_error when fork fails.
  std::size_t spawn(const std::vector<std::string>& argv);
  pid_t pgid() const { return pgid_; }
  pid_t pid(std::size_t index) const { return children_.at(index).pid; }
  std::size_t size() const { return children_.size(); }
  std::size_t running() const;

  // Waits until every child has exited, `timeout` real seconds have passed, or `*stop` becomes
  // non-zero (a signal handler's flag; may be null). Returns false on timeout or stop, after
  // killing the group and reaping it. `tick` (optional) is called every poll (about 20 ms)
  // with the real seconds since the call, to act on the children meanwhile.
  bool wait_all(double timeout, const volatile std::sig_atomic_t* stop = nullptr, const std::function<void(double)>& tick = nullptr);
  // SIGKILL to the whole group, then reaps.
  void kill_all();

  // The child's wait status (nullopt while it runs), and it as text ("exit 2", "signal 9").
  std::optional<int> status(std::size_t index) const { return children_.at(index).status; }
  static std::string describe(int status);

 private:
  struct Child {
    pid_t pid = -1;
    std::optional<int> status;
  };
  void reap(bool block);
  pid_t pgid_ = 0;
  std::vector<Child> children_;
};

}  // namespace asymtre::experiments
