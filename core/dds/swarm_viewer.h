// The data side of `derg gui --dds` (docs/dds.md "The GUI as a viewer"): a participant that
// listens to a running swarm's topics and publishes operator targets, without a window. It reads
// every agent's state (derg_agent_state) and broadcast (derg_exchange: the sphere or tube), best
// effort so that a slow or vanished viewer never holds a writer back, and writes targets on
// derg_target, which free-running agents read (docs/dds.md "Topics and QoS"). It is not part of
// the swarm: the swarm neither waits for it nor notices when it goes.
#pragma once

#include "core/dds/dds_transport.h"
#include "core/scenario/scenario.h"
#include "core/sim/step_record.h"

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace derg::dds {

// Seconds without a state after which the viewer reports an agent lost (docs/dds.md).
inline constexpr double kDefaultStaleAfter = 0.5;

struct ViewerOptions {
  int domain = kDefaultDomain;
  std::uint64_t run = 0;                    // run id to follow; 0: the run of the first valid state heard
  double stale_after = kDefaultStaleAfter;  // s without a state: the agent is lost, (0, 3600]
};

// What the viewer knows of one agent.
struct ViewedAgent {
  bool heard = false;                                    // a state of this agent has arrived
  bool lost = false;                                     // heard, but no state for longer than stale_after
  double age = std::numeric_limits<double>::infinity();  // s since its newest state arrived
  std::uint64_t step = 0;                                // step of its newest state
  std::uint64_t states = 0;                              // states received
  std::uint64_t rejected = 0;                            // samples the agent itself has rejected
  bool have_exchange = false;                            // a broadcast of it has arrived
  // Its newest state as a record: position, velocity, attitude, applied reference v, target r,
  // DSM terms, active term, Δ, flags; gov.tube_p0/p1/radius from its newest broadcast. Before
  // the first state: the scenario's start (p = v = r = the initial position).
  sim::AgentRecord rec;
};

class SwarmViewer {
 public:
  SwarmViewer();
  ~SwarmViewer();
  SwarmViewer(const SwarmViewer&) = delete;
  SwarmViewer& operator=(const SwarmViewer&) = delete;
  // Joins the domain for the agents of sc (its agent count, start positions and control rate).
  Error open(const scenario::Scenario& sc, const ViewerOptions& opt);
  // Takes every sample that has arrived and updates the ages; the number of states taken.
  int poll();
  // Waits up to `timeout` s for samples (returns early when some arrive), then poll().
  int wait(double timeout);
  int num_agents() const;
  const ViewedAgent& agent(int i) const;
  // Agents heard and not lost, and the lost ones.
  int fresh() const;
  std::vector<int> lost() const;
  // The run followed (0: none heard yet).
  std::uint64_t run() const;
  int domain() const;
  double stale_after() const;
  // Samples refused, by reason: another run, an unknown sender, a non-finite or out-of-range
  // field, an older step than one already shown (wrong_step).
  const Rejected& rejected() const;
  // Publishes target r for agent i on derg_target. An error when i is not an agent, r is not
  // finite or no run has been heard yet (the target would carry no run id).
  Error set_target(int agent, const Vec3& r);
  std::uint64_t targets_sent() const;
  // Every agent's record (ViewedAgent::rec) for the scene builder: t = the newest step's end
  // time, min_separation over the agents' positions, no violations list.
  sim::StepRecord record() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace derg::dds
