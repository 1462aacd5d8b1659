// The tuning topics' IDL enums against the optimizer's own (optimizer/node/tuning_messages.hpp): every value both
// ways, and what a value outside an IDL enum (a writer of another version) becomes. No DDS.
#include "optimizer/node/tuning_messages.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace pma::optimizer {
namespace {

TEST(TuningMessages, EveryBackendRoundTripsThroughTheWire) {
  const std::vector<std::pair<Backend, msg::Backend>> all{{Backend::inproc, msg::BACKEND_INPROC},
                                                          {Backend::dds, msg::BACKEND_DDS}};
  for (const auto& [backend, wire] : all) {
    EXPECT_EQ(to_msg(backend), wire) << to_string(backend);
    EXPECT_EQ(from_msg(wire), backend) << to_string(backend);
  }
  // No worker offers a backend this version does not know.
  EXPECT_EQ(from_msg(static_cast<msg::Backend>(2)), std::nullopt);
}

TEST(TuningMessages, EveryEvaluationStatusReachesTheScheduler) {
  EXPECT_EQ(from_msg(msg::EVALUATION_OK), ResultStatus::ok);
  EXPECT_EQ(from_msg(msg::EVALUATION_DIVERGED), ResultStatus::diverged);
  EXPECT_EQ(from_msg(msg::EVALUATION_ERROR), ResultStatus::error);
  // An answer the optimizer cannot read is a worker error: the request is sent again.
  EXPECT_EQ(from_msg(static_cast<msg::EvaluationStatus>(3)), ResultStatus::error);
}

TEST(TuningMessages, EveryWorkerStateReachesTheScheduler) {
  EXPECT_EQ(from_msg(msg::WORKER_READY), WorkerState::ready);
  EXPECT_EQ(from_msg(msg::WORKER_LEAVING), WorkerState::leaving);
  // A state the optimizer cannot read gets no new request.
  EXPECT_EQ(from_msg(static_cast<msg::WorkerState>(2)), WorkerState::leaving);
}

}  // namespace
}  // namespace pma::optimizer
