// The faults of a schedule that wait for a protocol moment of their robot (FaultSchedule's
// When with a moment), and the first time each robot marked each moment. Every host applies
// the schedule through one of these, so a fault strikes at a moment alike on every runtime.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "asymtre/distributed/runtime.hpp"

namespace asymtre::distributed {

class MomentTriggers {
 public:
  // Hands `fire` to the host to run `delay` ticks from now, in an event of its own.
  using Later = std::function<void(Time delay, std::function<void()> fire)>;

  void resize(std::size_t robots);  // forgets every trigger and mark
  // `immediate`: with a zero delay it may run inside the marking agent's callback (it calls no
  // agent code, e.g. a death); otherwise it waits for the current event to end.
  void add(RobotId robot, Moment moment, double delay, std::function<void()> fire, bool immediate);
  // `robot` marks `moment` at `now`: the first mark is recorded and strikes what waited for it.
  void mark(RobotId robot, Moment moment, Time now, const Later& later);
  // The first mark's time (kForever: never, or not a robot of the table).
  Time marked_at(RobotId robot, Moment moment) const;
  // One line per trigger whose moment never came.
  std::vector<std::string> not_applied() const;

 private:
  struct Trigger {
    Moment moment;
    double delay;
    std::function<void()> fire;
    bool immediate;
  };
  std::vector<std::vector<Trigger>> waiting_;  // per robot
  std::vector<std::array<Time, kMoments>> marked_;
};

}  // namespace asymtre::distributed
