// The master's /metrics page (docs/api.md, "Metrics"): a published MasterSnapshot in the
// Prometheus text format (prometheus_text.h). Every metric the master exposes is named here.
// Thread contract: a pure function; called on the HTTP server's threads.
#pragma once

#include <string>

#include "master_snapshot.h"

namespace slabfarm::master {

std::string metricsPage(const MasterSnapshot& s);

}  // namespace slabfarm::master
