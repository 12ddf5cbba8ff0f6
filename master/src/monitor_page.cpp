// The web monitor's page (monitor_page.h).
#include "monitor_page.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string_view>

#include "thumbnail_spool.h"

namespace slabfarm::master {
namespace {

using nlohmann::json;

// The five steps of done slabs, fastest first (ColorBrewer's sequential Greens).
constexpr std::array<const char*, 5> kRenderTimeSteps = {"#c7e9c0", "#a1d99b", "#74c476", "#31a354", "#006d2c"};
constexpr const char* kWaiting = "#d5d9e0";
constexpr const char* kRunning = "#f0b429";
constexpr const char* kDoneUntimed = "#74c476";

// Reads that never throw: a missing key or another type is empty / zero / false.
std::string text(const json& j, const char* key) {
  if (!j.is_object()) return "";
  auto it = j.find(key);
  if (it == j.end()) return "";
  if (it->is_string()) return it->get<std::string>();
  if (it->is_number() || it->is_boolean()) return it->dump();
  return "";
}
double number(const json& j, const char* key) {
  if (!j.is_object()) return 0;
  auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : 0;
}
bool has(const json& j, const char* key) { return j.is_object() && j.contains(key) && !j.at(key).is_null(); }
bool flag(const json& j, const char* key) {
  if (!j.is_object()) return false;
  auto it = j.find(key);
  return it != j.end() && it->is_boolean() && it->get<bool>();
}
const json& list(const json& j, const char* key) {
  static const json empty = json::array();
  if (!j.is_object()) return empty;
  auto it = j.find(key);
  return it != j.end() && it->is_array() ? *it : empty;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::isfinite(v) ? v : 0.0);
  return buf;
}
std::string count(double v) { return fixed(std::max(0.0, v), 0); }
std::string seconds(double s) { return s < 10 ? fixed(s, 2) + " s" : fixed(s, 1) + " s"; }
std::string duration(double s) {
  const long long t = std::llround(std::max(0.0, std::isfinite(s) ? s : 0.0));
  if (t < 60) return std::to_string(t) + " s";
  if (t < 3600) return std::to_string(t / 60) + " min " + std::to_string(t % 60) + " s";
  return std::to_string(t / 3600) + " h " + std::to_string(t % 3600 / 60) + " min";
}
// A worker's version is its hello's build id, "slabfarm 0.1.0" (worker_messages.cpp); the
// master's is "0.1.0": the same version either way.
bool sameVersion(std::string_view a, std::string_view b) {
  constexpr std::string_view kPrefix = "slabfarm ";
  auto bare = [&](std::string_view v) { return v.substr(0, kPrefix.size()) == kPrefix ? v.substr(kPrefix.size()) : v; };
  return bare(a) == bare(b);
}

bool isEnded(const std::string& state) { return state == "done" || state == "failed" || state == "cancelled"; }

// A class-name-safe state: the ones the API has, anything else "unknown". Frames are
// `rendering`, `assembling`, `written` in docs/api.md (`waiting`, `running`, `done` accepted too).
std::string stateClass(const std::string& state) {
  static const char* known[] = {"queued",    "running",    "done",    "failed", "cancelled",
                                "waiting",   "rendering",  "assembling", "written"};
  for (const char* k : known)
    if (state == k) return state;
  return "unknown";
}

constexpr const char* kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:0;background:#f6f7f9;color:#1a202c}
header{background:#1a202c;color:#f7fafc;padding:10px 20px;display:flex;gap:18px;align-items:baseline;flex-wrap:wrap}
header h1{font-size:18px;margin:0}
main{padding:12px 20px;display:grid;grid-template-columns:minmax(0,1fr) 430px;gap:0 20px;align-items:start}
@media (max-width:1000px){main{grid-template-columns:minmax(0,1fr)}}
h2{font-size:16px;margin:18px 0 8px}
.job{background:#fff;border:1px solid #e2e8f0;border-radius:6px;padding:10px 14px;margin:0 0 12px}
.job h3{font-size:15px;margin:0 0 6px;display:flex;gap:10px;align-items:baseline}
.badge{font-size:12px;padding:1px 8px;border-radius:10px;color:#fff;background:#718096}
.badge.queued{background:#a0aec0}.badge.running{background:#2b6cb0}.badge.done{background:#2f855a}
.badge.failed{background:#c53030}.badge.cancelled{background:#4a5568}
.progress{height:14px;background:#e2e8f0;border-radius:7px;overflow:hidden}
.progress-bar{height:100%;background:#718096}
.job.queued .progress-bar{background:#a0aec0}.job.running .progress-bar{background:#2b6cb0}
.job.done .progress-bar{background:#2f855a}.job.failed .progress-bar{background:#c53030}
.job.cancelled .progress-bar{background:#4a5568}
.counts{margin:4px 0;color:#4a5568}
.error{color:#c53030;margin:4px 0}
.slab-map{border-collapse:collapse;width:100%;margin-top:6px}
.slab-map th{font-weight:normal;color:#4a5568;text-align:right;padding:2px 8px 2px 0;width:4em;white-space:nowrap}
.slab-map td{padding:2px 0}
.slabs{display:flex;height:18px;gap:1px}
.slab{display:block;min-width:2px;border-radius:2px}
.slab.running{outline:1px solid #b7791f}
td.thumb{width:72px;padding-left:8px}
td.thumb img{max-width:64px;max-height:36px;display:block;border:1px solid #cbd5e0}
.legend{display:flex;gap:12px;flex-wrap:wrap;align-items:center;color:#4a5568;font-size:12px;margin:6px 0 0}
.swatch{display:inline-block;width:12px;height:12px;border-radius:2px;vertical-align:middle;margin-right:4px}
table.workers{border-collapse:collapse;background:#fff;border:1px solid #e2e8f0;width:100%}
table.workers th,table.workers td{padding:4px 7px;border-bottom:1px solid #edf2f7;text-align:left;vertical-align:top}
table.workers th{font-weight:600;color:#4a5568;font-size:12px}
.worker-state{font-weight:600}.worker-state.busy{color:#2b6cb0}.worker-state.idle{color:#2f855a}
.worker-state.dead{color:#c53030}
tr.version-mismatch{background:#fff5f5}
.version-flag{display:inline-block;white-space:nowrap;color:#fff;background:#c53030;border-radius:3px;padding:0 6px;margin-top:2px;font-size:12px}
.empty{color:#718096}
#live{color:#a0aec0;font-size:12px}
)";

// Re-fetches the page and swaps its <main> in: the same rendering whatever the state, and no
// second renderer in JavaScript. A failed fetch (the master gone, a file:// page) leaves the
// page as it is and says so.
constexpr const char* kScript = R"(
(function(){
  var live=document.getElementById('live');
  function refresh(){
    fetch(location.href,{cache:'no-store'}).then(function(r){
      if(!r.ok) throw new Error('HTTP '+r.status);
      return r.text();
    }).then(function(html){
      var next=new DOMParser().parseFromString(html,'text/html');
      var main=next.getElementById('monitor'), head=next.getElementById('summary');
      if(main) document.getElementById('monitor').replaceWith(main);
      if(head) document.getElementById('summary').replaceWith(head);
      live.textContent='live, updated '+new Date().toLocaleTimeString();
    }).catch(function(e){ live.textContent='not updating ('+e.message+')'; });
  }
  setInterval(refresh,2000);
})();
)";

// A done slab's render time; 0 (or none) when the master does not know it (kept before a restart).
bool timeKnown(const json& slab) { return number(slab, "render_seconds") > 0; }

struct TimeRange {
  double fastest = 0, slowest = 0;
  bool any = false;
};

TimeRange renderTimes(const json& detail) {
  TimeRange r;
  for (const json& f : list(detail, "frames"))
    for (const json& s : list(f, "slabs")) {
      if (text(s, "state") != "done" || !timeKnown(s)) continue;
      const double t = number(s, "render_seconds");
      r.fastest = r.any ? std::min(r.fastest, t) : t;
      r.slowest = r.any ? std::max(r.slowest, t) : t;
      r.any = true;
    }
  return r;
}

// One slab cell: as wide as its rows, coloured by state (done: by time), what it is on hover.
void appendSlab(std::string& out, const json& slab, const TimeRange& times) {
  const std::string state = stateClass(text(slab, "state"));
  const double rows = std::max(1.0, number(slab, "rows"));
  const bool timed = state == "done" && timeKnown(slab);
  const std::string colour =
      timed ? renderTimeColour(number(slab, "render_seconds"), times.fastest, times.slowest) : slabStateColour(state);
  const double row0 = number(slab, "row0");
  std::string title = "slab " + count(number(slab, "index")) + ": rows " + count(row0) + "-" +
                      count(row0 + rows - 1) + ", " + state;
  if (has(slab, "worker")) title += " on " + text(slab, "worker");
  if (timed) title += ", " + seconds(number(slab, "render_seconds"));
  out += "<span class=\"slab " + state + "\" data-state=\"" + state + "\" style=\"flex:" + count(rows) +
         " 1 0;background:" + colour + "\" title=\"" + htmlEscape(title) + "\"></span>";
}

void appendLegend(std::string& out, const TimeRange& times) {
  out += "<div class=\"legend\"><span><i class=\"swatch\" style=\"background:" + std::string(kWaiting) +
         "\"></i>waiting</span><span><i class=\"swatch\" style=\"background:" + std::string(kRunning) +
         "\"></i>running</span>";
  if (times.any) {
    out += "<span>done, by render time: " + seconds(times.fastest);
    for (const char* c : kRenderTimeSteps) out += " <i class=\"swatch\" style=\"background:" + std::string(c) + "\"></i>";
    out += seconds(times.slowest) + "</span>";
  } else {
    out += "<span><i class=\"swatch\" style=\"background:" + std::string(kDoneUntimed) + "\"></i>done</span>";
  }
  out += "</div>";
}

void appendSlabMap(std::string& out, const std::string& job, const json& detail) {
  const json& frames = list(detail, "frames");
  if (frames.empty()) return;
  const TimeRange times = renderTimes(detail);
  out += "<table class=\"slab-map\">";
  for (const json& f : frames) {
    const std::string state = stateClass(text(f, "state"));
    const int32_t frameNumber = int32_t(std::clamp(number(f, "frame"), -2147483648.0, 2147483647.0));
    out += "<tr class=\"frame " + state + "\" data-frame=\"" + htmlEscape(text(f, "frame")) + "\"><th>frame " +
           htmlEscape(text(f, "frame")) + "</th><td><div class=\"slabs\">";
    for (const json& s : list(f, "slabs")) appendSlab(out, s, times);
    out += "</div></td><td class=\"thumb\">";
    // A frame just done may have no thumbnail yet (or none, if it failed): no broken image.
    if (const std::string url = thumbnailUrl(job, frameNumber); (state == "written" || state == "done") && !url.empty()) {
      out += "<a href=\"" + htmlEscape(url) + "\"><img src=\"" + htmlEscape(url) + "\" alt=\"frame " +
             htmlEscape(text(f, "frame")) + " of " + htmlEscape(job) +
             "\" loading=\"lazy\" onerror=\"this.style.display='none'\"></a>";
    }
    out += "</td></tr>";
  }
  out += "</table>";
  appendLegend(out, times);
}

void appendJob(std::string& out, const json& job, const std::map<std::string, const json*>& details) {
  const std::string id = text(job, "id");
  const std::string state = stateClass(text(job, "state"));
  const double slabsTotal = number(job, "slabs_total"), framesTotal = number(job, "frames_total");
  const double done = slabsTotal > 0 ? number(job, "slabs_done") / slabsTotal
                                     : (framesTotal > 0 ? number(job, "frames_done") / framesTotal : 0);
  const double percent = std::clamp(done * 100, 0.0, 100.0);
  out += "<article class=\"job " + state + "\" id=\"job-" + htmlEscape(id) + "\" data-job=\"" + htmlEscape(id) +
         "\"><h3><span class=\"job-id\">" + htmlEscape(id) + "</span><span class=\"badge " + state + "\">" +
         htmlEscape(text(job, "state")) + "</span>";
  if (!text(job, "owner").empty()) out += "<span class=\"owner\">" + htmlEscape(text(job, "owner")) + "</span>";
  out += "</h3><div class=\"progress\" role=\"progressbar\" aria-valuemin=\"0\" aria-valuemax=\"100\" aria-valuenow=\"" +
         fixed(percent, 1) + "\"><div class=\"progress-bar\" style=\"width:" + fixed(percent, 1) + "%\"></div></div>";
  out += "<p class=\"counts\">frames " + count(number(job, "frames_done")) + " / " + count(framesTotal) + " · slabs " +
         count(number(job, "slabs_done")) + " / " + count(slabsTotal) + " · " + fixed(percent, 1) + "%</p>";
  if (!text(job, "error").empty()) out += "<p class=\"error\">" + htmlEscape(text(job, "error")) + "</p>";
  if (auto it = details.find(id); it != details.end()) appendSlabMap(out, id, *it->second);
  out += "</article>";
}

void appendWorkers(std::string& out, const json& workers, const std::string& masterVersion) {
  const json& all = list(workers, "workers");
  out += "<section id=\"workers\"><h2>Workers</h2>";
  if (all.empty()) {
    out += "<p class=\"empty\">No worker has connected.</p></section>";
    return;
  }
  out += "<table class=\"workers\"><thead><tr><th>worker</th><th>state</th><th>slab</th><th>ISA</th><th>threads</th>"
         "<th>version</th></tr></thead><tbody>";
  for (const json& w : all) {
    const bool alive = flag(w, "alive"), busy = alive && has(w, "slab");
    const std::string state = !alive ? "dead" : busy ? "busy" : "idle";
    const std::string version = text(w, "version");
    const bool mismatch = !masterVersion.empty() && !sameVersion(version, masterVersion);
    out += std::string("<tr class=\"worker") + (mismatch ? " version-mismatch" : "") + "\" data-worker=\"" +
           htmlEscape(text(w, "id")) + "\"><td>" + htmlEscape(text(w, "id")) + "</td><td class=\"worker-state " +
           state + "\">" + state + "</td><td class=\"worker-slab\">" + (busy ? htmlEscape(text(w, "slab")) : "—") +
           "</td><td>" + htmlEscape(text(w, "isa")) + "</td><td>" + htmlEscape(text(w, "threads")) + "</td><td>" +
           (version.empty() ? "unknown" : htmlEscape(version));
    if (mismatch)
      out += "<span class=\"version-flag\" title=\"differs from the master's version, " + htmlEscape(masterVersion) +
             "\">≠ master " + htmlEscape(masterVersion) + "</span>";
    out += "</td></tr>";
  }
  out += "</tbody></table></section>";
}

// The header's line: what a glance needs (also swapped in by the refresh).
void appendSummary(std::string& out, const json& status, const json& jobs, const json& workers) {
  std::map<std::string, int> byState;
  for (const json& j : list(jobs, "jobs")) ++byState[stateClass(text(j, "state"))];
  int alive = 0, mismatched = 0;
  const std::string version = text(status, "version");
  for (const json& w : list(workers, "workers")) {
    alive += flag(w, "alive");
    mismatched += !version.empty() && !sameVersion(text(w, "version"), version);
  }
  out += "<span id=\"summary\">master " + htmlEscape(version.empty() ? "(version unknown)" : version) + " · up " +
         duration(number(status, "uptime_seconds")) + " · jobs: " + std::to_string(byState["running"]) +
         " running, " + std::to_string(byState["queued"]) + " queued, " + std::to_string(byState["done"]) + " done";
  if (byState["failed"]) out += ", " + std::to_string(byState["failed"]) + " failed";
  if (byState["cancelled"]) out += ", " + std::to_string(byState["cancelled"]) + " cancelled";
  out += " · workers: " + std::to_string(alive) + " alive";
  if (mismatched) out += " · <strong>" + std::to_string(mismatched) + " on another version</strong>";
  out += "</span>";
}

}  // namespace

std::string htmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string renderTimeColour(double seconds, double fastest, double slowest) {
  if (!(slowest > fastest)) return kRenderTimeSteps[0];
  const double at = std::clamp((seconds - fastest) / (slowest - fastest), 0.0, 1.0);
  return kRenderTimeSteps[std::min<size_t>(kRenderTimeSteps.size() - 1, size_t(at * kRenderTimeSteps.size()))];
}

std::string slabStateColour(const std::string& state) {
  if (state == "running") return kRunning;
  if (state == "done") return kDoneUntimed;
  return kWaiting;
}

std::string renderMonitorPage(const json& status, const json& jobs, const std::vector<json>& jobDetails,
                              const json& workers) {
  std::map<std::string, const json*> details;
  for (const json& d : jobDetails) details[text(d, "id")] = &d;
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>slabfarm monitor</title>"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
      "<noscript><meta http-equiv=\"refresh\" content=\"5\"></noscript><style>";
  out += kStyle;
  out += "</style></head><body><header><h1>slabfarm</h1>";
  appendSummary(out, status, jobs, workers);
  out += "<span id=\"live\">as of the page's load</span></header><main id=\"monitor\"><section id=\"jobs\"><h2>Jobs</h2>";
  const json& all = list(jobs, "jobs");
  if (all.empty()) out += "<p class=\"empty\">No job yet.</p>";
  // Every job still queued or running; of the ended, the most recent kEndedJobsShown (the
  // journal keeps hundreds: the page is re-rendered every 2 s for each viewer).
  size_t ended = 0;
  for (const json& j : all) ended += isEnded(text(j, "state"));
  size_t endedSkipped = ended > kEndedJobsShown ? ended - kEndedJobsShown : 0;
  const size_t hidden = endedSkipped;
  for (const json& j : all) {
    if (isEnded(text(j, "state")) && endedSkipped > 0) {
      --endedSkipped;
      continue;
    }
    appendJob(out, j, details);
  }
  if (hidden > 0)
    out += "<p class=\"empty\" id=\"older-jobs\">" + std::to_string(hidden) +
           " older ended jobs are not shown (/api/v1/jobs lists them).</p>";
  out += "</section>";
  appendWorkers(out, workers, text(status, "version"));
  out += "</main><script>";
  out += kScript;
  out += "</script></body></html>\n";
  return out;
}

}  // namespace slabfarm::master
