#include "asymtre/experiments/fault_args.hpp"

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/faults.hpp"
#include "asymtre/experiments/scenario_arg.hpp"

namespace asymtre::experiments {

namespace dist = distributed;

void FaultArgs::add_to(CLI::App& c) {
  c.add_option("--loss", loss, "Uniform message loss per receiver in [0, 1] (= --param loss=P)");
  c.add_option("--burst", burst, "Bursty loss, Gilbert-Elliott per link: P_ENTER_BAD,P_LEAVE_BAD[,LOSS_BAD[,LOSS_GOOD]]");
  c.add_option("--kill", kill,
               "Robot death, repeatable: ROBOT@WHEN[~REVIVE_AFTER]; WHEN is seconds or MOMENT[+SECONDS] with MOMENT one of "
               "before_negotiation, mid_negotiation, after_confirm, during_execution");
  c.add_option("--sensor-fail", sensor_fail, "Sensor failure, repeatable: ROBOT:SENSOR@WHEN");
  c.add_option("--partition", partition,
               "Partition, repeatable: R1,R2,...@AT[-HEAL] (seconds): the robots named are cut off from the rest");
  c.add_option("--spike", spike, "Latency spike, repeatable: AT+DURATION:EXTRA (seconds)");
  c.add_option("--kill-base", kill_base, "Base-station death at WHEN (central methods; others record it as not applicable)");
  c.add_option("--faults", faults_file, "Fault schedule JSON file (the scenario's \"faults\" object form); replaces the scenario's own");
}

void FaultArgs::apply(const core::Scenario& sc, compare::Trial& trial, std::vector<std::string>& params) const {
  dist::FaultSchedule& f = trial.faults;
  if (!faults_file.empty()) {
    const std::string text = read_input_arg(faults_file, "--faults");
    try {
      f = dist::parse_fault_schedule(core::parse_json_text(text), sc, "faults");
    } catch (const core::InputError& e) {
      throw core::InputError("--faults: " + name_source(faults_file, e.what()));
    }
  } else if (sc.faults) {
    f = *sc.faults;  // read and checked with the scenario
  }
  if (!loss.empty()) params.push_back("loss=" + loss);
  if (!burst.empty()) f.burst = dist::parse_burst(burst, "--burst");
  for (const auto& k : kill) f.deaths.push_back(dist::parse_kill(k, sc, "--kill"));
  for (const auto& s : sensor_fail) f.sensor_failures.push_back(dist::parse_sensor_fail(s, sc, "--sensor-fail"));
  for (const auto& p : partition) f.partitions.push_back(dist::parse_partition(p, sc, "--partition"));
  for (const auto& s : spike) f.spikes.push_back(dist::parse_spike(s, "--spike"));
  if (!kill_base.empty()) f.base_death = dist::parse_when(kill_base, "--kill-base");
}

}  // namespace asymtre::experiments
