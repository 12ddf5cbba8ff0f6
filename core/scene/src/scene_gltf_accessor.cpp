// Bounds-checked glTF accessor reads (scene_gltf_accessor.h).
#include "scene_gltf_accessor.h"

#include <algorithm>
#include <cstring>

namespace slabfarm::scene_import {
namespace {

// Largest element count we accept: beyond it the file is corrupt or not meant for us, and a
// huge `count` must not turn into a huge allocation before the bounds check.
constexpr std::size_t kMaxCount = std::size_t{1} << 28;

std::string accessorName(int index) { return "accessor " + std::to_string(index); }

double component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default: return 0;
  }
}

// `count` elements of `elementSize` bytes, `stride` apart, starting `offset` bytes into
// bufferView `view`: checked, then returned as a pointer to the first.
Status viewRange(const tinygltf::Model& model, const std::string& who, int view, std::size_t offset,
                 std::size_t stride, std::size_t elementSize, std::size_t count, const unsigned char*& first) {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  if (Status s = bufferViewBytes(model, view, data, size); !s.isOk()) return s.withContext(who);
  if (count == 0) {
    first = data;
    return Status::ok();
  }
  // (count - 1) * stride + elementSize + offset <= size, without overflow.
  if (offset > size || elementSize > size - offset || (count - 1) > (size - offset - elementSize) / stride)
    return Status::corrupt(who + ": reads past the end of bufferView " + std::to_string(view) + " (" +
                           std::to_string(size) + " bytes)");
  first = data + offset;
  return Status::ok();
}

// An accessor's elements: components each, of componentSize bytes.
struct Elements {
  int comps = 0;
  int csize = 0;
  std::size_t size = 0;  // comps * csize
};

// The accessor's bufferView values into `out` (count x comps).
Status readDense(const tinygltf::Model& model, const std::string& who, const tinygltf::Accessor& a, const Elements& el,
                 std::vector<double>& out) {
  if (static_cast<std::size_t>(a.bufferView) >= model.bufferViews.size())
    return Status::corrupt(who + ": bufferView " + std::to_string(a.bufferView) + " does not exist");
  const tinygltf::BufferView& v = model.bufferViews[static_cast<std::size_t>(a.bufferView)];
  const std::size_t stride = v.byteStride ? v.byteStride : el.size;
  if (stride < el.size) return Status::corrupt(who + ": byteStride smaller than an element");
  const unsigned char* p = nullptr;
  if (Status s = viewRange(model, who, a.bufferView, a.byteOffset, stride, el.size, a.count, p); !s.isOk()) return s;
  for (std::size_t e = 0; e < a.count; ++e)
    for (int c = 0; c < el.comps; ++c)
      out[e * static_cast<std::size_t>(el.comps) + static_cast<std::size_t>(c)] =
          component(p + e * stride + static_cast<std::size_t>(c * el.csize), a.componentType, a.normalized);
  return Status::ok();
}

// The sparse substitutions over `out`: each index checked against the count.
Status applySparse(const tinygltf::Model& model, const std::string& who, const tinygltf::Accessor& a, const Elements& el,
                   std::vector<double>& out) {
  const auto& sp = a.sparse;
  if (sp.count < 0 || static_cast<std::size_t>(sp.count) > a.count)
    return Status::corrupt(who + ": sparse count " + std::to_string(sp.count) + " out of range");
  const int isize = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(sp.indices.componentType));
  if (sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    return Status::corrupt(who + ": sparse indices must be unsigned integers");
  const std::size_t n = static_cast<std::size_t>(sp.count);
  const unsigned char* ip = nullptr;
  const unsigned char* vp = nullptr;
  if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) return Status::corrupt(who + ": negative sparse byteOffset");
  if (Status s = viewRange(model, who + " sparse indices", sp.indices.bufferView, static_cast<std::size_t>(sp.indices.byteOffset),
                           static_cast<std::size_t>(isize), static_cast<std::size_t>(isize), n, ip);
      !s.isOk())
    return s;
  if (Status s = viewRange(model, who + " sparse values", sp.values.bufferView, static_cast<std::size_t>(sp.values.byteOffset),
                           el.size, el.size, n, vp);
      !s.isOk())
    return s;
  for (std::size_t k = 0; k < n; ++k) {
    const double target = component(ip + k * static_cast<std::size_t>(isize), sp.indices.componentType, false);
    if (!(target >= 0 && target < static_cast<double>(a.count)))
      return Status::corrupt(who + ": sparse index " + std::to_string(static_cast<long long>(target)) + " out of range");
    const std::size_t t = static_cast<std::size_t>(target);
    for (int c = 0; c < el.comps; ++c)
      out[t * static_cast<std::size_t>(el.comps) + static_cast<std::size_t>(c)] =
          component(vp + k * el.size + static_cast<std::size_t>(c * el.csize), a.componentType, a.normalized);
  }
  return Status::ok();
}

}  // namespace

Status bufferViewBytes(const tinygltf::Model& model, int index, const unsigned char*& data, std::size_t& size) {
  const std::string who = "bufferView " + std::to_string(index);
  if (index < 0 || static_cast<std::size_t>(index) >= model.bufferViews.size())
    return Status::corrupt(who + ": does not exist");
  const tinygltf::BufferView& v = model.bufferViews[static_cast<std::size_t>(index)];
  if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= model.buffers.size())
    return Status::corrupt(who + ": buffer " + std::to_string(v.buffer) + " does not exist");
  const std::vector<unsigned char>& b = model.buffers[static_cast<std::size_t>(v.buffer)].data;
  if (v.byteOffset > b.size() || v.byteLength > b.size() - v.byteOffset)
    return Status::corrupt(who + ": byteOffset " + std::to_string(v.byteOffset) + " + byteLength " +
                           std::to_string(v.byteLength) + " beyond buffer " + std::to_string(v.buffer) + " (" +
                           std::to_string(b.size()) + " bytes)");
  data = b.data() + v.byteOffset;
  size = v.byteLength;
  return Status::ok();
}

Status readAccessor(const tinygltf::Model& model, int index, std::vector<double>& out, int& components) {
  const std::string who = accessorName(index);
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) return Status::corrupt(who + ": does not exist");
  const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
  const int comps = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
  if (comps <= 0 || csize <= 0) return Status::corrupt(who + ": unknown type or componentType");
  if (comps > 4) return Status::unsupported(who + ": matrix accessors are not used by this renderer");
  if (a.count > kMaxCount) return Status::corrupt(who + ": count " + std::to_string(a.count) + " too large");
  components = comps;
  const Elements elements{comps, csize, static_cast<std::size_t>(comps * csize)};
  out.assign(a.count * static_cast<std::size_t>(comps), 0.0);  // no bufferView: zeros (spec)
  if (a.bufferView >= 0)
    if (Status s = readDense(model, who, a, elements, out); !s.isOk()) return s;
  if (a.sparse.isSparse) return applySparse(model, who, a, elements, out);
  return Status::ok();
}

Status readAccessorAs(const tinygltf::Model& model, int index, int components, std::vector<double>& out) {
  int got = 0;
  if (Status s = readAccessor(model, index, out, got); !s.isOk()) return s;
  if (got != components)
    return Status::corrupt(accessorName(index) + ": has " + std::to_string(got) + " components, expected " +
                           std::to_string(components));
  return Status::ok();
}

Status readIndices(const tinygltf::Model& model, int index, std::vector<std::uint32_t>& out) {
  if (index >= 0 && static_cast<std::size_t>(index) < model.accessors.size()) {
    const int ct = model.accessors[static_cast<std::size_t>(index)].componentType;
    if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      return Status::corrupt(accessorName(index) + ": indices must be unsigned integers");
  }
  std::vector<double> v;
  if (Status s = readAccessorAs(model, index, 1, v); !s.isOk()) return s;
  out.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<std::uint32_t>(v[i]);
  return Status::ok();
}

}  // namespace slabfarm::scene_import
