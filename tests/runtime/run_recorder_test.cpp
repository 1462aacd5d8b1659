// The monitor's run recorder without DDS: rows in step order whatever the arrival order, the summary grace on a
// fake clock, rejected samples, and metrics equal to the plant's accumulator bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <variant>
#include <vector>

#include "metrics/metrics.hpp"
#include "runtime/run_recorder.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;
using V = std::vector<double>;

struct Row {
  std::int64_t k;
  double t;
  V xi, reference, u, d;
};

/// Collects a recorder's events; its clock is `now`, moved by hand.
struct Recording {
  std::vector<Row> rows;
  std::vector<RejectedSample> rejected;
  std::optional<RunClosed> closed;
  int closed_calls = 0;
  RunRecorder::Clock::time_point now{};

  RunRecorder recorder(RunRecorderSetup setup) {
    RunRecorderEvents events;
    events.on_row = [this](const RecordedRow& r) {
      rows.push_back({r.k, r.t, V(r.xi.begin(), r.xi.end()), V(r.reference.begin(), r.reference.end()),
                      V(r.u.begin(), r.u.end()), V(r.d.begin(), r.d.end())});
    };
    events.on_rejected = [this](const RejectedSample& s) { rejected.push_back(s); };
    events.on_closed = [this](const RunClosed& c) {
      closed = c;
      ++closed_calls;
    };
    return RunRecorder(std::move(setup), std::move(events), [this] { return now; });
  }
};

/// d = 2, N = 3, h = 0.5, target (4, 4).
RunRecorderSetup small_setup() {
  RunRecorderSetup s;
  s.dim = 2;
  s.h = 0.5;
  s.steps = 3;
  s.target = Eigen::Vector2d(4.0, 4.0);
  s.summary_grace = 2s;
  return s;
}

// xi_k, the u_{k-1}, d_{k-1} that state k carries, and xi*_k of the small example.
const std::vector<V> kXi = {{1, 2}, {3, 4}, {5, 6}, {7, 8}};
const std::vector<V> kU = {{}, {0.1, 0.2}, {0.3, 0.4}, {0.5, 0.6}};
const std::vector<V> kD = {{}, {-1, -2}, {-3, -4}, {-5, -6}};
const std::vector<V> kRef = {{0, 0}, {1, -1}, {2, -2}, {3, -3}};

ObservedState state(std::int64_t k) { return {k, kXi[k], kU[k], kD[k]}; }
ObservedReference reference(std::int64_t k) { return {k, kRef[k]}; }

