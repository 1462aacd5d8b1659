#pragma once
/// @file
/// The web view's controls for a monitor on a domain: a disturbance through `pma disturb`'s injector, gains
/// through `pma gains`' request, a STOP on pma/episode as `pma run` sends it on an interrupt (docs/web.md).

#include <memory>

#include "app/dds_options.hpp"
#include "web/live_runs.hpp"
#include "web/web_server.hpp"

namespace pma {

/// `live` tells the stop control when the run ended (it waits for that, at most a few seconds).
web::WebControls make_web_controls(const DdsCliOptions& dds, std::shared_ptr<const web::LiveRuns> live);

}  // namespace pma
