// renderMonitorPage: the master's web monitor at `/` (docs/monitor.md) as one HTML page, made
// from the JSON API's documents (docs/api.md): /api/v1/status, /api/v1/jobs, each job's
// /api/v1/jobs/ID, /api/v1/workers. Server-rendered: the page shows the state it was made from
// without JavaScript — jobs with progress bars, per job a slab map (one row per frame, one cell
// per slab, as wide as its rows, coloured by state and, once done, by render time), workers with
// their state and slab (flagged when their version is not the master's), a thumbnail of each
// finished frame; a small inline script re-fetches the page every 2 s and swaps it in. No
// external resource: the page is whole without the network.
// Every string from the documents is HTML-escaped; a key missing or of another type reads as
// empty / zero (the page never throws on a document's shape).
// Thread contract: a pure function (the HTTP server's threads call it on a published snapshot's
// documents, never the socket loop).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace slabfarm::master {

// Jobs ended (done, failed, cancelled) shown at most: the most recent, in the documents' order;
// a line says how many older ones are left out. Queued and running jobs are always shown.
inline constexpr size_t kEndedJobsShown = 20;

// `jobDetails`: the /api/v1/jobs/ID documents of the jobs whose slab map is shown (matched to
// `jobs` by "id"); a job without one is shown without its map.
std::string renderMonitorPage(const nlohmann::json& status, const nlohmann::json& jobs,
                              const std::vector<nlohmann::json>& jobDetails, const nlohmann::json& workers);

// The escaping the page applies to every string: & < > " ' as character references.
std::string htmlEscape(const std::string& text);

// The colour of a done slab taking `seconds` in a job whose done slabs took fastest..slowest
// (five steps, light to dark; docs/monitor.md), and of a slab in `state` (waiting, running) or
// a done slab whose time is not known.
std::string renderTimeColour(double seconds, double fastest, double slowest);
std::string slabStateColour(const std::string& state);

}  // namespace slabfarm::master
