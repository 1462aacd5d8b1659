#include "optimizer/node/tuning_messages.hpp"

namespace pma::optimizer {

msg::Backend to_msg(Backend backend) {
  switch (backend) {
    case Backend::inproc: return msg::BACKEND_INPROC;
    case Backend::dds: return msg::BACKEND_DDS;
  }
  return msg::BACKEND_INPROC;
}

std::optional<Backend> from_msg(msg::Backend backend) {
  switch (backend) {
    case msg::BACKEND_INPROC: return Backend::inproc;
    case msg::BACKEND_DDS: return Backend::dds;
  }
  return std::nullopt;
}

ResultStatus from_msg(msg::EvaluationStatus status) {
  switch (status) {
    case msg::EVALUATION_OK: return ResultStatus::ok;
    case msg::EVALUATION_DIVERGED: return ResultStatus::diverged;
    case msg::EVALUATION_ERROR: return ResultStatus::error;
  }
  return ResultStatus::error;
}

WorkerState from_msg(msg::WorkerState state) {
  switch (state) {
    case msg::WORKER_READY: return WorkerState::ready;
    case msg::WORKER_LEAVING: return WorkerState::leaving;
  }
  return WorkerState::leaving;
}

}  // namespace pma::optimizer
