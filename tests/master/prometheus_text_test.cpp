// PrometheusText and Histogram: the exposition format's families (HELP and TYPE once, then the
// samples), label and HELP escaping, numbers, histogram buckets (cumulative, le="+Inf" = count).
#include "prometheus_text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace slabfarm::master {
namespace {

TEST(PrometheusText, ACounterIsItsHelpTypeAndOneSample) {
  PrometheusText t;
  t.counter("slabfarm_slabs_completed_total", "Slab results accepted.", 42);
  EXPECT_EQ(t.text(),
            "# HELP slabfarm_slabs_completed_total Slab results accepted.\n"
            "# TYPE slabfarm_slabs_completed_total counter\n"
            "slabfarm_slabs_completed_total 42\n");
}

TEST(PrometheusText, AGaugeFamilyHasOneHeaderAndASamplePerLabelSet) {
  PrometheusText t;
  t.gauge("slabfarm_jobs", "Jobs by state.", {{{{"state", "queued"}}, 1}, {{{"state", "done"}}, 3}});
  EXPECT_EQ(t.text(),
            "# HELP slabfarm_jobs Jobs by state.\n"
            "# TYPE slabfarm_jobs gauge\n"
            "slabfarm_jobs{state=\"queued\"} 1\n"
            "slabfarm_jobs{state=\"done\"} 3\n");
}

TEST(PrometheusText, LabelValuesAndHelpAreEscaped) {
  EXPECT_EQ(PrometheusText::escapeLabelValue("a\\b\"c\nd"), "a\\\\b\\\"c\\nd");
  EXPECT_EQ(PrometheusText::escapeHelp("a\\b\"c\nd"), "a\\\\b\"c\\nd");  // quotes stay in HELP
  PrometheusText t;
  t.gauge("g", "line one\nline two", {{{{"path", "C:\\out\"x\""}, {"k", "v"}}, 1}});
  EXPECT_EQ(t.text(),
            "# HELP g line one\\nline two\n"
            "# TYPE g gauge\n"
            "g{path=\"C:\\\\out\\\"x\\\"\",k=\"v\"} 1\n");
}

TEST(PrometheusText, NumbersAreExactAndShort) {
  EXPECT_EQ(PrometheusText::number(0), "0");
  EXPECT_EQ(PrometheusText::number(12345678901234), "12345678901234");
  EXPECT_EQ(PrometheusText::number(0.1), "0.1");
  EXPECT_EQ(PrometheusText::number(2.5), "2.5");
  EXPECT_EQ(PrometheusText::number(-0.25), "-0.25");
  EXPECT_EQ(PrometheusText::number(1.0 / 3.0), "0.3333333333333333");  // 16 digits read back the same
  EXPECT_EQ(PrometheusText::number(std::numeric_limits<double>::infinity()), "+Inf");
  EXPECT_EQ(PrometheusText::number(-std::numeric_limits<double>::infinity()), "-Inf");
  EXPECT_EQ(PrometheusText::number(std::nan("")), "NaN");
}

TEST(Histogram, CountsEachObservationInTheFirstBucketItFitsAndCumulates) {
  Histogram h({0.1, 1, 10});
  for (double v : {0.05, 0.1, 0.5, 1.0, 3.0, 20.0}) h.observe(v);
  EXPECT_EQ(h.count(), 6u);
  EXPECT_DOUBLE_EQ(h.sum(), 24.65);
  EXPECT_EQ(h.cumulativeCounts(), (std::vector<uint64_t>{2, 4, 5}));  // le is "less or equal"
}

TEST(PrometheusText, AHistogramHasBucketsUpToInfThenSumAndCount) {
  Histogram h({0.5, 2});
  h.observe(0.25);
  h.observe(1);
  h.observe(7);
  PrometheusText t;
  t.histogram("slabfarm_slab_render_seconds", "Render time.", h);
  EXPECT_EQ(t.text(),
            "# HELP slabfarm_slab_render_seconds Render time.\n"
            "# TYPE slabfarm_slab_render_seconds histogram\n"
            "slabfarm_slab_render_seconds_bucket{le=\"0.5\"} 1\n"
            "slabfarm_slab_render_seconds_bucket{le=\"2\"} 2\n"
            "slabfarm_slab_render_seconds_bucket{le=\"+Inf\"} 3\n"
            "slabfarm_slab_render_seconds_sum 8.25\n"
            "slabfarm_slab_render_seconds_count 3\n");
}

TEST(PrometheusText, AnEmptyHistogramStillListsEveryBucket) {
  PrometheusText t;
  t.histogram("h_seconds", "x", Histogram({1}));
  EXPECT_EQ(t.text(),
            "# HELP h_seconds x\n# TYPE h_seconds histogram\nh_seconds_bucket{le=\"1\"} 0\n"
            "h_seconds_bucket{le=\"+Inf\"} 0\nh_seconds_sum 0\nh_seconds_count 0\n");
}

}  // namespace
}  // namespace slabfarm::master
