// A ring buffer of session snapshots, one every 1/rate s of simulated time (docs/history.md): the
// GUI's timeline shows each entry's step record (every layer as it was) and resumes the session
// from any of them, bit for bit as if the run had never been paused. Each entry is a complete
// SessionSnapshot (session.h) and holds the step record of its instant, so looking at the past
// needs no simulation.
//
// Memory: one entry per 1/rate s; its size grows with the agents (the step record dominates:
// about 2 KB per agent, docs/history.md gives measured sizes). The span kept is `seconds`,
// shortened when the entries would take more than `max_bytes`.
#pragma once

#include "core/scenario/session.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace derg::scenario {

struct HistoryConfig {
  double seconds = 60.0;                         // span kept, s of simulated time; valid (0, 86400]
  double rate = 0.0;                             // entries per simulated second, Hz; 0: the scenario's
                                                 // log_rate; valid [0, control_rate]
  std::size_t max_bytes = std::size_t{1} << 30;  // memory cap of the entries, bytes; valid ≥ 1 MiB
  // An error naming the field when invalid.
  Error validate(double control_rate) const;
};

class History {
 public:
  // control_rate: the session's control rate, Hz; log_rate: the scenario's (used when
  // cfg.rate is 0). Null and `err` naming the field when they are invalid.
  static std::unique_ptr<History> create(const HistoryConfig& cfg, double control_rate, double log_rate, Error& err);

  // After each Session::step(): takes a snapshot when the step count is a multiple of every().
  // Returns true when it did.
  bool observe(const Session& s);
  // A snapshot now, whatever the step (an entry of the same step is replaced): after a reset
  // (time 0) or when the timeline is opened between two entries.
  void capture(const Session& s);
  // Restores entry k into the session and drops the newer entries (a future that will not be
  // flown). An error if the session refuses it (session.h), the history unchanged; `warning` as
  // Session::restore's.
  Error resume(std::size_t k, Session& s, std::string& warning);
  void clear();

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  // Entries kept at most (from the span, the rate and, after the first entry, max_bytes).
  std::size_t capacity() const { return capacity_; }
  // Entry k, 0 the oldest (k < size()).
  const SessionSnapshot& at(std::size_t k) const { return ring_[(head_ + k) % ring_.size()]; }
  const sim::StepRecord& record(std::size_t k) const { return at(k).sim.record; }
  std::uint64_t step(std::size_t k) const { return at(k).sim.step_count; }
  double time(std::size_t k) const { return static_cast<double>(step(k)) / control_rate_; }  // s
  // The newest entry whose time is ≤ t (0 when t is before all of them); size() must be > 0.
  std::size_t index_at(double t) const;
  std::uint64_t every() const { return every_; }                                 // control steps between entries
  double period() const { return static_cast<double>(every_) / control_rate_; }  // s between entries
  // Memory held by the entries, bytes (capacities of their buffers).
  std::size_t bytes() const;

 private:
  History(const HistoryConfig& cfg, double control_rate, double log_rate);  // valid arguments
  HistoryConfig cfg_;
  double control_rate_ = 500.0;
  std::uint64_t every_ = 10;
  std::size_t capacity_ = 2;
  std::vector<SessionSnapshot> ring_;  // grows to capacity_, then reused oldest first
  std::size_t head_ = 0;               // ring index of entry 0
  std::size_t count_ = 0;
};

}  // namespace derg::scenario
