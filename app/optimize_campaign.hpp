#pragma once
/// @file
/// `pma optimize CAMPAIGN.yaml` and `pma optimize --resume DIR`: a tuning campaign over a pool of workers (local
/// ones started by default), stored in DIR/campaign.sqlite, with a live progress line per study and the report
/// (table + comparison plot) at the end.

#include <string>

#include "app/dds_options.hpp"
#include "app/web_options.hpp"

namespace pma {

struct CampaignCliOptions {
  std::string file;  ///< the campaign YAML; with --resume also its output folder or campaign.sqlite
  bool resume = false;
  int workers = -2;  ///< -2: the campaign's setting; -1: one per core; 0: external workers only
  DdsCliOptions dds;
  std::string out = "out";
  bool plots = true;
  bool quiet = false;
  bool pin_workers = true;    ///< with one local worker per CPU: worker i pinned to the i-th
  double worker_wait_s = 60;  ///< the longest wait for a first worker: no worker joining is then an error
  WebCliOptions web;          ///< the campaign's live web view, while it runs
};

/// Runs the campaign; returns the exit code (0 every study done, 1 a study failed or no worker joined within
/// worker_wait_s, 130 interrupted). Throws
/// ConfigError (exit code 2) for an invalid campaign or a database that cannot be used, before anything runs.
int run_campaign_command(const CampaignCliOptions& options);

}  // namespace pma
