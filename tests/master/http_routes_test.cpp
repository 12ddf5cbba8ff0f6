// HttpRoutes without a socket: read-only (405), the bearer token (401, constant-time compare),
// the documents from a published snapshot (status, jobs, one job, workers, /metrics), 404s;
// the bind rule for --http (bind_safety.h) and the token file's checks.
#include "http_routes.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "bearer_token.h"
#include "bind_safety.h"
#include "http_server.h"

namespace slabfarm::master {
namespace {

using nlohmann::json;

std::shared_ptr<MasterSnapshot> aSnapshot() {
  auto s = std::make_shared<MasterSnapshot>();
  s->version = "9.8.7";
  s->endpoint = "tcp://127.0.0.1:7450";
  auto job = std::make_shared<v1::JobStatus>();
  job->set_job_id("j1");
  job->set_state(v1::JobStatus::RUNNING);
  job->set_frames_total(1);
  job->set_slabs_total(2);
  job->set_slabs_done(1);
  job->set_owner("ana");
  v1::FrameProgress* f = job->add_frames();
  f->set_frame(1);
  f->set_state(v1::FrameProgress::RENDERING);
  v1::SlabProgress* done = f->add_slabs();
  done->set_index(0);
  done->set_rows(8);
  done->set_state(v1::SlabProgress::DONE);
  done->set_worker("w1");
  done->set_render_seconds(0.5);
  v1::SlabProgress* running = f->add_slabs();
  running->set_index(1);
  running->set_row0(8);
  running->set_rows(6);
  running->set_state(v1::SlabProgress::RUNNING);
  running->set_worker("w1");
  s->jobs.push_back(job);
  v1::WorkerStatus w;
  w.mutable_hello()->set_worker_id("w1");
  w.mutable_hello()->set_isa("avx2");
  w.set_alive(true);
  w.add_slabs("j1/1/1");
  s->workers.push_back(w);
  s->queueDepth = 0;
  s->metrics.slabsCompleted = 1;
  s->metrics.slabRenderSeconds.observe(0.5);
  s->wire.received = 1000;
  s->wire.sent = 2000;
  return s;
}

struct Routes {
  SnapshotBoard board;
  HttpRoutes routes;
  explicit Routes(std::string token = {}) : routes(board, std::move(token)) { board.publish(aSnapshot()); }
  HttpReply get(const std::string& path, const std::string& auth = {}) const { return routes.answer({"GET", path, auth}); }
};

TEST(HttpRoutes, OnlyGetAndHeadAreAnswered) {
  Routes r;
  for (const char* method : {"POST", "PUT", "DELETE", "PATCH", "OPTIONS"}) {
    SCOPED_TRACE(method);
    const HttpReply reply = r.routes.answer({method, "/api/v1/jobs", ""});
    EXPECT_EQ(reply.status, 405);
    ASSERT_EQ(reply.headers.size(), 1u);
    EXPECT_EQ(reply.headers[0].first, "Allow");
    EXPECT_EQ(reply.headers[0].second, "GET, HEAD");
    EXPECT_TRUE(json::parse(reply.body).contains("error"));
  }
  EXPECT_EQ(r.routes.answer({"HEAD", "/api/v1/jobs", ""}).status, 200);
}

TEST(HttpRoutes, WithATokenEveryRequestNeedsItsBearerHeader) {
  Routes r("s3cret-token");
  EXPECT_EQ(r.get("/api/v1/jobs").status, 401);
  EXPECT_EQ(r.get("/api/v1/jobs", "Bearer wrong-token!").status, 401);
  EXPECT_EQ(r.get("/api/v1/jobs", "Bearer s3cret-toke").status, 401);
  EXPECT_EQ(r.get("/api/v1/jobs", "Bearer s3cret-token2").status, 401);
  EXPECT_EQ(r.get("/api/v1/jobs", "bearer s3cret-token").status, 401);
  EXPECT_EQ(r.routes.answer({"POST", "/api/v1/jobs", ""}).status, 401) << "401 before anything else";
  const HttpReply refused = r.get("/metrics");
  ASSERT_EQ(refused.headers.size(), 1u);
  EXPECT_EQ(refused.headers[0].first, "WWW-Authenticate");
  EXPECT_EQ(r.get("/api/v1/jobs", "Bearer s3cret-token").status, 200);
  EXPECT_EQ(r.get("/metrics", "Bearer s3cret-token").status, 200);
}

TEST(HttpRoutes, TheDocumentsComeFromTheSnapshot) {
  Routes r;
  const json status = json::parse(r.get("/api/v1/status").body);
  EXPECT_EQ(status["version"], "9.8.7");
  EXPECT_EQ(status["jobs_total"], 1);
  EXPECT_EQ(status["jobs_by_state"]["running"], 1);
  EXPECT_EQ(status["workers_alive"], 1);
  const json jobs = json::parse(r.get("/api/v1/jobs").body);
  ASSERT_EQ(jobs["jobs"].size(), 1u);
  EXPECT_EQ(jobs["jobs"][0]["id"], "j1");
  EXPECT_EQ(jobs["jobs"][0]["owner"], "ana");
  EXPECT_FALSE(jobs["jobs"][0].contains("frames")) << "the list stays small";
  const json job = json::parse(r.get("/api/v1/jobs/j1").body);
  ASSERT_EQ(job["frames"].size(), 1u);
  const json& slabs = job["frames"][0]["slabs"];
  ASSERT_EQ(slabs.size(), 2u);
  EXPECT_EQ(slabs[0]["state"], "done");
  EXPECT_EQ(slabs[0]["render_seconds"], 0.5);
  EXPECT_EQ(slabs[1]["state"], "running");
  EXPECT_EQ(slabs[1]["row0"], 8);
  EXPECT_EQ(slabs[1]["rows"], 6);
  EXPECT_TRUE(slabs[1]["render_seconds"].is_null());
  const json workers = json::parse(r.get("/api/v1/workers").body);
  EXPECT_EQ(workers["workers"][0]["slab"], "j1/1/1");
  EXPECT_EQ(workers["workers"][0]["isa"], "avx2");
  const HttpReply metrics = r.get("/metrics");
  EXPECT_EQ(metrics.contentType, "text/plain; version=0.0.4; charset=utf-8");
  EXPECT_NE(metrics.body.find("slabfarm_jobs{state=\"running\"} 1\n"), std::string::npos) << metrics.body;
  EXPECT_NE(metrics.body.find("slabfarm_bytes_sent_total 2000\n"), std::string::npos);
  EXPECT_NE(metrics.body.find("slabfarm_slab_render_seconds_bucket{le=\"0.5\"} 1\n"), std::string::npos);
}

TEST(HttpRoutes, TheRootIsTheMonitorPageOfTheSnapshot) {
  Routes r;
  const HttpReply page = r.get("/");
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.contentType, "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("<html"), std::string::npos);
  EXPECT_EQ(r.routes.answer({"GET", "/", "", }).body, page.body);  // the same snapshot, the same page
}

TEST(HttpRoutes, AnUnknownJobOrPathIs404Json) {
  Routes r;
  const HttpReply job = r.get("/api/v1/jobs/j99");
  EXPECT_EQ(job.status, 404);
  EXPECT_EQ(json::parse(job.body)["error"], "job j99: unknown");
  EXPECT_EQ(r.get("/api/v2/jobs").status, 404);
  EXPECT_EQ(r.get("/thumbs/../journal.db").status, 404);  // thumbnail_spool refuses the path
  const HttpReply bad = r.get("/api/v1/jobs/\xff\xfe");  // not UTF-8: still one JSON answer
  EXPECT_EQ(bad.status, 404);
  EXPECT_TRUE(json::parse(bad.body).contains("error"));
}

TEST(HttpRoutes, BeforeAnySnapshotTheDocumentsAreEmpty) {
  SnapshotBoard board;
  HttpRoutes routes(board, "");
  EXPECT_EQ(json::parse(routes.answer({"GET", "/api/v1/jobs", ""}).body)["jobs"].size(), 0u);
}

TEST(HttpBindSafety, OffLoopbackNeedsATokenUnlessInsecure) {
  std::string warning;
  EXPECT_TRUE(checkHttpBindSafety("127.0.0.1:0", false, false, warning).isOk());
  EXPECT_TRUE(checkHttpBindSafety("localhost:8080", false, false, warning).isOk());
  EXPECT_TRUE(checkHttpBindSafety("[::1]:8080", false, false, warning).isOk());
  const Status refused = checkHttpBindSafety("0.0.0.0:8080", false, false, warning);
  EXPECT_FALSE(refused.isOk());
  EXPECT_NE(refused.message().find("--http-token"), std::string::npos) << refused.message();
  EXPECT_TRUE(checkHttpBindSafety("0.0.0.0:8080", true, false, warning).isOk());
  EXPECT_TRUE(warning.empty());
  EXPECT_TRUE(checkHttpBindSafety("0.0.0.0:8080", false, true, warning).isOk());
  EXPECT_NE(warning.find("WITHOUT a token"), std::string::npos);
}

TEST(HttpAddress, ParsesHostAndPortAndNamesWhatIsWrong) {
  Result<HttpAddress> a = parseHttpAddress("[::1]:8080");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.value().host, "::1");
  EXPECT_EQ(a.value().port, 8080);
  EXPECT_EQ(parseHttpAddress("127.0.0.1:0").value().port, 0);
  for (const char* bad : {"127.0.0.1", ":80", "127.0.0.1:", "127.0.0.1:http", "127.0.0.1:70000", "[::1:80"}) {
    SCOPED_TRACE(bad);
    Result<HttpAddress> r = parseHttpAddress(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().message().rfind(std::string("--http ") + bad + ": ", 0), 0u) << r.status().message();
  }
}

TEST(BearerToken, IsTheFilesFirstLineAndIsChecked) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "bearer_token_test";
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
    return dir / name;
  };
  Result<std::string> ok = readBearerToken(write("ok", "abc-123_XYZ  \nignored\n"));
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok.value(), "abc-123_XYZ");
  EXPECT_FALSE(readBearerToken(write("empty", "\n")).ok());
  EXPECT_FALSE(readBearerToken(write("space", "two words\n")).ok());
  EXPECT_FALSE(readBearerToken(write("big", std::string(kMaxBearerTokenBytes + 1, 'a'))).ok());
  const Status missing = readBearerToken(dir / "missing").status();
  EXPECT_NE(missing.message().find("--http-token " + (dir / "missing").string()), std::string::npos);
  EXPECT_TRUE(bearerMatches("Bearer t0k", "t0k"));
  EXPECT_FALSE(bearerMatches("Bearer ", ""));
  EXPECT_FALSE(bearerMatches("", "t0k"));
}

}  // namespace
}  // namespace slabfarm::master
