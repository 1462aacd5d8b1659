#pragma once
/// @file
/// The tuning topics' IDL enums (idl/pma.idl) and the optimizer's own: the study's backend (campaign_config.hpp) and
/// what the scheduler makes of a worker's state and answer (optimizer/core/scheduler.hpp). A received value outside
/// its IDL enum (a writer of another version) is never an error in a reader's callback: it maps to the value that
/// asks nothing of the optimizer, as the comment of each says.

#include <optional>

#include "idl/pma.h"
#include "optimizer/core/scheduler.hpp"
#include "optimizer/tuning/campaign_config.hpp"

namespace pma::optimizer {

/// StudySpec.backend.
msg::Backend to_msg(Backend backend);
/// Outside the enum: none (no worker offers it).
std::optional<Backend> from_msg(msg::Backend backend);

/// EvaluationResult.status. Outside the enum: error (the request is sent again).
ResultStatus from_msg(msg::EvaluationStatus status);

/// WorkerStatus.state. Outside the enum: leaving (the worker gets no new request).
WorkerState from_msg(msg::WorkerState state);

}  // namespace pma::optimizer