TEST(RunRecorder, OutOfOrderArrivalGivesRowsInStepOrderWithTheSuccessorsUAndD) {
  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  // Each arrival, and how many rows are complete after it.
  EXPECT_EQ(r.add_state(state(2)), SampleOutcome::accepted);
  EXPECT_EQ(r.add_reference(reference(1)), SampleOutcome::accepted);
  EXPECT_EQ(r.add_state(state(0)), SampleOutcome::accepted);
  EXPECT_EQ(r.add_state(state(3)), SampleOutcome::accepted);
  EXPECT_EQ(r.add_reference(reference(0)), SampleOutcome::accepted);
  EXPECT_TRUE(rec.rows.empty()) << "row 0 needs state 1";
  r.add_state(state(1));
  ASSERT_EQ(rec.rows.size(), 2u) << "rows 0 and 1; row 2 needs reference 2";
  r.add_reference(reference(3));
  EXPECT_EQ(rec.rows.size(), 2u);
  r.add_reference(reference(2));
  ASSERT_EQ(rec.rows.size(), 3u) << "row 3 = N waits for the summary";
  EXPECT_FALSE(r.closed());
  r.add_summary(3);
  ASSERT_TRUE(r.closed());

  ASSERT_EQ(rec.rows.size(), 4u);
  for (std::int64_t k = 0; k < 4; ++k) {
    const Row& row = rec.rows[k];
    EXPECT_EQ(row.k, k);
    EXPECT_EQ(row.t, 0.5 * static_cast<double>(k));
    EXPECT_EQ(row.xi, kXi[k]);
    EXPECT_EQ(row.reference, kRef[k]);
    // Row k carries the u_k, d_k of state k+1; the last row has u = d = 0.
    EXPECT_EQ(row.u, k < 3 ? kU[k + 1] : V({0, 0})) << "row " << k;
    EXPECT_EQ(row.d, k < 3 ? kD[k + 1] : V({0, 0})) << "row " << k;
  }
  ASSERT_EQ(rec.closed_calls, 1);
  const RunClosed& c = *rec.closed;
  EXPECT_EQ(c.end, RunEnd::complete);
  EXPECT_EQ(c.rows, 4);
  EXPECT_EQ(c.reported_steps, 3);
  EXPECT_EQ(c.last_step, 3);
  EXPECT_TRUE(c.missing_states.empty());
  EXPECT_TRUE(c.missing_references.empty());
  // e_k = (1,2), (2,5), (3,8), (4,11): |e|^2 = 5, 29, 73, 137; h = 0.5.
  EXPECT_EQ(c.metrics.ise, 122.0);
  EXPECT_EQ(c.metrics.ise_axis, V({15.0, 107.0}));
  EXPECT_DOUBLE_EQ(c.metrics.iae, 0.5 * (std::sqrt(5.0) + std::sqrt(29.0) + std::sqrt(73.0) + std::sqrt(137.0)));
  EXPECT_DOUBLE_EQ(c.metrics.itae, 0.5 * 0.5 * (std::sqrt(29.0) + 2 * std::sqrt(73.0) + 3 * std::sqrt(137.0)));
  EXPECT_EQ(c.metrics.final_error, 5.0);  // |(7, 8) - (4, 4)|
  EXPECT_EQ(c.metrics.max_error, std::sqrt(137.0));
  EXPECT_EQ(c.metrics.samples, 4);
  EXPECT_EQ(c.rejected_samples, 0u);
}

TEST(RunRecorder, ASummaryBeforeTheLastStateWaitsAndClosesWhenItArrives) {
  Recording rec;
  RunRecorderSetup setup = small_setup();
  setup.reference.resize(2, 4);  // lockstep: xi*_k from the scenario, no reference samples
  for (int k = 0; k < 4; ++k) setup.reference.col(k) = Eigen::Map<const Eigen::Vector2d>(kRef[k].data());
  RunRecorder r = rec.recorder(setup);
  for (std::int64_t k = 0; k < 3; ++k) r.add_state(state(k));
  EXPECT_EQ(rec.rows.size(), 2u);
  r.add_summary(3);
  EXPECT_FALSE(r.closed()) << "state 3 is still on its way";
  rec.now += 1999ms;
  r.check_grace();
  EXPECT_FALSE(r.closed());
  r.add_state(state(3));
  ASSERT_TRUE(r.closed());
  ASSERT_EQ(rec.rows.size(), 4u);
  EXPECT_EQ(rec.rows[2].u, kU[3]);
  EXPECT_EQ(rec.rows[3].reference, kRef[3]);
  EXPECT_EQ(rec.rows[3].u, V({0, 0}));
  EXPECT_EQ(rec.closed->end, RunEnd::complete);
  EXPECT_EQ(rec.closed->metrics.ise, 122.0);
  // The setup holds the reference: received ones are not looked at.
  EXPECT_EQ(r.add_reference(reference(1)), SampleOutcome::ignored);
  rec.now += 1h;
  r.check_grace();
  EXPECT_EQ(rec.closed_calls, 1);
}

