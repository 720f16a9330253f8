// A scenario's typed "world" section (core/world_spec.hpp) as a Scenario member: shared by the
// copies of a scenario (it never changes after it is read) and compared by value. Kept apart from
// world_spec.hpp so that core/model.hpp does not pull in the geometry (Eigen) for every user.
#pragma once

#include <memory>
#include <utility>

namespace asymtre::core {

struct WorldSpec;

class WorldSection {
 public:
  WorldSection() = default;
  explicit WorldSection(std::shared_ptr<const WorldSpec> spec) : spec_(std::move(spec)) {}
  explicit operator bool() const { return spec_ != nullptr; }
  const WorldSpec& operator*() const { return *spec_; }
  const WorldSpec* operator->() const { return spec_.get(); }
  void reset() { spec_.reset(); }
  // By value (world_spec.cpp, where WorldSpec is complete).
  friend bool operator==(const WorldSection& a, const WorldSection& b);

 private:
  std::shared_ptr<const WorldSpec> spec_;
};

}  // namespace asymtre::core
