// PrometheusText (prometheus_text.h).
#include "prometheus_text.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace slabfarm::master {

std::string PrometheusText::escapeLabelValue(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string PrometheusText::escapeHelp(const std::string& help) {
  std::string out;
  for (char c : help) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string PrometheusText::number(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  char buf[64];
  // Whole numbers (counts, bytes) exactly as integers up to 2^53; the rest round-trip.
  if (value == std::floor(value) && std::fabs(value) < 9007199254740992.0)
    std::snprintf(buf, sizeof buf, "%.0f", value);
  else
    for (int digits = 1; digits <= 17; ++digits) {  // the shortest text that reads back the same
      std::snprintf(buf, sizeof buf, "%.*g", digits, value);
      if (std::strtod(buf, nullptr) == value) break;
    }
  return buf;
}

void PrometheusText::header(const std::string& name, const char* type, const std::string& help) {
  text_ += "# HELP " + name + " " + escapeHelp(help) + "\n";
  text_ += "# TYPE " + name + " " + type + "\n";
}

void PrometheusText::sample(const std::string& name, const std::vector<MetricLabel>& labels, double value) {
  text_ += name;
  if (!labels.empty()) {
    text_ += '{';
    for (size_t i = 0; i < labels.size(); ++i) {
      if (i > 0) text_ += ',';
      text_ += labels[i].name + "=\"" + escapeLabelValue(labels[i].value) + "\"";
    }
    text_ += '}';
  }
  text_ += " " + number(value) + "\n";
}

void PrometheusText::counter(const std::string& name, const std::string& help, double value) {
  header(name, "counter", help);
  sample(name, {}, value);
}

void PrometheusText::gauge(const std::string& name, const std::string& help, double value) {
  header(name, "gauge", help);
  sample(name, {}, value);
}

void PrometheusText::gauge(const std::string& name, const std::string& help, const std::vector<MetricSample>& samples) {
  header(name, "gauge", help);
  for (const MetricSample& s : samples) sample(name, s.labels, s.value);
}

void PrometheusText::histogram(const std::string& name, const std::string& help, const Histogram& h) {
  header(name, "histogram", help);
  const std::vector<uint64_t> counts = h.cumulativeCounts();
  for (size_t i = 0; i < counts.size(); ++i)
    sample(name + "_bucket", {{"le", number(h.upperBounds()[i])}}, double(counts[i]));
  sample(name + "_bucket", {{"le", "+Inf"}}, double(h.count()));
  sample(name + "_sum", {}, h.sum());
  sample(name + "_count", {}, double(h.count()));
}

}  // namespace slabfarm::master
