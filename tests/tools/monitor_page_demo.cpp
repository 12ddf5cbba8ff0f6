// monitor_page_demo: the web monitor's page (master/src/monitor_page.h) from JSON documents in
// files, written to a file — so the page can be opened in a browser (tests/farm/test_monitor.py,
// docs/monitor.png) before and beside the master's HTTP side.
//   monitor_page_demo STATUS.json JOBS.json WORKERS.json OUT.html [JOB_DETAIL.json ...]
// The documents are /api/v1/status, /api/v1/jobs, /api/v1/workers and /api/v1/jobs/ID's
// (docs/api.md). Exit 1 with one line naming the file on a file that is missing or not JSON.
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monitor_page.h"

namespace {

bool readJson(const std::string& path, nlohmann::json* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::cerr << "monitor_page_demo: " << path << ": cannot open\n";
    return false;
  }
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  *out = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (out->is_discarded()) {
    std::cerr << "monitor_page_demo: " << path << ": not JSON\n";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::cerr << "usage: monitor_page_demo STATUS.json JOBS.json WORKERS.json OUT.html [JOB_DETAIL.json ...]\n";
    return 2;
  }
  nlohmann::json status, jobs, workers;
  if (!readJson(argv[1], &status) || !readJson(argv[2], &jobs) || !readJson(argv[3], &workers)) return 1;
  std::vector<nlohmann::json> details;
  for (int i = 5; i < argc; ++i) {
    details.emplace_back();
    if (!readJson(argv[i], &details.back())) return 1;
  }
  std::ofstream out(argv[4], std::ios::binary | std::ios::trunc);
  out << slabfarm::master::renderMonitorPage(status, jobs, details, workers);
  out.close();
  if (!out) {
    std::cerr << "monitor_page_demo: " << argv[4] << ": cannot write\n";
    return 1;
  }
  return 0;
}