TEST(RunRecorder, TheGraceExpiringClosesTheRunAndReportsWhatIsMissing) {
  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  for (std::int64_t k : {0, 1, 3}) r.add_state(state(k));          // state 2 is lost
  for (std::int64_t k : {0, 1, 2}) r.add_reference(reference(k));  // and so is reference 3
  rec.now += 10s;
  r.check_grace();
  EXPECT_FALSE(r.closed()) << "no summary yet: no grace running";
  r.add_summary(3);
  EXPECT_EQ(rec.rows.size(), 1u);
  rec.now += 1999ms;
  r.check_grace();
  EXPECT_FALSE(r.closed());
  rec.now += 1ms;
  r.check_grace();
  ASSERT_TRUE(r.closed());
  const RunClosed& c = *rec.closed;
  EXPECT_EQ(c.end, RunEnd::grace_expired);
  // Row 1 lacks u_1 (carried by state 2), row 2 its state, row 3 its reference: none is made up.
  ASSERT_EQ(rec.rows.size(), 1u);
  EXPECT_EQ(c.rows, 1);
  EXPECT_EQ(c.last_row, 0);
  EXPECT_EQ(c.last_step, 3);
  EXPECT_FALSE(c.complete());
  EXPECT_EQ(c.missing_rows, std::vector<std::int64_t>({1, 2, 3}));
  EXPECT_EQ(c.missing_states, std::vector<std::int64_t>({2}));
  EXPECT_EQ(c.missing_references, std::vector<std::int64_t>({3}));
  EXPECT_EQ(c.metrics.ise, 0.5 * 5.0);
  EXPECT_EQ(c.metrics.samples, 1);
  // Closed: nothing more is taken.
  EXPECT_EQ(r.add_state(state(2)), SampleOutcome::ignored);
  EXPECT_EQ(rec.rows.size(), 1u);
  EXPECT_EQ(rec.closed_calls, 1);
}

// A state lost mid-run: the rows after the gap are kept at the close, in step order with their own u and d, and
// the metrics cover exactly the rows written (so they differ from the plant's, which the record then says).
TEST(RunRecorder, RowsAfterAGapAreKeptAtTheClose) {
  Recording rec;
  RunRecorderSetup setup = small_setup();
  setup.steps = 5;
  RunRecorder r = rec.recorder(setup);
  const std::vector<V> xi = {{1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}, {6, 0}};
  for (std::int64_t k : {0, 1, 3, 4, 5}) {  // state 2 is lost
    const double kd = static_cast<double>(k);
    r.add_state({k, xi[k], {0.1 * kd, 0}, {-0.1 * kd, 0}});
    r.add_reference({k, {0, 0}});
  }
  r.add_reference({2, {0, 0}});
  r.add_summary(5);
  ASSERT_EQ(rec.rows.size(), 1u) << "rows wait in order while the gap may still fill";
  rec.now += 2s;
  r.check_grace();
  ASSERT_TRUE(r.closed());
  const RunClosed& c = *rec.closed;
  ASSERT_EQ(rec.rows.size(), 4u);
  EXPECT_EQ(rec.rows[0].k, 0);
  EXPECT_EQ(rec.rows[1].k, 3);
  EXPECT_EQ(rec.rows[1].u, V({0.4, 0}));  // u_3, from state 4
  EXPECT_EQ(rec.rows[1].d, V({-0.4, 0}));
  EXPECT_EQ(rec.rows[2].k, 4);
  EXPECT_EQ(rec.rows[2].u, V({0.5, 0}));
  EXPECT_EQ(rec.rows[3].k, 5);
  EXPECT_EQ(rec.rows[3].t, 2.5);
  EXPECT_EQ(rec.rows[3].u, V({0, 0})) << "the last row: u_N is never applied";
  EXPECT_EQ(c.rows, 4);
  EXPECT_EQ(c.last_row, 5);
  EXPECT_EQ(c.missing_rows, std::vector<std::int64_t>({1, 2}));
  EXPECT_EQ(c.missing_states, std::vector<std::int64_t>({2}));
  EXPECT_TRUE(c.missing_references.empty());
  EXPECT_EQ(c.metrics.samples, 4);
  EXPECT_EQ(c.metrics.ise, 0.5 * (1.0 + 16.0 + 25.0 + 36.0));
}

TEST(RunRecorder, ASummaryOfFewerStepsEndsTheRunAtItsLastStep) {
  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  r.add_summary(1);  // e.g. a STOP after step 1
  r.add_state(state(0));
  r.add_reference(reference(0));
  r.add_reference(reference(1));
  EXPECT_FALSE(r.closed());
  r.add_state(state(1));
  ASSERT_TRUE(r.closed());
  ASSERT_EQ(rec.rows.size(), 2u);
  EXPECT_EQ(rec.rows[0].u, kU[1]);
  EXPECT_EQ(rec.rows[1].u, V({0, 0}));
  EXPECT_EQ(rec.closed->end, RunEnd::complete);
  EXPECT_EQ(rec.closed->last_step, 1);
}

