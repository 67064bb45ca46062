// The swarm over OMG DDS (Eclipse Cyclone DDS, C API; docs/dds.md): one process per agent
// (run_agent) and a coordinator (DdsCoordinator, a SwarmTransport for run_swarm), on the
// loopback interface only, in a domain of the user's choice. The wire types are in
// derg_wire.idl; topics, QoS and the lock-step protocol are described in docs/dds.md.
#pragma once

#include "core/dds/swarm_run.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace derg::dds {

// A domain id no other DDS application is likely to use by default (ROS 2 and Cyclone use 0).
inline constexpr int kDefaultDomain = 37;
// Valid domain ids: Cyclone's port mapping (7400 + 250·domain + offsets) stays below 65536.
inline constexpr int kMaxDomain = 230;
// The step number of the samples exchanged before the start (hello and ready).
inline constexpr std::uint64_t kHello = ~std::uint64_t{0};

// The Cyclone DDS configuration every derg process uses: the loopback interface (127.0.0.1)
// only, multicast off, discovery by unicast to 127.0.0.1 for up to `participants` participants.
std::string loopback_config(int participants);

// A participant in a loopback-only domain (loopback_config): the domain and the participant
// entities (Cyclone's dds_entity_t), deleted with it. A domain this process already created
// (e.g. a test's second participant) is used as it is.
struct LoopbackParticipant {
  std::int32_t domain = 0, pp = 0;
  bool own_domain = false;
  LoopbackParticipant() = default;
  LoopbackParticipant(const LoopbackParticipant&) = delete;
  LoopbackParticipant& operator=(const LoopbackParticipant&) = delete;
  ~LoopbackParticipant();
  // Joins domain `domain_id` ([0, kMaxDomain]) configured for up to `participants` participants.
  Error open(int domain_id, int participants);
};

// Samples a process refused, by reason (docs/dds.md "Faults").
struct Rejected {
  std::uint64_t other_run = 0;       // another run (scenario) id
  std::uint64_t unknown_sender = 0;  // sender outside [0, agents)
  std::uint64_t malformed = 0;       // a non-finite number or a field out of its range
  std::uint64_t wrong_step = 0;      // a step that is not the one being run
  std::uint64_t total() const { return other_run + unknown_sender + malformed + wrong_step; }
};

struct AgentOptions {
  int domain = kDefaultDomain;
  std::uint64_t run = 1;       // run id: samples of other runs are rejected
  double idle_timeout = 20.0;  // s without a tick from the coordinator: the agent gives up
  // Fault tests only: the process ends abruptly (std::_Exit) when it reaches this step (< 0: never).
  std::int64_t crash_at_step = -1;
  bool verbose = false;  // rejected samples are reported on stderr
  // Free-running (docs/dds.md): steps on the wall clock from the coordinator's start time, the
  // inbox is what DDS delivered (best effort, keep last 1); otherwise lock-step.
  bool free_running = false;
};

// Runs agent `id` of sc until the coordinator ends the run. An error when the agent cannot start,
// or the coordinator went silent for idle_timeout.
Error run_agent(const scenario::Scenario& sc, int id, const AgentOptions& opt);

// The coordinator. Lock-step: publishes each step's tick with its commands and waits for every
// agent's state of that step. Free-running: publishes the start time, the commands when due and
// a heartbeat, and closes each step at its wall-clock deadline (a missing agent's newest state
// stands in, counted; an agent process that ended is reported, and the run goes on).
class DdsCoordinator final : public SwarmTransport {
 public:
  DdsCoordinator();
  ~DdsCoordinator() override;
  // Joins `domain` for a run of `agents` agents with id `run`, lock-step or free-running
  // (control_rate: the agents' step rate, Hz, for the free-running deadlines).
  Error open(int domain, std::uint64_t run, int agents, bool free_running = false, double control_rate = 500.0);
  // Waits until every agent is ready: it has heard every other agent and the coordinator
  // (docs/dds.md "Start"). An error after `timeout` s or when the watchdog objects.
  Error wait_ready(double timeout);
  Error step(std::uint64_t k, std::span<const scenario::TargetCommand> cmds, std::vector<AgentPart>& parts) override;
  // Ends the run: the agents return from run_agent.
  void finish();
  // Free-running: where each agent is before its first state arrives (the scenario's start), m.
  void initial_positions(const std::vector<Vec3>& p);
  // Called about every 20 ms while waiting; a non-empty result aborts the wait with it as the
  // error (e.g. "agent 3 was killed by signal 9").
  std::function<std::string()> watchdog;
  double step_timeout = 10.0;  // s for all agents' states of one step
  // The "dds" member of summary.json: mode, domain, latency percentiles, rejected samples.
  std::string summary_json() const;
  // Percentile q ∈ [0, 1] of the exchange latencies the agents measured so far, s (NaN: none).
  double exchange_latency(double q) const;
  std::uint64_t rejected_total() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Fault tests and the benchmark: publishes exchange samples into a domain as a misbehaving
// participant would (another run id, an unknown sender, a non-finite field).
class ExchangeInjector {
 public:
  ExchangeInjector();
  ~ExchangeInjector();
  Error open(int domain, int participants);
  enum class Fault { OtherRun, UnknownSender, NotFinite };
  // One sample of `fault` claiming run `run`, sender `sender` and step `step`.
  bool send(Fault fault, std::uint64_t run, int sender, std::uint64_t step);
  // One target sample (derg_target) for `agent` claiming run `run`: r as given, or with a NaN
  // coordinate for Fault::NotFinite (OtherRun and UnknownSender are made by the arguments).
  bool send_target(Fault fault, std::uint64_t run, int agent, const Vec3& r);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace derg::dds
