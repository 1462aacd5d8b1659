#pragma once
/// @file
/// The per-run lifecycle a participant keeps for the runs of a domain (docs/dds.md, "Run ids, several runs,
/// long-lived services"): which runs it serves, which are live, the samples of a run that arrived before its START,
/// and the ids of the runs it finished, so that a re-delivered START (a late joiner's replay of an orchestrator's
/// history) never starts a run twice. Not thread-safe: the participant guards it with its own lock.

#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_set>
#include <utility>
#include <vector>

namespace pma {

/// The runs a participant serves: the ids in `runs` and every id starting with one of `prefixes`; both empty: every
/// run on the domain.
struct RunFilter {
  std::set<std::string> runs;
  std::vector<std::string> prefixes;
  [[nodiscard]] bool serves(const std::string& id) const;
};

/// The ids of the last `capacity` runs a participant finished, oldest forgotten first: enough to ignore a
/// re-delivered START of a run already served, in bounded memory however many runs a long-lived participant serves.
class FinishedRuns {
 public:
  /// Throws std::invalid_argument unless capacity >= 1.
  explicit FinishedRuns(std::size_t capacity);
  /// Remembers id (again: no effect); beyond capacity the oldest id is forgotten.
  void insert(const std::string& id);
  [[nodiscard]] bool contains(const std::string& id) const { return ids_.count(id) != 0; }
  [[nodiscard]] std::size_t size() const { return order_.size(); }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }

 private:
  std::size_t capacity_;
  std::deque<std::string> order_;
  std::unordered_set<std::string> ids_;
};

/// Where run `id` stands for a participant, which decides what a sample of it means:
///   not_served  filtered out: ignore everything of it;
///   unknown     served, neither live nor finished: a START starts it, a sample arrived before its START;
///   live        a START of it is a duplicate (ignored); its samples go to the run;
///   finished    a START of it is a re-delivery (ignored), its samples are late (ignored).
enum class RunStanding { not_served, unknown, live, finished };

/// Bounds of a RunTable.
struct RunTableLimits {
  std::size_t finished = 4096;       ///< finished run ids remembered
  std::size_t early_runs = 64;       ///< runs whose START is awaited with samples held; the oldest dropped first
  std::size_t early_samples = 4096;  ///< samples held per such run; later ones are dropped
};

struct NoEarlySamples {};

/// The live runs of a participant (each a `Run`, the participant's own state of it) with their lifecycle: a run is
/// started at most once, and ends once (finish), after which its id is remembered as finished. Samples of a served
/// run not started yet are held, bounded, and handed over when it starts: readers run on separate threads, so a
/// state can overtake its START. Held samples whose START never comes are dropped by count (limits.early_runs) and,
/// for a participant that passes arrival times, by age (expire_early).
template <class Run, class Sample = NoEarlySamples>
class RunTable {
 public:
  using Live = std::map<std::string, Run, std::less<>>;  // looked up by a sample's run id without a copy of it
  using Clock = std::chrono::steady_clock;

  /// Throws std::invalid_argument unless every limit is >= 1.
  explicit RunTable(RunFilter filter, RunTableLimits limits = {})
      : filter_(std::move(filter)), limits_(limits), finished_(limits.finished) {
    if (limits_.early_runs == 0 || limits_.early_samples == 0) {
      throw std::invalid_argument("RunTable: the early-sample limits must be >= 1");
    }
  }

  /// Whether run `id` is served here. Reads only the filter, which never changes: callable without the lock.
  [[nodiscard]] bool serves(const std::string& id) const { return filter_.serves(id); }

  [[nodiscard]] RunStanding standing(const std::string& id) const {
    if (!filter_.serves(id)) return RunStanding::not_served;
    if (live_.count(id) != 0) return RunStanding::live;
    if (finished_.contains(id)) return RunStanding::finished;
    return RunStanding::unknown;
  }

  /// The live run `id`, or nullptr.
  [[nodiscard]] Run* find(std::string_view id) {
    const auto it = live_.find(id);
    return it == live_.end() ? nullptr : &it->second;
  }

  struct Started {
    Run& run;
    std::vector<Sample> early;  ///< the samples held for it, in arrival order
  };

  /// Starts run `id`, whose standing must be unknown (else std::logic_error: the caller decides on standing()).
  Started start(const std::string& id, Run run) {
    if (standing(id) != RunStanding::unknown) throw std::logic_error("RunTable: run '" + id + "' cannot start");
    Run& live = live_.emplace(id, std::move(run)).first->second;
    return Started{live, take_early(id)};
  }