TEST(RunRecorder, BadSamplesAreRejectedCountedAndNeverEmitted) {
  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(r.add_state({1, {3, 4, 0}, kU[1], kD[1]}), SampleOutcome::rejected);  // wrong dimension
  EXPECT_EQ(r.add_state({1, {nan, 4}, kU[1], kD[1]}), SampleOutcome::rejected);
  EXPECT_EQ(r.add_state({1, kXi[1], {inf, 0}, kD[1]}), SampleOutcome::rejected);
  EXPECT_EQ(r.add_state({1, kXi[1], kU[1], {0}}), SampleOutcome::rejected);
  EXPECT_EQ(r.add_state({4, kXi[1], kU[1], kD[1]}), SampleOutcome::rejected);  // k > N
  EXPECT_EQ(r.add_reference({0, {-inf, 0}}), SampleOutcome::rejected);
  EXPECT_EQ(r.add_reference({0, {0, 0, 0}}), SampleOutcome::rejected);
  EXPECT_EQ(r.add_reference({4, {0, 0}}), SampleOutcome::rejected);
  ASSERT_EQ(rec.rejected.size(), 8u);
  EXPECT_EQ(r.rejected_samples(), 8u);
  EXPECT_EQ(rec.rejected[0].kind, SampleKind::state);
  EXPECT_EQ(rec.rejected[0].k, 1);
  EXPECT_EQ(rec.rejected[0].reason, "state xi has dimension 3, expected 2");
  EXPECT_EQ(rec.rejected[2].reason.rfind("u_applied[0] is not finite", 0), 0u) << rec.rejected[2].reason;
  EXPECT_EQ(rec.rejected[4].reason, "step 4 is past the run's last step 3");
  EXPECT_EQ(rec.rejected[5].kind, SampleKind::reference);
  EXPECT_EQ(rec.rejected[6].reason, "reference has dimension 3, expected 2");

  // A rejected sample is not kept: the good one of the same step is no duplicate. State 0's u and d are not read.
  EXPECT_EQ(r.add_state({0, kXi[0], {nan}, {}}), SampleOutcome::accepted);
  for (std::int64_t k = 1; k < 4; ++k) EXPECT_EQ(r.add_state(state(k)), SampleOutcome::accepted);
  for (std::int64_t k = 0; k < 4; ++k) EXPECT_EQ(r.add_reference(reference(k)), SampleOutcome::accepted);
  r.add_summary(3);
  ASSERT_TRUE(r.closed());
  ASSERT_EQ(rec.rows.size(), 4u);
  for (const Row& row : rec.rows) {
    EXPECT_EQ(row.xi, kXi[row.k]);
    EXPECT_EQ(row.reference, kRef[row.k]);
    for (const double x : row.u) EXPECT_TRUE(std::isfinite(x));
  }
  EXPECT_EQ(rec.closed->rejected_samples, 8u);
  EXPECT_EQ(rec.closed->metrics.ise, 122.0);
}

TEST(RunRecorder, TheFirstSampleOfAStepCountsLaterOnesAreDuplicates) {
  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  EXPECT_EQ(r.add_state(state(0)), SampleOutcome::accepted);
  EXPECT_EQ(r.add_state({0, {9, 9}, {}, {}}), SampleOutcome::duplicate);
  r.add_reference(reference(0));
  r.add_state(state(1));
  ASSERT_EQ(rec.rows.size(), 1u);
  EXPECT_EQ(rec.rows[0].xi, kXi[0]);
  // Row 0 is written: a re-delivered state or reference 0 is a duplicate, never a second row.
  EXPECT_EQ(r.add_state(state(0)), SampleOutcome::duplicate);
  EXPECT_EQ(r.add_reference(reference(0)), SampleOutcome::duplicate);
  EXPECT_EQ(rec.rows.size(), 1u);
  EXPECT_EQ(r.rejected_samples(), 0u);
}

