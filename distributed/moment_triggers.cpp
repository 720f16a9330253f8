#include "asymtre/distributed/moment_triggers.hpp"

#include "asymtre/distributed/faults.hpp"

namespace asymtre::distributed {

void MomentTriggers::resize(std::size_t robots) {
  waiting_.assign(robots, {});
  marked_.assign(robots, {kForever, kForever, kForever, kForever});
}

void MomentTriggers::add(RobotId robot, Moment moment, double delay, std::function<void()> fire, bool immediate) {
  waiting_.at(static_cast<std::size_t>(robot)).push_back({moment, delay, std::move(fire), immediate});
}

void MomentTriggers::mark(RobotId robot, Moment moment, Time now, const Later& later) {
  Time& first = marked_.at(static_cast<std::size_t>(robot))[static_cast<std::size_t>(moment)];
  if (first != kForever) return;
  first = now;
  auto& list = waiting_[static_cast<std::size_t>(robot)];
  for (auto it = list.begin(); it != list.end();) {
    if (it->moment != moment) {
      ++it;
      continue;
    }
    // A zero-delay death strikes right away: the robot dies right after the step it marked
    // (what it sends later in the same callback is not sent). Anything that calls back into an
    // agent (a sensor failure) waits for the current event to end instead: an agent is never
    // re-entered from inside its own callback (the soak found a confirmation step overtaken
    // by a sensor failure that struck from within it).
    if (it->delay == 0.0 && it->immediate) it->fire();
    else later(seconds(it->delay), std::move(it->fire));
    it = list.erase(it);
  }
}

Time MomentTriggers::marked_at(RobotId robot, Moment moment) const {
  if (robot < 0 || static_cast<std::size_t>(robot) >= marked_.size()) return kForever;
  return marked_[static_cast<std::size_t>(robot)][static_cast<std::size_t>(moment)];
}

std::vector<std::string> MomentTriggers::not_applied() const {
  std::vector<std::string> out;
  for (std::size_t r = 0; r < waiting_.size(); ++r)
    for (const Trigger& t : waiting_[r])
      out.push_back("robot " + std::to_string(r) + ": fault at " + std::string(moment_name(t.moment)) +
                    " not applied: the robot never reached that moment");
  return out;
}

}  // namespace asymtre::distributed
