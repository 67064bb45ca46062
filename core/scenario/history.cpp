// The ring buffer of session snapshots (history.h, docs/history.md).
#include "core/scenario/history.h"

#include <algorithm>
#include <cmath>

namespace derg::scenario {

Error HistoryConfig::validate(double control_rate) const {
  if (!(seconds > 0.0 && seconds <= 86400.0))
    return Error{"history.seconds: expected a span in (0, 86400] s, got " + std::to_string(seconds)};
  if (!(rate >= 0.0 && rate <= control_rate))
    return Error{"history.rate: expected [0, " + std::to_string(control_rate) + "] Hz (0: the log rate), got " +
                 std::to_string(rate)};
  if (max_bytes < (std::size_t{1} << 20))
    return Error{"history.max_bytes: expected at least 1 MiB, got " + std::to_string(max_bytes)};
  return {};
}

std::unique_ptr<History> History::create(const HistoryConfig& cfg, double control_rate, double log_rate, Error& err) {
  err.clear();
  if (!(control_rate > 0.0 && std::isfinite(control_rate))) err = Error{"history: control rate must be > 0 Hz"};
  else if (Error e = cfg.validate(control_rate)) err = e;
  else if (const double rate = cfg.rate > 0.0 ? cfg.rate : log_rate; !(rate > 0.0 && std::isfinite(rate)))
    err = Error{"history: log rate must be > 0 Hz"};
  if (!err.ok()) return nullptr;
  return std::unique_ptr<History>(new History(cfg, control_rate, log_rate));
}

History::History(const HistoryConfig& cfg, double control_rate, double log_rate) : cfg_(cfg) {
  const double rate = cfg.rate > 0.0 ? cfg.rate : log_rate;
  control_rate_ = control_rate;
  // Whole control steps between entries, as the log's decimation (runner.cpp).
  every_ = static_cast<std::uint64_t>(std::max(1L, std::lround(control_rate / rate)));
  const double span_steps = cfg.seconds * control_rate;
  capacity_ =
      std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(span_steps / static_cast<double>(every_))) + 1);
}

void History::clear() {
  head_ = 0;
  count_ = 0;
}

std::size_t History::bytes() const {
  std::size_t b = ring_.capacity() * sizeof(SessionSnapshot);
  for (const SessionSnapshot& s : ring_) b += s.bytes() - sizeof(SessionSnapshot);
  return b;
}

bool History::observe(const Session& s) {
  if (s.sim().step_count() % every_ != 0) return false;
  capture(s);
  return true;
}

void History::capture(const Session& s) {
  const std::uint64_t k = s.sim().step_count();
  // The newest entry of the same step or later belongs to this instant or to a future left
  // behind: replaced.
  while (count_ > 0 && step(count_ - 1) >= k) --count_;
  std::size_t slot;
  if (count_ < ring_.size()) {
    slot = (head_ + count_) % ring_.size();
    ++count_;
  } else if (ring_.size() < capacity_) {
    // Still growing (the ring has not wrapped: head_ is 0).
    ring_.emplace_back();
    slot = ring_.size() - 1;
    ++count_;
  } else {
    // Full: the oldest entry's buffers are reused.
    slot = head_;
    head_ = (head_ + 1) % ring_.size();
  }
  s.save(ring_[slot]);
  if (ring_.size() == 1) {
    // The memory cap, from the first entry's size (entries grow little: settling intervals).
    const std::size_t per = std::max<std::size_t>(1, ring_[slot].bytes());
    capacity_ = std::max<std::size_t>(2, std::min(capacity_, cfg_.max_bytes / per));
  }
}

Error History::resume(std::size_t k, Session& s, std::string& warning) {
  warning.clear();
  if (k >= count_) return Error{"history: no entry " + std::to_string(k) + " (" + std::to_string(count_) + " kept)"};
  if (Error e = s.restore(at(k), warning)) return e;
  count_ = k + 1;
  return {};
}

std::size_t History::index_at(double t) const {
  // Entries are in increasing time: binary search for the last one ≤ t.
  std::size_t lo = 0, hi = count_;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (time(mid) <= t + 1e-12) lo = mid;
    else hi = mid;
  }
  return lo;
}

}  // namespace derg::scenario
