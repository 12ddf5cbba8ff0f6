// EI_LayerInfoRec <-> LayerDescription (see layer_info_record.h).
#include "layer_info_record.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "slabfarm/blend_mode.h"
#include "slabfarm/utf8.h"

namespace slabfarm {
namespace {

std::string hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%X", unsigned(v));
  return buf;
}

Status bad(const std::string& field, const std::string& what) {
  return Status::invalidArgument(field + ": " + what);
}

}  // namespace

Result<LayerDescription> layerDescriptionFromRecord(const EI_LayerInfoRec& r,
                                                    const LayerRegistry& registry) {
  LayerDescription d;

  if (r.layerFlag & ~kLayerFlagsKnown)
    return bad("layerFlag = " + hex(r.layerFlag),
               "unknown bits " + hex(r.layerFlag & ~kLayerFlagsKnown) + " (LFLAG_* are 0x7)");
  d.flags = r.layerFlag;

  if (r.layerDataType > LDATA_ARGB_REAL)
    return bad("layerDataType = " + std::to_string(r.layerDataType), "must be 0..3 (LDATA_*)");
  d.dataType = LayerDataType(r.layerDataType);
  if (d.dataType == LayerDataType::kCustom) {
    if (r.layerDataSize > kLayerCustomMaxBytes)
      return bad("layerDataSize = " + std::to_string(r.layerDataSize),
                 "custom data is at most " + std::to_string(kLayerCustomMaxBytes) + " bytes");
    d.dataSize = r.layerDataSize;
  } else {
    // A standard type implies its size; 0 or that size are accepted, anything else is a
    // shader that means something else than it says.
    const size_t implied = layerElementBytes(d.dataType, 0);
    if (r.layerDataSize != 0 && r.layerDataSize != implied)
      return bad("layerDataSize = " + std::to_string(r.layerDataSize),
                 "data type " + std::to_string(r.layerDataType) + " takes " +
                     std::to_string(implied) + " bytes (use 0 or " + std::to_string(implied) + ")");
    d.dataSize = 0;
  }

  if (r.layerContentID < 0 || r.layerContentID >= kLayerContentCount)
    return bad("layerContentID = " + std::to_string(r.layerContentID),
               "must be 0.." + std::to_string(kLayerContentCount - 1) + " (LCONTENT_*)");
  d.content = LayerContent(r.layerContentID);

  static_assert(sizeof r.layerDefault == kLayerDefaultBytes);
  std::memcpy(d.defaultValue.data(), r.layerDefault, kLayerDefaultBytes);

  if (r.layerParentID != 0 && registry.find(r.layerParentID) == nullptr)
    return bad("layerParentID = " + std::to_string(r.layerParentID),
               "no such layer (a parent must be created before its children; " +
                   std::to_string(registry.layers().size()) + " exist)");
  d.parentId = r.layerParentID;

  d.blendKey = r.layerModePS == 0 ? kBlendNormal : r.layerModePS;
  if (!isBlendKey(d.blendKey) && d.blendKey != kBlendPassThrough)
    return bad("layerModePS = " + hex(r.layerModePS) + " '" + fourCCString(d.blendKey) + "'",
               "not a Photoshop blend key (EI_MODE_*)");

  const size_t nameLength = r.layerName[0];
  if (nameLength > kLayerNameMaxBytes)
    return bad("layerName", "length byte " + std::to_string(nameLength) + " exceeds 63");
  const std::string_view name(reinterpret_cast<const char*>(r.layerName + 1), nameLength);
  if (!utf8ToUtf16(name)) return bad("layerName", "not valid UTF-8");
  d.name = std::string(name);

  d.creator = r.layerCreator;
  d.userData = r.layerUserData;

  const int32_t first = r.layerTransRange[0], last = r.layerTransRange[1];
  if (first < 0 || last < 0 || (last != 0 && last < first))
    return bad("layerTransRange = [" + std::to_string(first) + ", " + std::to_string(last) + "]",
               "both >= 0 and last 0 or >= first");
  d.passFirst = first;
  d.passLast = last;

  for (size_t i = 0; i < sizeof r.layerReserved / sizeof r.layerReserved[0]; ++i)
    if (r.layerReserved[i] != 0)
      return bad("layerReserved[" + std::to_string(i) + "] = " + hex(r.layerReserved[i]),
                 "must be zero");
  return d;
}

EI_LayerInfoRec layerRecordFromLayer(const RegisteredLayer& layer) {
  const LayerDescription& d = layer.description;
  EI_LayerInfoRec r;
  std::memset(&r, 0, sizeof r);
  r.layerID = layer.id;
  r.layerFlag = d.flags;
  r.layerDataType = uint32_t(d.dataType);
  r.layerDataSize = uint32_t(layer.elementBytes);
  r.layerContentID = int32_t(d.content);
  std::memcpy(r.layerDefault, d.defaultValue.data(), kLayerDefaultBytes);
  r.layerParentID = d.parentId;
  r.layerModePS = d.blendKey;
  const size_t n = std::min(d.name.size(), kLayerNameMaxBytes);  // the registry holds <= 63
  r.layerName[0] = uchar(n);
  std::memcpy(r.layerName + 1, d.name.data(), n);
  r.layerCreator = d.creator;
  r.layerUserData = d.userData;
  r.layerTransRange[0] = d.passFirst;
  r.layerTransRange[1] = d.passLast;
  return r;
}

std::string layerRecordNameForMessage(const EI_LayerInfoRec& r) {
  const size_t n = std::min<size_t>(r.layerName[0], kLayerNameMaxBytes);
  const std::string_view name(reinterpret_cast<const char*>(r.layerName + 1), n);
  const bool printable = std::none_of(name.begin(), name.end(), [](char c) {
    return uint8_t(c) < 0x20 || uint8_t(c) == 0x7F;
  });
  return printable && utf8ToUtf16(name) ? std::string(name) : asciiFallback(name, 63);
}

}  // namespace slabfarm