TEST(RunRecorder, ClosingWithoutASummaryKeepsTheRowsSoFar) {
  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  for (std::int64_t k = 0; k < 3; ++k) {
    r.add_state(state(k));
    r.add_reference(reference(k));
  }
  ASSERT_EQ(rec.rows.size(), 2u);
  r.close_now();
  ASSERT_TRUE(r.closed());
  EXPECT_EQ(rec.rows.size(), 2u) << "row 2 is not the last row of a finished run";
  EXPECT_EQ(rec.closed->end, RunEnd::closed_early);
  EXPECT_FALSE(rec.closed->reported_steps.has_value());
  EXPECT_EQ(rec.closed->missing_states, std::vector<std::int64_t>({3}));
  EXPECT_EQ(rec.closed->missing_references, std::vector<std::int64_t>({3}));
  r.close_now();
  EXPECT_EQ(rec.closed_calls, 1);
}

// The plant died after publishing state 2: it stays there, so state 2 ends the record as a last row (u = d = 0),
// with nothing reported missing; later samples are ignored, and a lost plant after its summary changes nothing.
TEST(RunRecorder, APlantLostBeforeItsSummaryEndsTheRecordAtItsLastState) {
  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  for (std::int64_t k = 0; k < 3; ++k) {
    r.add_state(state(k));
    r.add_reference(reference(k));
  }
  ASSERT_EQ(rec.rows.size(), 2u);
  r.close_plant_lost();
  ASSERT_TRUE(r.closed());
  ASSERT_EQ(rec.rows.size(), 3u);
  EXPECT_EQ(rec.rows[2].k, 2);
  EXPECT_EQ(rec.rows[2].t, 1.0);
  EXPECT_EQ(rec.rows[2].xi, kXi[2]);
  EXPECT_EQ(rec.rows[2].reference, kRef[2]);
  EXPECT_EQ(rec.rows[2].u, V({0.0, 0.0}));
  EXPECT_EQ(rec.rows[2].d, V({0.0, 0.0}));
  EXPECT_EQ(rec.closed->end, RunEnd::plant_lost);
  EXPECT_EQ(rec.closed->rows, 3);
  EXPECT_EQ(rec.closed->last_step, 2);
  EXPECT_TRUE(rec.closed->missing_states.empty());
  EXPECT_TRUE(rec.closed->missing_references.empty());
  EXPECT_EQ(r.add_state(state(3)), SampleOutcome::ignored);
  r.close_plant_lost();
  EXPECT_EQ(rec.closed_calls, 1);

  Recording reported;
  RunRecorder s = reported.recorder(small_setup());
  s.add_state(state(0));
  s.add_reference(reference(0));
  s.add_summary(1);  // state 1 is still on its way
  s.close_plant_lost();
  EXPECT_FALSE(s.closed()) << "the summary said how the run ended: the grace still waits for state 1";
  EXPECT_EQ(to_string(RunEnd::plant_lost), std::string("plant lost"));
}

TEST(RunRecorder, MetricsEqualThePlantsAccumulatorBitForBit) {
  // d = 3, N = 200, values that do not round nicely, delivered shuffled with the summary among them.
  const std::size_t d = 3;
  const std::int64_t n = 200;
  const double h = 0.01;
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto draw = [&] {
    V v(d);
    for (double& x : v) x = normal(rng);
    return v;
  };
  std::vector<ObservedState> states;
  std::vector<ObservedReference> references;
  for (std::int64_t k = 0; k <= n; ++k) {
    states.push_back({k, draw(), k > 0 ? draw() : V{}, k > 0 ? draw() : V{}});
    references.push_back({k, draw()});
  }
  const Eigen::Vector3d target(0.3, -1.7, 2.9);
  MetricsAccumulator plant(h, target);
  for (std::int64_t k = 0; k <= n; ++k) plant.add(k, states[k].xi, references[k].xi_ref);

  using Arrival = std::variant<ObservedState, ObservedReference, std::monostate>;
  std::vector<Arrival> arrivals;
  for (const auto& s : states) arrivals.emplace_back(s);
  for (const auto& r : references) arrivals.emplace_back(r);
  arrivals.emplace_back(std::monostate{});
  std::shuffle(arrivals.begin(), arrivals.end(), rng);

  Recording rec;
  RunRecorderSetup setup;
  setup.dim = d;
  setup.h = h;
  setup.steps = n;
  setup.target = target;
  RunRecorder r = rec.recorder(setup);
  for (Arrival& a : arrivals) {
    if (auto* s = std::get_if<ObservedState>(&a))
      r.add_state(std::move(*s));
    else if (auto* ref = std::get_if<ObservedReference>(&a))
      r.add_reference(std::move(*ref));
    else
      r.add_summary(n);
  }
  ASSERT_TRUE(r.closed());
  ASSERT_EQ(rec.rows.size(), static_cast<std::size_t>(n + 1));
  for (std::int64_t k = 0; k <= n; ++k) {
    ASSERT_EQ(rec.rows[k].k, k);
    EXPECT_EQ(rec.rows[k].xi, states[k].xi);
    EXPECT_EQ(rec.rows[k].u, k < n ? states[k + 1].u : V(d, 0.0));
  }
  const Metrics expected = plant.result();
  const Metrics& got = rec.closed->metrics;
  EXPECT_EQ(got.ise, expected.ise);  // exact: same arithmetic in the same order
  EXPECT_EQ(got.ise_axis, expected.ise_axis);
  EXPECT_EQ(got.iae, expected.iae);
  EXPECT_EQ(got.itae, expected.itae);
  EXPECT_EQ(got.final_error, expected.final_error);
  EXPECT_EQ(got.max_error, expected.max_error);
  EXPECT_EQ(got.samples, n + 1);
}

