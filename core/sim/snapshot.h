// Snapshots of the simulation between two steps (docs/history.md): every value the next steps
// read, as plain copyable data, so that Simulation::restore() followed by step() gives bit for
// bit what the run would have given had it never been left. Scratch buffers that every step
// rewrites before reading them (measured states, controller outputs, grid and neighbour-list
// caches, inbox copies) are not part of it; the caches are rebuilt after a restore (their contents
// never change a result, only how fast it is found).
//
// A snapshot keeps its capacity: saving into the same object again reuses its buffers (the
// history's ring does that), so a snapshot costs copies and no allocation once warm.
#pragma once

#include "core/common/types.h"
#include "core/governor/governor.h"
#include "core/sim/flight_modes.h"
#include "core/sim/step_record.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace derg::sim {

// The state of a RadioChannel (channel.h): messages in flight, inboxes and memory. Inbox entries
// are pointers into the channel's own buffers; here each is a code: ≥ 0 the ring slot and sender
// (slot · n + sender), < 0 the kept copy −(code + 1) of its receiver.
struct ChannelSnapshot {
  int agents = 0;
  std::vector<governor::Message> sent;   // [slot · n + agent]: the ring of broadcasts
  std::vector<int> sent_sender;          // sender of each sent entry (the key, −1: none)
  std::vector<double> sent_stamp;        // its stamp, s
  std::vector<std::size_t> inbox_start;  // receiver i's entries: [inbox_start[i], inbox_start[i+1])
  std::vector<std::int64_t> inbox_code;  // where each entry points (see above)
  std::vector<int> inbox_sender;         // its key: sender and stamp
  std::vector<double> inbox_stamp;       // s
  std::vector<std::size_t> held_start;   // receiver i's kept copies
  std::vector<governor::Message> held;   //
  std::vector<std::size_t> mem_start;    // receiver i's memory (heard, cannot act yet)
  std::vector<governor::Message> mem;    //
  std::uint64_t last_sent_step = 0;      // what RadioChannel::redeliver() delivers again
  bool last_initial = true;              //
  std::size_t bytes() const;             // memory held, bytes
};

// The state of a Simulation between two steps.
struct SimSnapshot {
  std::uint64_t step_count = 0;
  governor::GovernorConfig governor;             // the configuration in force (set_governor_config)
  std::shared_ptr<const governor::Model> model;  // ... and its model (shared, read-only)
  bool use_governor = true;
  bool redeliver = false;  // a delivery is made again before the next update
  std::vector<model::QuadState> states;
  std::vector<Vec3> targets;
  std::vector<governor::State> gov;
  std::vector<char> floor_cleared;
  FlightModes modes;
  std::vector<Vec3> stall_target;
  std::vector<double> stall_best, stall_since;
  std::vector<std::pair<int, int>> candidates;  // pairs checked between step ends
  StepRecord record;                            // the record of the last step (what is drawn)
  std::uint64_t violations_total = 0;
  // Movers (docs/theory.md §15): people's positions at the end of the last step and goals,
  // which drones are flown by hand and their reference velocities, steps a mover exceeded its bound.
  std::vector<Vec3> mover_p1, mover_goal, hand_vel;
  std::vector<char> hand_on;  // each agent flown by hand (Simulation::set_hand_flown)
  std::uint64_t mover_exceeded_total = 0;
  std::uint64_t mover_cornered_total = 0;  // agent-steps cornered by a mover
  ChannelSnapshot channel;
  std::size_t bytes() const;  // memory held, bytes
};

}  // namespace derg::sim
