#pragma once
/// @file
/// The web view's one page: HTML, style and script in one text, served as is (no build step); it loads Chart.js
/// from the same server (/chart.js), so it works without the internet.

#include <string_view>

namespace pma::web {

extern const std::string_view kIndexHtml;

}  // namespace pma::web
