// PrometheusText: the Prometheus text exposition format (version 0.0.4), written in one place
// for the master's /metrics (docs/api.md, "Metrics"). Each call writes one whole metric family
// — its `# HELP` and `# TYPE` lines, then its samples — so a family is never split or given
// twice. Label values are escaped (\\, \", \n), HELP text too (\\, \n); numbers are written
// exactly (integers as integers, others in the shortest form that reads back the same, +Inf, NaN).
// Names are the caller's constants ([a-zA-Z_:][a-zA-Z0-9_:]*, counters ending in _total).
// Thread contract: a plain value; text() is const.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "histogram.h"

namespace slabfarm::master {

struct MetricLabel {
  std::string name, value;
};

struct MetricSample {
  std::vector<MetricLabel> labels;
  double value = 0;
};

class PrometheusText {
 public:
  void counter(const std::string& name, const std::string& help, double value);
  void gauge(const std::string& name, const std::string& help, double value);
  // A gauge with one sample per label set (e.g. slabfarm_jobs{state="queued"}).
  void gauge(const std::string& name, const std::string& help, const std::vector<MetricSample>& samples);
  // NAME_bucket{le="..."} for every bound and le="+Inf", NAME_sum, NAME_count.
  void histogram(const std::string& name, const std::string& help, const Histogram& h);

  const std::string& text() const { return text_; }

  // Exposed for the unit tests: a label value and a HELP text escaped, a sample value written.
  static std::string escapeLabelValue(const std::string& value);
  static std::string escapeHelp(const std::string& help);
  static std::string number(double value);

 private:
  void header(const std::string& name, const char* type, const std::string& help);
  void sample(const std::string& name, const std::vector<MetricLabel>& labels, double value);

  std::string text_;
};

}  // namespace slabfarm::master
