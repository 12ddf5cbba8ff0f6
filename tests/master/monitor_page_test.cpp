// The web monitor's page (monitor_page.h) from the JSON API's documents: escaping, job states
// and progress, the slab map's cells, widths and colours, thumbnails of finished frames, the
// workers' states and the version flag, documents of odd shapes. The page in a browser is
// tests/farm/test_monitor.py (headless Chromium).
#include "monitor_page.h"

#include <gtest/gtest.h>

#include <string>

namespace slabfarm::master {
namespace {

using nlohmann::json;

size_t occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

json status() { return {{"version", "0.9.0"}, {"uptime_seconds", 3725}}; }

json slab(int index, int row0, int rows, const char* state, json worker = nullptr, json seconds = nullptr) {
  return {{"index", index}, {"row0", row0},       {"rows", rows},
          {"state", state}, {"worker", worker}, {"render_seconds", seconds}};
}

// j1: running, frame 1 done (slabs of 1.0, 2.0 and 5.0 s), frame 2 running, frame 3 waiting.
json runningJob() {
  return {{"id", "j1"},        {"state", "running"}, {"frames_done", 1}, {"frames_total", 3},
          {"slabs_done", 4},   {"slabs_total", 10},  {"owner", "alice"}, {"error", ""},
          {"outputs", {"/out/f1.psd"}}};
}
json runningJobDetail() {
  json j = runningJob();
  j["frames"] = json::array(
      {{{"frame", 1},
        {"state", "done"},
        {"slabs", {slab(0, 0, 40, "done", "w1", 1.0), slab(1, 40, 20, "done", "w2", 2.0), slab(2, 60, 60, "done", "w1", 5.0)}}},
       {{"frame", 2},
        {"state", "running"},
        {"slabs", {slab(0, 0, 40, "done", "w2", 3.0), slab(1, 40, 20, "running", "w1"), slab(2, 60, 60, "waiting")}}},
       {{"frame", 3}, {"state", "waiting"}, {"slabs", {slab(0, 0, 40, "waiting"), slab(1, 40, 80, "waiting")}}}});
  return j;
}
json workers() {
  return {{"workers",
           {{{"id", "w1"}, {"alive", true}, {"isa", "AVX2"}, {"threads", 8}, {"slab", "j1/2/1"}, {"version", "0.9.0"}},
            {{"id", "w2"}, {"alive", true}, {"isa", "SSE4.2"}, {"threads", 4}, {"slab", nullptr}, {"version", "0.8.1"}},
            {{"id", "w3"}, {"alive", false}, {"isa", "AVX2"}, {"threads", 8}, {"slab", nullptr}, {"version", "0.9.0"}}}}};
}
std::string page() {
  return renderMonitorPage(status(), {{"jobs", {runningJob()}}}, {runningJobDetail()}, workers());
}

TEST(MonitorPage, HtmlEscapeReplacesTheFiveSpecialCharacters) {
  EXPECT_EQ(htmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(htmlEscape("plain ünïcode"), "plain ünïcode");
  EXPECT_EQ(htmlEscape(""), "");
}

TEST(MonitorPage, EveryStringFromTheDocumentsIsEscaped) {
  const std::string evil = "<img src=x onerror=alert(1)>\"'&";
  json job = runningJob();
  job["owner"] = evil;
  job["error"] = evil;
  job["state"] = evil;
  json detail = runningJobDetail();
  detail["frames"][0]["slabs"][0]["worker"] = evil;
  json w = workers();
  w["workers"][0]["id"] = evil;
  w["workers"][0]["isa"] = evil;
  w["workers"][0]["slab"] = evil;
  w["workers"][0]["version"] = evil;
  const std::string html = renderMonitorPage({{"version", evil}}, {{"jobs", {job}}}, {detail}, w);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("\"'&\""), std::string::npos);
  EXPECT_GE(occurrences(html, "&lt;img src=x onerror=alert(1)&gt;&quot;&#39;&amp;"), 8u);
  // An unknown state never reaches a class attribute as it is.
  EXPECT_NE(html.find("class=\"job unknown\""), std::string::npos);
}

TEST(MonitorPage, JobsShowTheirStateOwnerAndProgress) {
  const std::string html = page();
  EXPECT_NE(html.find("<article class=\"job running\" id=\"job-j1\" data-job=\"j1\">"), std::string::npos);
  EXPECT_NE(html.find("<span class=\"badge running\">running</span>"), std::string::npos);
  EXPECT_NE(html.find("alice"), std::string::npos);
  // 4 of 10 slabs.
  EXPECT_NE(html.find("aria-valuenow=\"40.0\""), std::string::npos);
  EXPECT_NE(html.find("class=\"progress-bar\" style=\"width:40.0%\""), std::string::npos);
  EXPECT_NE(html.find("frames 1 / 3 · slabs 4 / 10"), std::string::npos);
  EXPECT_NE(html.find("jobs: 1 running, 0 queued, 0 done"), std::string::npos);
  EXPECT_NE(html.find("up 1 h 2 min"), std::string::npos);
}

TEST(MonitorPage, EveryJobStateHasItsClassAndAFailedJobItsError) {
  json jobs = json::array();
  for (const char* s : {"queued", "running", "done", "failed", "cancelled"}) {
    json j = runningJob();
    j["id"] = std::string("j") + std::to_string(jobs.size() + 1);
    j["state"] = s;
    if (std::string(s) == "failed") j["error"] = "frame 2: disk full";
    jobs.push_back(j);
  }
  const std::string html = renderMonitorPage(status(), {{"jobs", jobs}}, {}, workers());
  for (const char* s : {"queued", "running", "done", "failed", "cancelled"})
    EXPECT_NE(html.find(std::string("class=\"job ") + s + "\""), std::string::npos) << s;
  EXPECT_NE(html.find("<p class=\"error\">frame 2: disk full</p>"), std::string::npos);
  EXPECT_EQ(occurrences(html, "<p class=\"error\">"), 1u);
  EXPECT_EQ(occurrences(html, "<table class=\"slab-map\">"), 0u);  // no detail: no map
}

TEST(MonitorPage, OnlyTheMostRecentEndedJobsAreShownAndEveryActiveOne) {
  json jobs = json::array();
  for (size_t i = 1; i <= kEndedJobsShown + 5; ++i) {
    json j = runningJob();
    j["id"] = "j" + std::to_string(i);
    j["state"] = i == 2 ? "running" : i == 3 ? "queued" : i % 2 ? "done" : "failed";
    jobs.push_back(j);
  }
  const std::string html = renderMonitorPage(status(), {{"jobs", jobs}}, {}, workers());
  EXPECT_EQ(occurrences(html, "<article class=\"job "), kEndedJobsShown + 2);
  EXPECT_NE(html.find("id=\"job-j2\""), std::string::npos);  // running, among the oldest
  EXPECT_NE(html.find("id=\"job-j3\""), std::string::npos);  // queued
  EXPECT_EQ(html.find("id=\"job-j1\""), std::string::npos);  // the oldest ended go first
  EXPECT_EQ(html.find("id=\"job-j5\""), std::string::npos);
  EXPECT_NE(html.find("id=\"job-j6\""), std::string::npos);
  EXPECT_NE(html.find("id=\"job-j" + std::to_string(kEndedJobsShown + 5) + "\""), std::string::npos);
  EXPECT_NE(html.find(">3 older ended jobs are not shown"), std::string::npos);
  EXPECT_EQ(page().find("older ended jobs"), std::string::npos);
}

TEST(MonitorPage, TheSlabMapHasARowPerFrameAndACellPerSlabAsWideAsItsRows) {
  const std::string html = page();
  EXPECT_EQ(occurrences(html, "<tr class=\"frame "), 3u);
  EXPECT_EQ(occurrences(html, "<span class=\"slab "), 8u);
  EXPECT_EQ(occurrences(html, "data-state=\"done\""), 4u);
  EXPECT_EQ(occurrences(html, "data-state=\"running\""), 1u);
  EXPECT_EQ(occurrences(html, "data-state=\"waiting\""), 3u);
  EXPECT_NE(html.find("style=\"flex:60 1 0;"), std::string::npos);
  EXPECT_NE(html.find("title=\"slab 1: rows 40-59, running on w1\""), std::string::npos);
  EXPECT_NE(html.find("title=\"slab 2: rows 60-119, done on w1, 5.00 s\""), std::string::npos);
}

TEST(MonitorPage, SlabsAreColouredByStateAndDoneOnesByRenderTime) {
  EXPECT_EQ(slabStateColour("waiting"), "#d5d9e0");
  EXPECT_EQ(slabStateColour("running"), "#f0b429");
  EXPECT_EQ(renderTimeColour(1.0, 1.0, 5.0), "#c7e9c0");  // fastest: lightest
  EXPECT_EQ(renderTimeColour(5.0, 1.0, 5.0), "#006d2c");  // slowest: darkest
  EXPECT_EQ(renderTimeColour(2.0, 1.0, 5.0), "#a1d99b");
  EXPECT_EQ(renderTimeColour(3.0, 3.0, 3.0), "#c7e9c0");  // one time: one colour
  const std::string html = page();
  // The job's done slabs took 1..5 s: 1.0 lightest, 5.0 darkest, waiting and running by state.
  EXPECT_NE(html.find("data-state=\"done\" style=\"flex:40 1 0;background:#c7e9c0\""), std::string::npos);
  EXPECT_NE(html.find("data-state=\"done\" style=\"flex:60 1 0;background:#006d2c\""), std::string::npos);
  EXPECT_NE(html.find("data-state=\"running\" style=\"flex:20 1 0;background:#f0b429\""), std::string::npos);
  EXPECT_NE(html.find("data-state=\"waiting\" style=\"flex:60 1 0;background:#d5d9e0\""), std::string::npos);
  // The legend names the range.
  EXPECT_NE(html.find("done, by render time: 1.00 s"), std::string::npos);
  EXPECT_NE(html.find("5.00 s</span>"), std::string::npos);
}

TEST(MonitorPage, FinishedFramesHaveAThumbnailOthersNone) {
  const std::string html = page();
  EXPECT_EQ(occurrences(html, "<img "), 1u);
  EXPECT_NE(html.find("<img src=\"thumbs/j1/1.png\" alt=\"frame 1 of j1\""), std::string::npos);
}

// docs/api.md's frame states: rendering, assembling, written (only written has a thumbnail);
// a render time of 0 is one the master does not know (a slab kept before a restart).
TEST(MonitorPage, TheApisFrameStatesAndUnknownTimes) {
  json detail = runningJobDetail();
  detail["frames"][0]["state"] = "written";
  detail["frames"][1]["state"] = "assembling";
  detail["frames"][2]["state"] = "rendering";
  detail["frames"][0]["slabs"][2]["render_seconds"] = 0;  // was the slowest, 5.0 s
  const std::string html = renderMonitorPage(status(), {{"jobs", {runningJob()}}}, {detail}, workers());
  EXPECT_NE(html.find("<tr class=\"frame written\" data-frame=\"1\">"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"frame assembling\" data-frame=\"2\">"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"frame rendering\" data-frame=\"3\">"), std::string::npos);
  EXPECT_EQ(occurrences(html, "<img "), 1u);
  EXPECT_NE(html.find("<img src=\"thumbs/j1/1.png\""), std::string::npos);
  EXPECT_NE(html.find("data-state=\"done\" style=\"flex:60 1 0;background:#74c476\""), std::string::npos);
  EXPECT_NE(html.find("done, by render time: 1.00 s"), std::string::npos);
  EXPECT_NE(html.find("3.00 s</span>"), std::string::npos);  // the slowest known now
}

TEST(MonitorPage, WorkersShowTheirStateSlabAndAVersionOtherThanTheMastersIsFlagged) {
  const std::string html = page();
  EXPECT_NE(html.find("data-worker=\"w1\"><td>w1</td><td class=\"worker-state busy\">busy</td>"
                      "<td class=\"worker-slab\">j1/2/1</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td class=\"worker-state idle\">idle</td>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"worker-state dead\">dead</td>"), std::string::npos);
  EXPECT_EQ(occurrences(html, "class=\"worker version-mismatch\""), 1u);
  EXPECT_NE(html.find("<tr class=\"worker version-mismatch\" data-worker=\"w2\">"), std::string::npos);
  EXPECT_NE(html.find("0.8.1<span class=\"version-flag\""), std::string::npos);
  EXPECT_NE(html.find("title=\"differs from the master's version, 0.9.0\">≠ master 0.9.0</span>"), std::string::npos);
  EXPECT_NE(html.find("<strong>1 on another version</strong>"), std::string::npos);
  EXPECT_NE(html.find("workers: 2 alive"), std::string::npos);
  // A worker's version is its build id, "slabfarm X": the same as the master's "X".
  json named = workers();
  for (json& w : named["workers"]) w["version"] = "slabfarm " + w["version"].get<std::string>();
  const std::string prefixed = renderMonitorPage(status(), {{"jobs", {runningJob()}}}, {}, named);
  EXPECT_EQ(occurrences(prefixed, "class=\"worker version-mismatch\""), 1u);
  EXPECT_NE(prefixed.find("<tr class=\"worker version-mismatch\" data-worker=\"w2\">"), std::string::npos);
  // A master that says no version flags nobody.
  EXPECT_EQ(renderMonitorPage({}, {{"jobs", {runningJob()}}}, {}, workers()).find("class=\"version-flag\""), std::string::npos);
}

TEST(MonitorPage, IsWholeWithoutTheNetworkAndRefreshesItself) {
  const std::string html = page();
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src=\"//"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_NE(html.find("setInterval(refresh,2000)"), std::string::npos);
  EXPECT_NE(html.find("<noscript><meta http-equiv=\"refresh\" content=\"5\"></noscript>"), std::string::npos);
}

TEST(MonitorPage, DocumentsOfOddShapesNeverThrow) {
  const json odd[] = {json(), json::array(), json(3), json("x"), json::object(),
                      json{{"jobs", 5}}, json{{"workers", {1, "a", nullptr}}},
                      json{{"jobs", {{{"id", 7}, {"frames_total", "many"}, {"slabs_total", -1}}}}}};
  for (const json& a : odd)
    for (const json& b : odd) {
      std::string html;
      EXPECT_NO_THROW(html = renderMonitorPage(a, b, {a, b}, b));
      EXPECT_NE(html.find("</html>"), std::string::npos);
    }
  EXPECT_NE(renderMonitorPage({}, {}, {}, {}).find("No job yet."), std::string::npos);
  EXPECT_NE(renderMonitorPage({}, {}, {}, {}).find("No worker has connected."), std::string::npos);
}

// The API's documents are nlohmann::ordered_json: they convert on the call.
TEST(MonitorPage, TakesTheApisOrderedDocuments) {
  const nlohmann::ordered_json jobs = {{"jobs", {{{"id", "j4"}, {"state", "done"}}}}};
  EXPECT_NE(renderMonitorPage(nlohmann::ordered_json{{"version", "1"}}, jobs, {}, nlohmann::ordered_json::object())
                .find("id=\"job-j4\""),
            std::string::npos);
}

}  // namespace
}  // namespace slabfarm::master
