// Small float vector, quaternion and matrix types for the scene model and the renderer.
//
// Conventions: right-handed, column vectors (p' = M * p), Mat4 stored column-major like glTF
// (m[c * 4 + r] is row r of column c), quaternions (x, y, z, w) as in glTF, angles in radians.
// A TRS transform is M = T * R * S. Plain values: no ownership, no shared state, thread-safe.
#pragma once

#include <cmath>

namespace slabfarm {

struct Vec2 {
  float x = 0, y = 0;
};

struct Vec3 {
  float x = 0, y = 0, z = 0;
  float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

struct Vec4 {
  float x = 0, y = 0, z = 0, w = 0;
};

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3 operator*(float s, Vec3 a) { return a * s; }
inline Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline Vec3 operator/(Vec3 a, float s) { return {a.x / s, a.y / s, a.z / s}; }
inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
// Unit vector along a; a zero vector stays zero (callers decide what that means).
inline Vec3 normalize(Vec3 a) {
  const float l = length(a);
  return l > 0 ? a / l : a;
}
inline Vec3 minVec(Vec3 a, Vec3 b) { return {std::fmin(a.x, b.x), std::fmin(a.y, b.y), std::fmin(a.z, b.z)}; }
inline Vec3 maxVec(Vec3 a, Vec3 b) { return {std::fmax(a.x, b.x), std::fmax(a.y, b.y), std::fmax(a.z, b.z)}; }
inline bool isFinite(Vec3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// Unit quaternion rotation (x, y, z, w); identity by default.
struct Quat {
  float x = 0, y = 0, z = 0, w = 1;
};

inline Quat operator*(Quat a, Quat b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
inline Quat normalize(Quat q) {
  const float l = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return l > 0 ? Quat{q.x / l, q.y / l, q.z / l, q.w / l} : Quat{};
}
inline Quat quatFromAxisAngle(Vec3 axis, float angle) {
  const Vec3 a = normalize(axis) * std::sin(angle * 0.5f);
  return {a.x, a.y, a.z, std::cos(angle * 0.5f)};
}
inline Vec3 rotate(Quat q, Vec3 v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = 2.0f * cross(u, v);
  return v + q.w * t + cross(u, t);
}
// Shortest-arc spherical interpolation; falls back to normalised lerp for nearly equal rotations.
inline Quat slerp(Quat a, Quat b, float t) {
  float c = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  if (c < 0) {
    b = {-b.x, -b.y, -b.z, -b.w};
    c = -c;
  }
  float wa = 1 - t, wb = t;
  if (c < 0.9995f) {
    const float th = std::acos(c), s = std::sin(th);
    wa = std::sin((1 - t) * th) / s;
    wb = std::sin(t * th) / s;
  }
  return normalize(Quat{wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w});
}

struct Mat4 {
  float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // column-major, identity
  float& at(int row, int col) { return m[col * 4 + row]; }
  float at(int row, int col) const { return m[col * 4 + row]; }
};

inline Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a.at(rr, k) * b.at(k, c);
      r.at(rr, c) = s;
    }
  return r;
}
inline Vec3 transformPoint(const Mat4& a, Vec3 p) {
  return {a.at(0, 0) * p.x + a.at(0, 1) * p.y + a.at(0, 2) * p.z + a.at(0, 3),
          a.at(1, 0) * p.x + a.at(1, 1) * p.y + a.at(1, 2) * p.z + a.at(1, 3),
          a.at(2, 0) * p.x + a.at(2, 1) * p.y + a.at(2, 2) * p.z + a.at(2, 3)};
}
// Direction (w = 0): no translation. Normals need the inverse transpose instead.
inline Vec3 transformVector(const Mat4& a, Vec3 v) {
  return {a.at(0, 0) * v.x + a.at(0, 1) * v.y + a.at(0, 2) * v.z,
          a.at(1, 0) * v.x + a.at(1, 1) * v.y + a.at(1, 2) * v.z,
          a.at(2, 0) * v.x + a.at(2, 1) * v.y + a.at(2, 2) * v.z};
}
inline Vec3 translationOf(const Mat4& a) { return {a.at(0, 3), a.at(1, 3), a.at(2, 3)}; }

// M = T * R * S.
inline Mat4 trsMatrix(Vec3 t, Quat q, Vec3 s) {
  const float x = q.x, y = q.y, z = q.z, w = q.w;
  Mat4 r;
  r.at(0, 0) = (1 - 2 * (y * y + z * z)) * s.x;
  r.at(1, 0) = (2 * (x * y + z * w)) * s.x;
  r.at(2, 0) = (2 * (x * z - y * w)) * s.x;
  r.at(0, 1) = (2 * (x * y - z * w)) * s.y;
  r.at(1, 1) = (1 - 2 * (x * x + z * z)) * s.y;
  r.at(2, 1) = (2 * (y * z + x * w)) * s.y;
  r.at(0, 2) = (2 * (x * z + y * w)) * s.z;
  r.at(1, 2) = (2 * (y * z - x * w)) * s.z;
  r.at(2, 2) = (1 - 2 * (x * x + y * y)) * s.z;
  r.at(0, 3) = t.x;
  r.at(1, 3) = t.y;
  r.at(2, 3) = t.z;
  return r;
}

// A frame whose -Z points along `forward` and +Y towards `up` (cameras and lights look down -Z).
// REQUIRES: forward non-zero; an up parallel to forward is replaced by a perpendicular one.
inline Mat4 lookAlong(Vec3 position, Vec3 forward, Vec3 up) {
  const Vec3 z = -normalize(forward);
  Vec3 x = cross(up, z);
  if (length(x) < 1e-6f) x = cross(std::fabs(z.y) < 0.9f ? Vec3{0, 1, 0} : Vec3{1, 0, 0}, z);
  x = normalize(x);
  const Vec3 y = cross(z, x);
  Mat4 r;
  for (int i = 0; i < 3; ++i) {
    r.at(i, 0) = x[i];
    r.at(i, 1) = y[i];
    r.at(i, 2) = z[i];
    r.at(i, 3) = position[i];
  }
  return r;
}

// Determinant of the upper-left 3x3 (negative: the transform mirrors, so flip the winding).
inline float determinant3(const Mat4& a) {
  return a.at(0, 0) * (a.at(1, 1) * a.at(2, 2) - a.at(1, 2) * a.at(2, 1)) -
         a.at(0, 1) * (a.at(1, 0) * a.at(2, 2) - a.at(1, 2) * a.at(2, 0)) +
         a.at(0, 2) * (a.at(1, 0) * a.at(2, 1) - a.at(1, 1) * a.at(2, 0));
}

// Inverse of an affine matrix (last row 0 0 0 1). A singular matrix gives the identity:
// REQUIRES: callers that care test determinant3 first.
inline Mat4 inverseAffine(const Mat4& a) {
  const float d = determinant3(a);
  if (d == 0 || !std::isfinite(d)) return Mat4{};
  const float id = 1.0f / d;
  Mat4 r;
  r.at(0, 0) = (a.at(1, 1) * a.at(2, 2) - a.at(1, 2) * a.at(2, 1)) * id;
  r.at(0, 1) = (a.at(0, 2) * a.at(2, 1) - a.at(0, 1) * a.at(2, 2)) * id;
  r.at(0, 2) = (a.at(0, 1) * a.at(1, 2) - a.at(0, 2) * a.at(1, 1)) * id;
  r.at(1, 0) = (a.at(1, 2) * a.at(2, 0) - a.at(1, 0) * a.at(2, 2)) * id;
  r.at(1, 1) = (a.at(0, 0) * a.at(2, 2) - a.at(0, 2) * a.at(2, 0)) * id;
  r.at(1, 2) = (a.at(0, 2) * a.at(1, 0) - a.at(0, 0) * a.at(1, 2)) * id;
  r.at(2, 0) = (a.at(1, 0) * a.at(2, 1) - a.at(1, 1) * a.at(2, 0)) * id;
  r.at(2, 1) = (a.at(0, 1) * a.at(2, 0) - a.at(0, 0) * a.at(2, 1)) * id;
  r.at(2, 2) = (a.at(0, 0) * a.at(1, 1) - a.at(0, 1) * a.at(1, 0)) * id;
  const Vec3 t = transformVector(r, translationOf(a));
  r.at(0, 3) = -t.x;
  r.at(1, 3) = -t.y;
  r.at(2, 3) = -t.z;
  return r;
}

// Normal transform of `a` (inverse transpose of its 3x3), as a matrix for transformVector.
inline Mat4 normalMatrix(const Mat4& a) {
  const Mat4 inv = inverseAffine(a);
  Mat4 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.at(i, j) = inv.at(j, i);
  return r;
}

// Splits an affine matrix into T, R, S (a mirror goes into a negative scale x). Returns false
// when the matrix is not such a TRS within `tolerance` (shear, projection, zero scale).
inline bool decomposeTrs(const Mat4& a, Vec3& t, Quat& q, Vec3& s, float tolerance = 1e-4f) {
  if (a.at(3, 0) != 0 || a.at(3, 1) != 0 || a.at(3, 2) != 0 || a.at(3, 3) != 1) return false;
  t = translationOf(a);
  Vec3 c[3];
  for (int j = 0; j < 3; ++j) c[j] = {a.at(0, j), a.at(1, j), a.at(2, j)};
  s = {length(c[0]), length(c[1]), length(c[2])};
  if (!(s.x > 0 && s.y > 0 && s.z > 0) || !isFinite(s)) return false;
  if (determinant3(a) < 0) s.x = -s.x;
  float r[3][3];
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) r[i][j] = c[j][i] / s[j];
  // Shepperd's method: the branch on the largest diagonal term keeps the square root away from 0.
  const float tr = r[0][0] + r[1][1] + r[2][2];
  if (tr > 0) {
    const float k = 2 * std::sqrt(tr + 1);
    q = {(r[2][1] - r[1][2]) / k, (r[0][2] - r[2][0]) / k, (r[1][0] - r[0][1]) / k, k / 4};
  } else if (r[0][0] > r[1][1] && r[0][0] > r[2][2]) {
    const float k = 2 * std::sqrt(1 + r[0][0] - r[1][1] - r[2][2]);
    q = {k / 4, (r[0][1] + r[1][0]) / k, (r[0][2] + r[2][0]) / k, (r[2][1] - r[1][2]) / k};
  } else if (r[1][1] > r[2][2]) {
    const float k = 2 * std::sqrt(1 + r[1][1] - r[0][0] - r[2][2]);
    q = {(r[0][1] + r[1][0]) / k, k / 4, (r[1][2] + r[2][1]) / k, (r[0][2] - r[2][0]) / k};
  } else {
    const float k = 2 * std::sqrt(1 + r[2][2] - r[0][0] - r[1][1]);
    q = {(r[0][2] + r[2][0]) / k, (r[1][2] + r[2][1]) / k, k / 4, (r[1][0] - r[0][1]) / k};
  }
  q = normalize(q);
  const Mat4 back = trsMatrix(t, q, s);
  const float scale = std::fmax(1.0f, std::fmax(std::fabs(s.x), std::fmax(std::fabs(s.y), std::fabs(s.z))));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::fabs(back.at(i, j) - a.at(i, j)) > tolerance * scale) return false;
  return true;
}

}  // namespace slabfarm