TEST(RunRecorder, RefusesAnInconsistentSetup) {
  const RunRecorderEvents events{[](const RecordedRow&) {}, {}, [](const RunClosed&) {}};
  const auto make = [&](RunRecorderSetup s) { return RunRecorder(std::move(s), events); };
  RunRecorderSetup s = small_setup();
  s.target = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(make(s), std::invalid_argument);
  s = small_setup();
  s.h = 0.0;
  EXPECT_THROW(make(s), std::invalid_argument);
  s = small_setup();
  s.reference = Eigen::MatrixXd::Zero(2, 3);  // N + 1 = 4 columns expected
  EXPECT_THROW(make(s), std::invalid_argument);
  s = small_setup();
  s.steps = -1;
  EXPECT_THROW(make(s), std::invalid_argument);
  EXPECT_THROW(RunRecorder(small_setup(), RunRecorderEvents{}), std::invalid_argument);
  EXPECT_NO_THROW(make(small_setup()));
}

TEST(EarlySamples, AreReplayedIntoTheRecorderAndValidatedThen) {
  EarlySamples early;
  EXPECT_TRUE(early.add_state(state(1)));
  EXPECT_TRUE(early.add_state({2, {1, 2, 3}, kU[2], kD[2]}));  // wrong dimension, unknown before START
  EXPECT_TRUE(early.add_state({1, {9, 9}, kU[1], kD[1]}));     // a second state 1: the first one stays
  EXPECT_TRUE(early.add_reference(reference(0)));
  EXPECT_TRUE(early.add_state(state(0)));
  EXPECT_EQ(early.size(), 4u);

  Recording rec;
  RunRecorder r = rec.recorder(small_setup());
  early.replay_into(r);
  EXPECT_EQ(early.size(), 0u);
  ASSERT_EQ(rec.rows.size(), 1u);
  EXPECT_EQ(rec.rows[0].u, kU[1]);
  ASSERT_EQ(rec.rejected.size(), 1u);
  EXPECT_EQ(rec.rejected[0].k, 2);
  r.add_state(state(2));  // the rejected state 2 was not kept
  r.add_reference(reference(1));
  EXPECT_EQ(rec.rows.size(), 2u);
  EXPECT_EQ(rec.rows[1].xi, kXi[1]);
}

TEST(EarlySamples, HoldAtMostTheirBoundPerTopic) {
  EarlySamples early;
  for (std::size_t k = 0; k < EarlySamples::kMaxPerTopic; ++k) {
    ASSERT_TRUE(early.add_state({static_cast<std::int64_t>(k), {0, 0}, {}, {}}));
  }
  EXPECT_FALSE(early.add_state({-1, {0, 0}, {}, {}}));
  EXPECT_TRUE(early.add_reference(reference(0))) << "each topic has its own bound";
  EXPECT_EQ(early.size(), EarlySamples::kMaxPerTopic + 1);
}

}  // namespace
}  // namespace pma
