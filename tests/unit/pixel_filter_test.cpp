// Pixel filters: parsing and its errors, the guard-band formula, shape properties, and the 1-D
// weights cross-checked against OpenImageIO 2.4's Filter2D (the reference: OIIO is not ours).
#include "slabfarm/pixel_filter.h"

#include <OpenImageIO/filter.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace slabfarm {
namespace {

constexpr PixelFilterKind kAllKinds[] = {PixelFilterKind::kBox, PixelFilterKind::kTriangle,
                                         PixelFilterKind::kGaussian, PixelFilterKind::kMitchell,
                                         PixelFilterKind::kBlackmanHarris};

PixelFilter parsed(const char* text) {
  Result<PixelFilter> r = parsePixelFilter(text);
  EXPECT_TRUE(r.ok()) << text << ": " << r.status().message();
  return r.ok() ? r.value() : PixelFilter();
}

std::string parseError(const char* text) {
  Result<PixelFilter> r = parsePixelFilter(text);
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? std::string() : r.status().message();
}

TEST(PixelFilter, ParsesNamesWithDefaultAndGivenWidths) {
  EXPECT_EQ(parsed("box").kind(), PixelFilterKind::kBox);
  EXPECT_EQ(parsed("box").width(), 1.0f);
  EXPECT_EQ(parsed("triangle").width(), 2.0f);
  EXPECT_EQ(parsed("gaussian").width(), 3.0f);
  EXPECT_EQ(parsed("mitchell").width(), 4.0f);
  EXPECT_EQ(parsed("blackman-harris").kind(), PixelFilterKind::kBlackmanHarris);
  EXPECT_EQ(parsed("blackman-harris").width(), 3.0f);
  EXPECT_EQ(parsed("mitchell:4").kind(), PixelFilterKind::kMitchell);
  EXPECT_EQ(parsed("mitchell:6").width(), 6.0f);
  EXPECT_EQ(parsed("gaussian:2.5").width(), 2.5f);
  EXPECT_EQ(parsed("box:16").width(), 16.0f);
  EXPECT_EQ(parsed("triangle:1").width(), 1.0f);
  // toString reads back to the same filter.
  for (const char* text : {"box", "mitchell:4.5", "blackman-harris:3", "gaussian:1.25"}) {
    const PixelFilter f = parsed(text);
    const PixelFilter back = parsed(f.toString().c_str());
    EXPECT_EQ(back.kind(), f.kind()) << text;
    EXPECT_EQ(back.width(), f.width()) << text;
  }
  EXPECT_EQ(parsed("mitchell").toString(), "mitchell:4");
}

TEST(PixelFilter, ParseErrorsNameTheText) {
  EXPECT_EQ(parseError("mitchel:4"),
            "filter 'mitchel:4': unknown filter 'mitchel' (box, triangle, gaussian, mitchell, "
            "blackman-harris)");
  EXPECT_EQ(parseError("mitchell:"), "filter 'mitchell:': width '' is not a number");
  EXPECT_EQ(parseError("mitchell:four"), "filter 'mitchell:four': width 'four' is not a number");
  EXPECT_EQ(parseError("mitchell:4px"), "filter 'mitchell:4px': width '4px' is not a number");
  EXPECT_EQ(parseError("box:0.5"), "filter 'box:0.5': width 0.5 out of range [1, 16] pixels");
  EXPECT_EQ(parseError("box:17"), "filter 'box:17': width 17 out of range [1, 16] pixels");
  for (const char* text : {"", "Mitchell", " box", "box ", "box:nan", "box:inf", "box:-2"}) {
    EXPECT_NE(parseError(text).find("filter '" + std::string(text) + "'"), std::string::npos)
        << text;
  }
  Result<PixelFilter> direct = PixelFilter::create(PixelFilterKind::kGaussian, 0.0f);
  ASSERT_FALSE(direct.ok());
  EXPECT_EQ(direct.status().message(), "filter gaussian: width 0 out of range [1, 16] pixels");
}

TEST(PixelFilter, GuardRowsAreCeilOfSTimesRadiusMinusHalf) {
  // docs/anti-aliasing.md: box 0; tent S/2; gaussian and blackman-harris width 3: S;
  // mitchell width 4: 1.5 S.
  for (int s = 1; s <= 8; ++s) {
    EXPECT_EQ(guardSubpixelRows(parsed("box"), s), 0);
    EXPECT_EQ(guardSubpixelRows(parsed("triangle"), s), (s + 1) / 2);
    EXPECT_EQ(guardSubpixelRows(parsed("gaussian"), s), s);
    EXPECT_EQ(guardSubpixelRows(parsed("blackman-harris"), s), s);
    EXPECT_EQ(guardSubpixelRows(parsed("mitchell"), s), (3 * s + 1) / 2);
  }
  EXPECT_EQ(guardSubpixelRows(parsed("box:1.5"), 2), 1);
  EXPECT_EQ(guardSubpixelRows(parsed("box:2"), 3), 2);
  EXPECT_EQ(guardSubpixelRows(parsed("mitchell:16"), 8), 60);
}

TEST(PixelFilter, GuardRowsHoldEveryNonZeroTap) {
  // The sub-pixel row j rows outside a pixel (j >= 1) sits 1/2 + (j - 1/2)/S from its centre:
  // past the guard band it must weigh nothing.
  for (PixelFilterKind kind : kAllKinds) {
    for (float width : {1.0f, 1.5f, 2.0f, 3.0f, 4.0f, 5.3f, 16.0f}) {
      const PixelFilter f = PixelFilter::create(kind, width).value();
      for (int s = 1; s <= 8; ++s) {
        const int g = guardSubpixelRows(f, s);
        for (int j = g + 1; j <= g + 4; ++j) {
          const double x = 0.5 + (j - 0.5) / s;
          EXPECT_EQ(f.weight(x), 0.0) << f.toString() << " S " << s << " j " << j;
          EXPECT_EQ(f.weight(-x), 0.0) << f.toString() << " S " << s << " j " << j;
        }
      }
    }
  }
}

TEST(PixelFilter, ShapeProperties) {
  for (PixelFilterKind kind : kAllKinds) {
    for (float width : {1.0f, 2.5f, 4.0f}) {
      const PixelFilter f = PixelFilter::create(kind, width).value();
      const double r = f.radius();
      EXPECT_EQ(f.weight(r * 1.0001), 0.0) << f.toString();
      EXPECT_EQ(f.weight(-r * 1.0001 - 3), 0.0) << f.toString();
      for (double x = 0; x <= r; x += r / 37) {
        EXPECT_EQ(f.weight(x), f.weight(-x)) << f.toString() << " x " << x;
        EXPECT_LE(f.weight(x), f.weight(0) + 1e-12) << f.toString() << " x " << x;
      }
      EXPECT_GT(f.weight(0), 0.0);
    }
  }
  const PixelFilter mitchell = parsed("mitchell");
  EXPECT_NEAR(mitchell.weight(0), 8.0 / 9.0, 1e-12);  // (6 - 2B)/6 with B = 1/3
  EXPECT_LT(mitchell.weight(1.5), 0.0);               // the negative lobe, kept
  EXPECT_NEAR(parsed("triangle").weight(0.25), 0.75, 1e-12);
  EXPECT_NEAR(parsed("gaussian").weight(0.75), std::exp(-0.5), 1e-12);  // sigma = r/2
  EXPECT_NEAR(parsed("blackman-harris").weight(0), 1.0, 1e-12);
  EXPECT_EQ(parsed("box").weight(0.5), 1.0);  // the edge belongs to the box, as in OIIO
}

// OIIO's Filter2D by name, destroyed with its own destroy().
struct OiioFilterDeleter {
  void operator()(OIIO::Filter2D* f) const { OIIO::Filter2D::destroy(f); }
};
using OiioFilter = std::unique_ptr<OIIO::Filter2D, OiioFilterDeleter>;

TEST(PixelFilter, DefaultWidthsAreOiiosRecommendedWidths) {
  for (PixelFilterKind kind : kAllKinds) {
    bool found = false;
    for (int i = 0; i < OIIO::Filter2D::num_filters(); ++i) {
      const OIIO::FilterDesc& d = OIIO::Filter2D::get_filterdesc(i);
      if (std::string(d.name) != pixelFilterKindName(kind)) continue;
      found = true;
      EXPECT_EQ(d.width, defaultPixelFilterWidth(kind)) << d.name;
      EXPECT_TRUE(d.separable) << d.name;
    }
    EXPECT_TRUE(found) << pixelFilterKindName(kind);
  }
}

TEST(PixelFilter, WeightsMatchOiioFilter2D) {
  for (PixelFilterKind kind : kAllKinds) {
    const PixelFilter f = PixelFilter::withDefaultWidth(kind);
    OiioFilter oiio(OIIO::Filter2D::create(pixelFilterKindName(kind), f.width(), f.width()));
    ASSERT_NE(oiio, nullptr) << pixelFilterKindName(kind);
    ASSERT_TRUE(oiio->separable());
    // A dense grid over the support and past it, plus every sub-pixel offset the resolver
    // uses at S = 1..8: (t + 1/2)/S - 1/2 for the taps t of the guard band.
    std::vector<float> xs;
    for (int i = -400; i <= 400; ++i) xs.push_back(float(i) / 128.0f);
    for (int s = 1; s <= 8; ++s) {
      const int g = guardSubpixelRows(f, s);
      for (int t = -g; t < s + g; ++t) xs.push_back(float((t + 0.5) / s - 0.5));
    }
    // OIIO's gaussian uses fast_exp (at most 230 ulp off); the others agree to float rounding.
    const double tolerance = kind == PixelFilterKind::kGaussian ? 3e-5 : 2e-6;
    double worst = 0;
    for (float x : xs) {
      const double ours = f.weight(double(x));
      worst = std::max(worst, std::fabs(ours - double(oiio->xfilt(x))));
      EXPECT_NEAR(ours, oiio->xfilt(x), tolerance) << f.toString() << " x " << x;
      EXPECT_NEAR(ours, oiio->yfilt(x), tolerance) << f.toString() << " y " << x;
      // Separable: the 2-D weight is the product of the 1-D ones.
      EXPECT_NEAR(ours * f.weight(0.375), (*oiio)(x, 0.375f), tolerance) << f.toString();
    }
    RecordProperty(std::string("worst_") + pixelFilterKindName(kind), std::to_string(worst));
  }
}

}  // namespace
}  // namespace slabfarm
