// iccProfile (slabfarm/icc_profile.h).
#include "slabfarm/icc_profile.h"

#include <lcms2.h>

#include <memory>
#include <string>

namespace slabfarm {
namespace {

struct ProfileCloser {
  void operator()(void* p) const { cmsCloseProfile(p); }
};
using Profile = std::unique_ptr<void, ProfileCloser>;

Profile linearSrgb() {
  // sRGB's (Rec. 709) primaries and D65 white point, as IEC 61966-2-1 gives them.
  const cmsCIExyY d65{0.3127, 0.3290, 1.0};
  const cmsCIExyYTRIPLE primaries{{0.64, 0.33, 1.0}, {0.30, 0.60, 1.0}, {0.15, 0.06, 1.0}};
  cmsToneCurve* linear = cmsBuildGamma(nullptr, 1.0);
  if (linear == nullptr) return nullptr;
  cmsToneCurve* curves[3] = {linear, linear, linear};
  Profile p(cmsCreateRGBProfile(&d65, &primaries, curves));
  cmsFreeToneCurve(linear);
  return p;
}

bool describe(cmsHPROFILE p, const char* text) {
  cmsMLU* mlu = cmsMLUalloc(nullptr, 1);
  if (mlu == nullptr) return false;
  const bool ok = cmsMLUsetASCII(mlu, "en", "US", text) && cmsWriteTag(p, cmsSigProfileDescriptionTag, mlu) &&
                  cmsWriteTag(p, cmsSigCopyrightTag, mlu);
  cmsMLUfree(mlu);
  return ok;
}

}  // namespace

Result<std::vector<uint8_t>> iccProfile(IccEncoding encoding) {
  const bool srgb = encoding == IccEncoding::kSrgb;
  const std::string name = srgb ? "sRGB IEC61966-2.1" : "Linear sRGB (gamma 1.0)";
  Profile p(srgb ? cmsCreate_sRGBProfile() : linearSrgb().release());
  if (!p || !describe(p.get(), name.c_str())) return Status::ioError("ICC profile '" + name + "': lcms2 could not build it");
  cmsUInt32Number size = 0;
  if (!cmsSaveProfileToMem(p.get(), nullptr, &size) || size < 128)
    return Status::ioError("ICC profile '" + name + "': lcms2 could not size it");
  std::vector<uint8_t> bytes(size);
  if (!cmsSaveProfileToMem(p.get(), bytes.data(), &size))
    return Status::ioError("ICC profile '" + name + "': lcms2 could not save it");
  // Header bytes 24..35: the creation date and time (six big-endian 16-bit numbers). A fixed
  // one keeps the file's bytes a function of the job alone.
  const uint16_t created[6] = {2026, 1, 1, 0, 0, 0};
  for (int i = 0; i < 6; ++i) {
    bytes[size_t(24 + 2 * i)] = uint8_t(created[i] >> 8);
    bytes[size_t(25 + 2 * i)] = uint8_t(created[i] & 0xFF);
  }
  return bytes;
}

}  // namespace slabfarm
