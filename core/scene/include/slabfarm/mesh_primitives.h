// Mesh builders for built-in scenes and tests: plane, box, UV sphere, cylinder — triangle lists
// with unit normals and UVs in the scene model's conventions (scene.h): counter-clockwise front
// faces seen from outside (glTF), v = 0 at the image's top row. Closed shapes are watertight:
// vertices that are split for normals or UV seams sit at bitwise-identical positions, so
// isClosedMesh holds and refraction through them (thinWalled = false) sees a proper inside.
// Each builder returns a Mesh with material 0 and a name ("plane", "box", ...) for the caller to
// change. Pure functions; thread-safe.
#pragma once

#include <cstdint>

#include "slabfarm/math.h"
#include "slabfarm/scene.h"

namespace slabfarm {

// A rectangle in the plane y = `y`, centred on the Y axis, facing +Y, sizeX by sizeZ metres in
// segmentsX by segmentsZ quads (0 is taken as 1). UV (0, 0) at the (-X, -Z) corner, u along +X,
// v along +Z: seen from above with +Z towards the viewer, the image is upright.
// REQUIRES: sizes > 0 and finite.
Mesh makePlane(float sizeX, float sizeZ, float y = 0, std::uint32_t segmentsX = 1, std::uint32_t segmentsZ = 1);

// An axis-aligned box centred on the origin, size.x by size.y by size.z metres; 24 vertices
// (flat normals), 12 triangles. Every face maps the whole texture [0, 1]^2, upright when looked
// at from outside (side faces: v = 0 at the top, +Y; top: v = 0 at -Z; bottom: v = 0 at +Z).
// REQUIRES: sizes > 0 and finite.
Mesh makeBox(Vec3 size);
inline Mesh makeBox(float edge) { return makeBox(Vec3{edge, edge, edge}); }

// A sphere centred on the origin: `segments` columns of longitude (at least 3) by `rings` bands
// of latitude (at least 2), smooth normals. u runs once around (the seam at -Z, u = 0.5 facing
// +Z, increasing towards +X seen from the front, so the image is not mirrored), v = 0 at the
// north pole (+Y), 1 at the south pole; pole vertices take the u of their triangle's centre.
// Triangles: 2 * segments * (rings - 1). REQUIRES: radius > 0 and finite.
Mesh makeUvSphere(float radius, std::uint32_t segments, std::uint32_t rings);

// A cylinder around the Y axis centred on the origin (y from -height/2 to +height/2), `segments`
// columns (at least 3), smooth side normals, flat caps when `caps` (then closed). Side UVs: u
// around as for makeUvSphere, v = 0 at the top edge; caps map their disc onto [0, 1]^2 as the
// box's top and bottom faces do. REQUIRES: radius, height > 0 and finite.
Mesh makeCylinder(float radius, float height, std::uint32_t segments, bool caps = true);

// Whether the triangles form closed, consistently oriented surfaces: counting vertices at equal
// positions as one point, every directed edge a->b occurs exactly once and so does b->a. False
// for an empty mesh, an open one, a flipped triangle, or a triangle with two equal corners.
bool isClosedMesh(const Mesh& mesh);

}  // namespace slabfarm
