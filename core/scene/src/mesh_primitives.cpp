// Plane, box, UV sphere and cylinder builders, and the closed-surface check.
#include "slabfarm/mesh_primitives.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace slabfarm {
namespace {

constexpr float kPi = 3.14159265358979f;

std::uint32_t vertexCount(const Mesh& m) { return static_cast<std::uint32_t>(m.positions.size()); }

void addVertex(Mesh& m, Vec3 p, Vec3 n, Vec2 uv) {
  m.positions.push_back(p);
  m.normals.push_back(n);
  m.uvs.push_back(uv);
}

void addTriangle(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  m.indices.insert(m.indices.end(), {a, b, c});
}

// A quad of four vertices as seen from its front: top-left, bottom-left, bottom-right,
// top-right. TL -> BL -> BR runs counter-clockwise for that viewer.
void addQuad(Mesh& m, std::uint32_t tl, std::uint32_t bl, std::uint32_t br, std::uint32_t tr) {
  addTriangle(m, tl, bl, br);
  addTriangle(m, tl, br, tr);
}

// Direction of longitude column c of `segments` in the XZ plane: phi = 2 pi c / segments - pi,
// (sin phi, cos phi). Column `segments` reuses column 0's angle, so the seam is bitwise closed.
struct Ring {
  std::vector<float> sinPhi, cosPhi;
  explicit Ring(std::uint32_t segments) : sinPhi(segments + 1), cosPhi(segments + 1) {
    for (std::uint32_t c = 0; c <= segments; ++c) {
      const std::uint32_t k = c % segments;
      const float phi = 2 * kPi * static_cast<float>(k) / static_cast<float>(segments) - kPi;
      sinPhi[c] = std::sin(phi);
      cosPhi[c] = std::cos(phi);
    }
  }
};

}  // namespace

Mesh makePlane(float sizeX, float sizeZ, float y, std::uint32_t segmentsX, std::uint32_t segmentsZ) {
  segmentsX = std::max<std::uint32_t>(segmentsX, 1);
  segmentsZ = std::max<std::uint32_t>(segmentsZ, 1);
  Mesh m;
  m.name = "plane";
  const std::uint32_t rowLength = segmentsX + 1;
  for (std::uint32_t k = 0; k <= segmentsZ; ++k)
    for (std::uint32_t i = 0; i <= segmentsX; ++i) {
      const float u = static_cast<float>(i) / static_cast<float>(segmentsX);
      const float v = static_cast<float>(k) / static_cast<float>(segmentsZ);
      addVertex(m, {(u - 0.5f) * sizeX, y, (v - 0.5f) * sizeZ}, {0, 1, 0}, {u, v});
    }
  // Seen from above (+Y) with +Z towards the viewer, row k is above row k + 1.
  for (std::uint32_t k = 0; k < segmentsZ; ++k)
    for (std::uint32_t i = 0; i < segmentsX; ++i) {
      const std::uint32_t tl = k * rowLength + i;
      addQuad(m, tl, tl + rowLength, tl + rowLength + 1, tl + 1);
    }
  return m;
}

