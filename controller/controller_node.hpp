#pragma once
/// @file
/// The controller participant: runs the scenario's controller (PMA or any baseline) for every run it serves.
///
/// Reads   pma/episode       EpisodeControl   latest  START builds the controller from the resolved scenario
///         pma/plant_state   PlantState       stream  xi_k (validated: dimension, finite)
///         pma/reference     ReferenceSample  stream  xi*_k in real time; in lockstep xi*_k is the scenario's
///         pma/gains         GainsUpdate      queue   new PMA gains, validated, applied from a stated step
/// Writes  pma/command       Command          stream  u_k, once both xi_k and xi*_k arrived, in step order
///         pma/gains_ack     GainsAck         latest  accepted (with the step it applies from) or refused
///         pma/health        ParticipantHealth latest

#include <memory>
#include <set>
#include <string>

#include "common/dds/dds_node.hpp"

namespace pma {

struct ControllerNodeOptions {
  int domain = 0;
  net::Transport transport = net::Transport::shm;
  std::set<std::string> runs;  ///< run ids to serve; empty: every run
};

class ControllerNode {
 public:
  explicit ControllerNode(ControllerNodeOptions options);
  ~ControllerNode();
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  /// Serves runs until SIGINT/SIGTERM.
  void serve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma
