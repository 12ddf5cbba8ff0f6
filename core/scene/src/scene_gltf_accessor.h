// Private: bounds-checked reads of glTF accessors (every offset, stride and count is checked
// against its bufferView and buffer before a byte is read; sparse accessors are applied).
// Stateless; the Model must outlive the call.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene_tinygltf.h"
#include "slabfarm/status.h"

namespace slabfarm::scene_import {

// Elements of accessor `index` as doubles, `components` per element (1..4; matrices are refused),
// normalised integers mapped to [0, 1] / [-1, 1] as the glTF spec says.
// Errors read like "accessor 3: reads past the end of bufferView 1 (48 bytes)".
Status readAccessor(const tinygltf::Model& model, int index, std::vector<double>& out, int& components);

// Like readAccessor, but the accessor must have exactly `components` components.
Status readAccessorAs(const tinygltf::Model& model, int index, int components, std::vector<double>& out);

// An index accessor: SCALAR of unsigned byte, short or int.
Status readIndices(const tinygltf::Model& model, int index, std::vector<std::uint32_t>& out);

// The bytes of bufferView `index` (for embedded images), checked against its buffer.
Status bufferViewBytes(const tinygltf::Model& model, int index, const unsigned char*& data, std::size_t& size);

}  // namespace slabfarm::scene_import
