// A scenario prepared for solving: utilities (Eq. 2), potential solutions (Eq. 1) and the
// services providers can offer (DESIGN §2 "Providing information"). Every method reads these
// tables; none recomputes them.
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "asymtre/core/model.hpp"

namespace asymtre::core {

// An item a robot receives: `info` at the receiver, arriving as `sent` from the provider, via CS.
struct ReceivedItem {
  InfoId info = -1;
  InfoId sent = -1;
  SchemaId via = -1;
  friend auto operator<=>(const ReceivedItem&, const ReceivedItem&) = default;
};

struct PotentialSolution {
  std::vector<SchemaId> activate;   // PS and MS activations, sorted
  std::vector<int> receive;         // indices into Problem::items(), sorted
  std::uint64_t info_mask = 0;      // every information type the solution makes available
  std::uint64_t reusable_mask = 0;  // the non-relational part of info_mask
  bool local() const { return receive.empty(); }
  friend bool operator==(const PotentialSolution&, const PotentialSolution&) = default;
};

// What a provider dedicates to one receiver for one item (the CS included) and its utility.
struct Service {
  std::vector<SchemaId> dedicated;  // sorted
  double utility = 0.0;
};

class Problem {
 public:
  // The enumeration stops (std::invalid_argument naming the robot type) rather than build more
  // than this many candidate derivations for one information type or one robot type's task.
  static constexpr std::size_t kMaxDerivations = 4096;

  // `c_max`: Eq. 2's normaliser when given (a robot that knows only itself is programmed with
  // the team's value); default: the largest cost of any schema on any robot of the scenario.
  explicit Problem(Scenario scenario, std::optional<double> c_max = std::nullopt);

  const Scenario& scenario() const { return scenario_; }
  int size() const { return static_cast<int>(scenario_.team.size()); }
  double c_max() const { return c_max_; }

  // Eq. 2 for schema s on robot r, with r's overrides.
  double utility(RobotIdx r, SchemaId s) const;

  // Every item any robot of the scenario could receive, in a fixed order.
  const std::vector<ReceivedItem>& items() const { return items_; }
  int find_item(const ReceivedItem& item) const;  // -1 when absent

  // Potential solutions of robot r, shared by robots of one type, in a canonical order: fewer
  // received items first, then (activate, receive) lexicographically.
  const std::vector<PotentialSolution>& potential(RobotIdx r) const;
  // Sum of U over the solution's own activations on r.
  double local_utility(RobotIdx r, int solution) const;
  bool self_sufficient(RobotIdx r) const;
  // Index of r's best local solution, or -1 when r is not self-sufficient.
  int best_local(RobotIdx r) const;

  // Robots of one class are interchangeable: same type and same effective overrides.
  int robot_class(RobotIdx r) const { return class_of_[static_cast<std::size_t>(r)]; }
  int class_count() const { return static_cast<int>(class_rep_.size()); }
  RobotIdx class_representative(int c) const { return class_rep_[static_cast<std::size_t>(c)]; }  // lowest index
  int class_size(int c) const { return class_size_[static_cast<std::size_t>(c)]; }

  // Whether robot r can run the CS of `item` (a transfer needs it on both robots).
  bool can_run(RobotIdx r, SchemaId s) const;

  // The service provider p offers for `item`, given p's own chosen solution (-1: p has none).
  // nullopt when p cannot produce the item. Cached per robot class.
  const std::optional<Service>& service(RobotIdx p, int own_solution, int item) const;
  // The same for an arbitrary set of non-relational information p already has.
  std::optional<Service> service_for(RobotIdx p, std::uint64_t reusable, int item) const;

 private:
  void build_items();
  void build_potential();
  void build_classes();
  void build_services();

  Scenario scenario_;
  double c_max_ = 0.0;
  std::vector<std::vector<double>> utility_;  // [robot][schema]
  std::vector<std::vector<char>> can_run_;    // [robot][schema]
  std::vector<ReceivedItem> items_;
  std::vector<std::vector<PotentialSolution>> potential_by_type_;
  std::vector<std::vector<double>> local_utility_;  // [robot][solution]
  std::vector<int> best_local_;                     // [robot]
  std::vector<int> class_of_;
  std::vector<RobotIdx> class_rep_;
  std::vector<int> class_size_;
  // [class][own_solution + 1][item]
  std::vector<std::vector<std::vector<std::optional<Service>>>> services_;
};

}  // namespace asymtre::core