Mesh makeBox(Vec3 size) {
  struct Face {
    Vec3 normal, right, up;  // right x up = normal: counter-clockwise seen from outside
  };
  static constexpr Face kFaces[6] = {
      {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},   {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
      {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
      {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
  };
  const Vec3 half = size * 0.5f;
  Mesh m;
  m.name = "box";
  for (const Face& f : kFaces) {
    const std::uint32_t first = vertexCount(m);
    // Corners TL, BL, BR, TR; each component is exactly 0 or +-half, so shared corners of
    // neighbouring faces are bitwise equal.
    const float s[4] = {-1, -1, 1, 1}, t[4] = {1, -1, -1, 1};
    for (int c = 0; c < 4; ++c) {
      const Vec3 unit = f.normal + f.right * s[c] + f.up * t[c];
      addVertex(m, unit * half, f.normal, {(s[c] + 1) * 0.5f, (1 - t[c]) * 0.5f});
    }
    addQuad(m, first, first + 1, first + 2, first + 3);
  }
  return m;
}

Mesh makeUvSphere(float radius, std::uint32_t segments, std::uint32_t rings) {
  segments = std::max<std::uint32_t>(segments, 3);
  rings = std::max<std::uint32_t>(rings, 2);
  const Ring ring(segments);
  Mesh m;
  m.name = "sphere";
  const auto fs = static_cast<float>(segments), fr = static_cast<float>(rings);
  // Vertices: `segments` north pole copies (one per column, u at the column's centre), rows
  // 1 .. rings - 1 of segments + 1 (the seam column twice), `segments` south pole copies.
  for (std::uint32_t c = 0; c < segments; ++c)
    addVertex(m, {0, radius, 0}, {0, 1, 0}, {(static_cast<float>(c) + 0.5f) / fs, 0});
  const std::uint32_t rowLength = segments + 1;
  for (std::uint32_t r = 1; r < rings; ++r) {
    const float v = static_cast<float>(r) / fr;
    const float sinTheta = std::sin(kPi * v), cosTheta = std::cos(kPi * v);
    for (std::uint32_t c = 0; c <= segments; ++c) {
      const Vec3 n{sinTheta * ring.sinPhi[c], cosTheta, sinTheta * ring.cosPhi[c]};
      addVertex(m, n * radius, normalize(n), {static_cast<float>(c) / fs, v});
    }
  }
  const std::uint32_t south = vertexCount(m);
  for (std::uint32_t c = 0; c < segments; ++c)
    addVertex(m, {0, -radius, 0}, {0, -1, 0}, {(static_cast<float>(c) + 0.5f) / fs, 1});
  // Seen from outside, row r is above row r + 1 and column c left of column c + 1.
  auto rowStart = [&](std::uint32_t r) { return segments + (r - 1) * rowLength; };  // r in 1 .. rings - 1
  for (std::uint32_t c = 0; c < segments; ++c) {
    const std::uint32_t first = rowStart(1) + c, last = rowStart(rings - 1) + c;
    addTriangle(m, c, first, first + 1);
    for (std::uint32_t r = 1; r + 1 < rings; ++r) {
      const std::uint32_t tl = rowStart(r) + c, bl = tl + rowLength;
      addQuad(m, tl, bl, bl + 1, tl + 1);
    }
    addTriangle(m, last, south + c, last + 1);
  }
  return m;
}

Mesh makeCylinder(float radius, float height, std::uint32_t segments, bool caps) {
  segments = std::max<std::uint32_t>(segments, 3);
  const Ring ring(segments);
  const float top = height * 0.5f, bottom = -height * 0.5f;
  Mesh m;
  m.name = "cylinder";
  const std::uint32_t rowLength = segments + 1;
  for (int row = 0; row < 2; ++row)
    for (std::uint32_t c = 0; c <= segments; ++c) {
      const Vec3 n{ring.sinPhi[c], 0, ring.cosPhi[c]};
      addVertex(m, {radius * n.x, row == 0 ? top : bottom, radius * n.z}, n,
                {static_cast<float>(c) / static_cast<float>(segments), static_cast<float>(row)});
    }
  for (std::uint32_t c = 0; c < segments; ++c) addQuad(m, c, c + rowLength, c + rowLength + 1, c + 1);
  if (!caps) return m;
  for (int side = 0; side < 2; ++side) {
    const float y = side == 0 ? top : bottom;
    const Vec3 n{0, side == 0 ? 1.0f : -1.0f, 0};
    // Top seen from above: v = 0 at -Z; bottom seen from below: v = 0 at +Z (as makeBox).
    const float vSign = side == 0 ? 1.0f : -1.0f;
    const std::uint32_t centre = vertexCount(m);
    addVertex(m, {0, y, 0}, n, {0.5f, 0.5f});
    for (std::uint32_t c = 0; c < segments; ++c)
      addVertex(m, {radius * ring.sinPhi[c], y, radius * ring.cosPhi[c]}, n,
                {0.5f + 0.5f * ring.sinPhi[c], 0.5f + 0.5f * vSign * ring.cosPhi[c]});
    // Columns run counter-clockwise seen from above, so the bottom takes them backwards.
    for (std::uint32_t c = 0; c < segments; ++c) {
      const std::uint32_t a = centre + 1 + c, b = centre + 1 + (c + 1) % segments;
      if (side == 0)
        addTriangle(m, centre, a, b);
      else
        addTriangle(m, centre, b, a);
    }
  }
  return m;
}

bool isClosedMesh(const Mesh& mesh) {
  if (mesh.indices.empty() || mesh.indices.size() % 3 != 0) return false;
  // Points by position value (so -0 and +0 are one point); ids in first-seen order.
  std::map<std::array<float, 3>, std::uint32_t> pointId;
  std::vector<std::uint32_t> idOfVertex(mesh.positions.size());
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3 p = mesh.positions[v];
    idOfVertex[v] = pointId.emplace(std::array<float, 3>{p.x, p.y, p.z}, static_cast<std::uint32_t>(pointId.size()))
                        .first->second;
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;  // directed edge -> count
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    std::uint32_t id[3];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = mesh.indices[t + static_cast<std::size_t>(k)];
      if (i >= mesh.positions.size()) return false;
      id[k] = idOfVertex[i];
    }
    if (id[0] == id[1] || id[1] == id[2] || id[2] == id[0]) return false;
    for (int k = 0; k < 3; ++k) ++edges[{id[k], id[(k + 1) % 3]}];
  }
  for (const auto& [edge, count] : edges) {
    if (count != 1) return false;
    const auto back = edges.find({edge.second, edge.first});
    if (back == edges.end() || back->second != 1) return false;
  }
  return true;
}

}  // namespace slabfarm
