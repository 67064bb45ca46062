// A distributed run of a scenario (docs/dds.md "Coordinator"): the coordinator plays the
// scenario's target script, hands each step's due commands to the agents through a transport,
// gets back every agent's part of the step and writes the same log.csv and summary.json as
// `derg run` (core/scenario/runner.h's writers). The transport is DDS between processes
// (dds_transport.h) or, for tests, the agents in this process (LocalAgents).
#pragma once

#include "core/dds/agent_core.h"
#include "core/dds/swarm_record.h"
#include "core/scenario/scenario.h"
#include "core/scenario/session.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace derg::dds {

class SwarmTransport {
 public:
  virtual ~SwarmTransport() = default;
  // Gives every agent the commands due before step k (each agent applies its own), runs step k
  // on all of them and fills parts (indexed by agent). An error when an agent cannot be reached
  // or its part is missing.
  virtual Error step(std::uint64_t k, std::span<const scenario::TargetCommand> cmds, std::vector<AgentPart>& parts) = 0;
};

// The agents in this process, exchanging by copy: the reference the DDS runs are compared with
// besides `derg run` (tests/dds).
class LocalAgents final : public SwarmTransport {
 public:
  explicit LocalAgents(const sim::SimConfig& cfg);
  Error step(std::uint64_t k, std::span<const scenario::TargetCommand> cmds, std::vector<AgentPart>& parts) override;

 private:
  std::vector<std::unique_ptr<AgentCore>> agents_;
  std::vector<Broadcast> all_;
};

// Whether the scenario can fly over DDS: its vehicles (not the hexrotor, whose six motors the
// wire does not carry) and every command of its script (command_supported). An empty string,
// else a message naming what cannot.
std::string check_script(const scenario::Scenario& sc, bool use_script);

struct SwarmRunOptions {
  std::string out_dir;     // log.csv and summary.json; "" writes nothing
  bool use_script = true;  // the scenario's target script (and take-off)
  // Extra members of summary.json's top-level object (e.g. "\"dds\": {...}"), read after the
  // last step; empty: none.
  std::function<std::string()> extra_json;
  // Until stopped (free-running, docs/dds.md "The GUI as a viewer"): the run goes on past the
  // scenario's duration until `stop` returns true (asked before every step); the outputs are
  // then written as at the end of a run. Empty: the scenario's duration.
  std::function<bool()> stop;
};

// Runs sc's duration (or until opt.stop) through the transport. An error when the script cannot be carried, a step
// fails or an output cannot be written (outputs are then not written).
Error run_swarm(const scenario::Scenario& sc, SwarmTransport& transport, const SwarmRunOptions& opt,
                scenario::RunSummary& out);

}  // namespace derg::dds
