// The report page's parts, embedded at build time (sweeps/report/embed.cmake): the HTML template,
// its style sheet and script, and the chart library (Chart.js from Debian's libjs-chart.js).
#pragma once

#include <string_view>

namespace hopperflow::sweeps::report_assets {

extern const std::string_view kPage;     // sweeps/report/page.html, with @...@ markers
extern const std::string_view kStyle;    // sweeps/report/page.css
extern const std::string_view kScript;   // sweeps/report/page.js
extern const std::string_view kChartJs;  // chart.min.js

}  // namespace hopperflow::sweeps::report_assets