  /// Ends run `id`: it is no longer live, its held samples are dropped and its id is remembered as finished. Also
  /// for a run that never started here (its end was seen first), so that a START delivered later is ignored.
  /// Returns the run when it was live.
  std::optional<Run> finish(const std::string& id) {
    drop_early(id);
    finished_.insert(id);
    const auto it = live_.find(id);
    if (it == live_.end()) return std::nullopt;
    std::optional<Run> run(std::move(it->second));
    live_.erase(it);
    return run;
  }

  /// Holds a sample of run `id` until its START; only for a run whose standing is unknown (else ignored). False
  /// when the sample is not held: the run holds limits.early_samples already, or it is not unknown. A new run
  /// beyond limits.early_runs drops the samples of the run that began waiting first. `now`, the sample's arrival,
  /// matters only for the run's first held sample: the run has waited since then (expire_early). A participant
  /// that never calls expire_early may leave it out.
  bool hold_early(const std::string& id, Sample sample, Clock::time_point now = {}) {
    if (standing(id) != RunStanding::unknown) return false;
    auto it = early_.find(id);
    if (it == early_.end()) {
      if (early_.size() >= limits_.early_runs) {
        early_.erase(early_order_.front().id);
        early_order_.pop_front();
      }
      it = early_.emplace(id, std::vector<Sample>{}).first;
      early_order_.push_back(Waiting{id, now});
    }
    if (it->second.size() >= limits_.early_samples) return false;
    it->second.push_back(std::move(sample));
    return true;
  }

  /// Drops the samples held for every run that began waiting before `cutoff`: a START that never comes (e.g. one
  /// that a STOP replaced in the orchestrator's history before this participant matched it). Returns their ids, in
  /// the order they began waiting. The runs stay unknown: a START of one later still starts it.
  std::vector<std::string> expire_early(Clock::time_point cutoff) {
    std::vector<std::string> expired;
    for (auto w = early_order_.begin(); w != early_order_.end();) {
      if (w->since >= cutoff) {
        ++w;
        continue;
      }
      early_.erase(w->id);
      expired.push_back(std::move(w->id));
      w = early_order_.erase(w);
    }
    return expired;
  }

  /// Drops the samples held for run `id` (a STOP of a run that never started).
  void drop_early(const std::string& id) { take_early(id); }

  /// The number of samples held for run `id`.
  [[nodiscard]] std::size_t early_count(const std::string& id) const {
    const auto it = early_.find(id);
    return it == early_.end() ? 0 : it->second.size();
  }

  [[nodiscard]] Live& live() { return live_; }
  [[nodiscard]] const Live& live() const { return live_; }
  [[nodiscard]] const FinishedRuns& finished() const { return finished_; }
  [[nodiscard]] const RunTableLimits& limits() const { return limits_; }

 private:
  struct Waiting {
    std::string id;
    Clock::time_point since;  // its first held sample's arrival
  };

  std::vector<Sample> take_early(const std::string& id) {
    const auto it = early_.find(id);
    if (it == early_.end()) return {};
    std::vector<Sample> samples = std::move(it->second);
    early_.erase(it);
    for (auto w = early_order_.begin(); w != early_order_.end(); ++w) {
      if (w->id == id) {
        early_order_.erase(w);
        break;
      }
    }
    return samples;
  }

  RunFilter filter_;
  RunTableLimits limits_;
  Live live_;
  FinishedRuns finished_;
  std::map<std::string, std::vector<Sample>> early_;
  std::deque<Waiting> early_order_;  // the runs of early_, the first to wait first
};

/// Acks a participant wrote for runs not live here (unknown, or finished): kept, so that a requester matching late
/// still gets its answer from the writer's history, but only the last `capacity`. push returns the one that falls
/// out, whose instance the caller unregisters.
template <class Ack>
class StrayAcks {
 public:
  /// Throws std::invalid_argument unless capacity >= 1.
  explicit StrayAcks(std::size_t capacity) : capacity_(capacity) {
    if (capacity_ == 0) throw std::invalid_argument("StrayAcks: capacity must be >= 1");
  }
  std::optional<Ack> push(Ack ack) {
    acks_.push_back(std::move(ack));
    if (acks_.size() <= capacity_) return std::nullopt;
    std::optional<Ack> oldest(std::move(acks_.front()));
    acks_.pop_front();
    return oldest;
  }
  [[nodiscard]] std::size_t size() const { return acks_.size(); }

 private:
  std::size_t capacity_;
  std::deque<Ack> acks_;
};

}  // namespace pma
