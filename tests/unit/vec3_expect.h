// expectNear for Vec3: the per-component gtest check the maths, camera and lighting tests share.
#pragma once

#include <gtest/gtest.h>

#include "slabfarm/math.h"

namespace slabfarm {

inline void expectNear(Vec3 a, Vec3 b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

}  // namespace slabfarm
