#include "asymtre/experiments/process_group.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace asymtre::experiments {

ProcessGroup::~ProcessGroup() { kill_all(); }

std::size_t ProcessGroup::spawn(const std::vector<std::string>& argv) {
  if (argv.empty()) throw std::invalid_argument("ProcessGroup::spawn: empty argv");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t group = pgid_;
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Only async-signal-safe calls until exec.
    setpgid(0, group);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, STDOUT_FILENO);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    execv(args[0], args.data());
    _exit(127);
  }
  // Also here, so the group exists before the next fork or a kill, whoever runs first.
  setpgid(pid, group == 0 ? pid : group);
  if (pgid_ == 0) pgid_ = pid;
  children_.push_back({pid, std::nullopt});
  return children_.size() - 1;
}

std::size_t ProcessGroup::running() const {
  std::size_t n = 0;
  for (const Child& c : children_) n += c.status ? 0 : 1;
  return n;
}

void ProcessGroup::reap(bool block) {
  for (Child& c : children_) {
    if (c.status) continue;
    int st = 0;
    pid_t got;
    do {
      got = waitpid(c.pid, &st, block ? 0 : WNOHANG);
    } while (got < 0 && errno == EINTR);
    if (got == c.pid) c.status = st;
    if (got < 0) c.status = -1;  // not our child any more (cannot happen): do not wait forever
  }
}

bool ProcessGroup::wait_all(double timeout, const volatile std::sig_atomic_t* stop, const std::function<void(double)>& tick) {
  const auto begin = std::chrono::steady_clock::now();
  const auto end = begin + std::chrono::duration<double>(timeout);
  while (true) {
    if (tick) tick(std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
    reap(false);
    if (running() == 0) return true;
    if ((stop && *stop) || std::chrono::steady_clock::now() >= end) {
      kill_all();
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void ProcessGroup::kill_all() {
  if (pgid_ > 0 && running() > 0) ::kill(-pgid_, SIGKILL);
  reap(true);
}

std::string ProcessGroup::describe(int status) {
  if (status < 0) return "lost";
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace asymtre::experiments
