// LayerFill (see layer_fill.h): the standard layers' share of a pass, the FillLayers calls and
// HostLayerShade.
#include "layer_fill.h"

#include "slabfarm/current_call.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <new>

#include "layer_element.h"
#include "standard_layers.h"

namespace slabfarm {
namespace {

// Contents whose layer sums w_p * property_p over the passes; the others take the first
// surface inside the range (standard_layers.h).
bool summedContent(LayerContent c) {
  switch (c) {
    case LayerContent::kLights: case LayerContent::kLuminance: case LayerContent::kSpecular:
    case LayerContent::kAmbient: case LayerContent::kReflection: case LayerContent::kReflBm:
    case LayerContent::kRefraction: case LayerContent::kFog: case LayerContent::kTransparency:
    case LayerContent::kShadeColor:
      return true;
    default:
      return false;
  }
}

// A standard layer's element from the contents of its range.
void contentArgb(LayerContent content, const RangeContents& c, uint64_t facetMask, float argb[4]) {
  if (content == LayerContent::kPixelMask) pixelMaskToArgb(pixelMaskElement(c, facetMask), argb);
  else standardLayerArgb(content, c, 1, argb);
}

// The layer's content after the pass, from its content before (`prev`, which may hold what a
// shader set in earlier passes) and its range's contents without and with the pass.
void derive(LayerContent content, const float prev[4], const RangeContents& before,
            const RangeContents& now, uint64_t facetMask, float out[4]) {
  if (summedContent(content)) {
    float a[4], b[4];
    contentArgb(content, before, facetMask, b);
    contentArgb(content, now, facetMask, a);
    for (int k = 0; k < 4; ++k) out[k] = prev[k] + (a[k] - b[k]);
    return;
  }
  if (before.hits == 0 && now.hits > 0) contentArgb(content, now, facetMask, out);
  else std::memcpy(out, prev, 16);
}

void setColour(Vec3& v, const ARGB_Real& c) { v = {c.r, c.g, c.b}; }

// The HostLayerShade call in progress on this thread (the callback has no context argument).
struct FillCall {
  const LayerFill* fill = nullptr;
  const LayerShader* shader = nullptr;
  SlabLayerStorage* storage = nullptr;
  const SubpixelPasses* sub = nullptr;
  uint32_t pass = 0;
  FillScratch* scratch = nullptr;
  bool componentSet = false, shadeSet = false, propertySet = false;
  std::string error;
};
thread_local FillCall* tFillCall = nullptr;

SInt32 refuse(FillCall& call, const std::string& what) {
  if (call.error.empty()) call.error = call.shader->label() + ": HostLayerShade: " + what;
  return EI_ERR_BAD_PARAM;
}

const char* commandName(SInt32 command) {
  switch (command) {
    case LSHADE_CMD_GET_LAYER: return "LSHADE_CMD_GET_LAYER";
    case LSHADE_CMD_GET_PROPERTY: return "LSHADE_CMD_GET_PROPERTY";
    case LSHADE_CMD_SET_LAYER: return "LSHADE_CMD_SET_LAYER";
    case LSHADE_CMD_SET_PROPERTY: return "LSHADE_CMD_SET_PROPERTY";
    case LSHADE_CMD_GET_PREV: return "LSHADE_CMD_GET_PREV";
    default: return "command";
  }
}

SInt32 getProperty(FillCall& call, UInt32 id, ARGB_Real* color) {
  const PassShade& p = call.sub->passes[call.pass - 1];
  auto colour = [&](Vec3 v) {
    *color = {p.weight, v.x, v.y, v.z};
    return SInt32(0);
  };
  const float hit = p.hit ? 1.0f : 0.0f;
  switch (LayerContent(int32_t(id))) {
    case LayerContent::kDiffuse: return colour(p.diffuse);
    case LayerContent::kLights: return colour(p.lights);
    case LayerContent::kLuminance: return colour(p.luminance);
    case LayerContent::kSpecular: return colour(p.specular);
    case LayerContent::kAmbient: return colour(p.ambient);
    case LayerContent::kReflection: return colour(p.reflection);
    case LayerContent::kReflBm: return colour(p.reflBm);
    case LayerContent::kRefraction: return colour(p.refraction);
    case LayerContent::kTransparency: return colour(call.pass >= 2 ? p.shade : Vec3{0, 0, 0});
    case LayerContent::kFog: return colour(p.fog);
    case LayerContent::kShadeColor: return colour(p.shade);
    case LayerContent::kCoverage: *color = {hit, hit, hit, hit}; return 0;
    case LayerContent::kGroupId: *color = {hit, float(p.groupId), 0, 0}; return 0;
    case LayerContent::kUv: *color = {p.uvNatural, p.uv.x, p.uv.y, 0}; return 0;
    case LayerContent::kMotionBlur: *color = {1, p.motion.x, p.motion.y, 0}; return 0;
    case LayerContent::kPixelMask: {
      float argb[4];
      pixelMaskToArgb(p.hit ? call.sub->facetMask : 0, argb);
      *color = {argb[0], argb[1], argb[2], argb[3]};
      return 0;
    }
    case LayerContent::kCustom: break;
  }
  return refuse(call, "LSHADE_CMD_GET_PROPERTY: property " + std::to_string(id) +
                          " is not a standard content (1..16)");
}

SInt32 setProperty(FillCall& call, UInt32 id, const ARGB_Real& c) {
  PassShade& p = call.sub->passes[call.pass - 1];
  bool component = true;
  switch (LayerContent(int32_t(id))) {
    case LayerContent::kDiffuse: setColour(p.diffuse, c); break;
    case LayerContent::kLights: setColour(p.lights, c); break;
    case LayerContent::kLuminance: setColour(p.luminance, c); break;
    case LayerContent::kSpecular: setColour(p.specular, c); break;
    case LayerContent::kAmbient: setColour(p.ambient, c); break;
    case LayerContent::kReflection: setColour(p.reflection, c); break;
    case LayerContent::kReflBm: setColour(p.reflBm, c); break;
    case LayerContent::kRefraction: setColour(p.refraction, c); break;
    case LayerContent::kFog: setColour(p.fog, c); break;
    case LayerContent::kShadeColor:
      setColour(p.shade, c);
      call.shadeSet = true;
      component = false;
      break;
    case LayerContent::kGroupId:
      p.groupId = c.r > 0 ? uint32_t(std::min(c.r, 4294967040.0f)) : 0;
      component = false;
      break;
    case LayerContent::kUv:
      p.uv = {c.r, c.g};
      p.uvNatural = c.a;
      component = false;
      break;
    case LayerContent::kMotionBlur:
      p.motion = {c.r, c.g};
      component = false;
      break;
    case LayerContent::kTransparency: case LayerContent::kCoverage: case LayerContent::kPixelMask:
      return refuse(call, std::string("LSHADE_CMD_SET_PROPERTY: ") + layerContentName(LayerContent(int32_t(id))) +
                              " is derived from the passes and cannot be set");
    default:
      return refuse(call, "LSHADE_CMD_SET_PROPERTY: property " + std::to_string(id) +
                              " is not a standard content (1..16)");
  }
  call.componentSet = call.componentSet || component;
  call.propertySet = true;
  return 0;
}

SInt32 hostLayerShade(SInt32 command, UInt32 id, ARGB_Real* color) {
  FillCall* call = tFillCall;
  if (call == nullptr) return EI_ERR_BAD_STATE;
  try {
    if (color == nullptr) return refuse(*call, std::string(commandName(command)) + ": color is NULL");
    switch (command) {
      case LSHADE_CMD_GET_PROPERTY: return getProperty(*call, id, color);
      case LSHADE_CMD_SET_PROPERTY: return setProperty(*call, id, *color);
      case LSHADE_CMD_GET_LAYER: case LSHADE_CMD_SET_LAYER: case LSHADE_CMD_GET_PREV: break;
      default: return refuse(*call, "unknown command " + std::to_string(command) + " (LSHADE_CMD_* are 1..5)");
    }
    const LayerRegistry& registry = call->fill->registry();
    const long index = registry.indexOf(id);
    if (index < 0) return refuse(*call, std::string(commandName(command)) + ": no layer has id " + std::to_string(id));
    const size_t li = size_t(index);
    const RegisteredLayer& layer = registry.layers()[li];
    if (!call->fill->stored(li))
      return refuse(*call, std::string(commandName(command)) + ": layer '" + layer.description.name + "' (id " +
                               std::to_string(id) + ") has no sub-pixel data");
    FillScratch& s = *call->scratch;
    const SubpixelPasses& sub = *call->sub;
    uint8_t* element = call->storage->element(li, sub.sx, sub.sy);
    if (command == LSHADE_CMD_GET_LAYER) {
      float argb[4];
      elementToArgb(layer, element, argb);
      *color = {argb[0], argb[1], argb[2], argb[3]};
      return 0;
    }
    if (command == LSHADE_CMD_GET_PREV) {
      float argb[4];
      if (s.prevStamp[li] == s.serial) std::memcpy(argb, s.prev[li].data(), 16);
      else elementToArgb(layer, element, argb);  // not changed in this pass yet
      *color = {argb[0], argb[1], argb[2], argb[3]};
      return 0;
    }
    // SET_LAYER: a layer outside its pass range keeps its content (spec §3.4).
    if (!layerActiveInPass(layer.description, call->pass)) return 0;
    if (s.prevStamp[li] != s.serial) {
      elementToArgb(layer, element, s.prev[li].data());
      s.prevStamp[li] = s.serial;
    }
    const float argb[4] = {color->a, color->r, color->g, color->b};
    argbToElement(layer, argb, element);
    s.setStamp[li] = s.serial;
    return 0;
  } catch (const std::bad_alloc&) {
    return EI_ERR_NO_MEMORY;
  } catch (...) {
    return EI_ERR_BAD_PARAM;
  }
}


}  // namespace

LayerFill::LayerFill(const LayerRegistry& registry, std::vector<char> stored,
                     std::vector<const LayerShader*> fillShaders)
    : registry_(registry), stored_(std::move(stored)) {
  const auto& layers = registry.layers();
  rangeOf_.assign(layers.size(), 0);
  for (size_t li = 0; li < layers.size(); ++li) {
    if (!stored_[li] || layers[li].description.content == LayerContent::kCustom) continue;
    standardLayers_.push_back(li);
    const std::pair<int32_t, int32_t> r{layers[li].description.passFirst, layers[li].description.passLast};
    auto it = std::find(ranges_.begin(), ranges_.end(), r);
    if (it == ranges_.end()) it = ranges_.insert(ranges_.end(), r);
    rangeOf_[li] = uint32_t(it - ranges_.begin());
  }
  for (const LayerShader* shader : fillShaders) {
    ShaderRanges s{shader, {}};
    for (uint32_t id : shader->layerIds()) {
      const RegisteredLayer* l = registry.find(id);
      if (l) s.ranges.emplace_back(l->description.passFirst, l->description.passLast);
    }
    shaders_.push_back(std::move(s));
  }
}

bool LayerFill::shaderActive(const ShaderRanges& s, uint32_t pass) const {
  if (s.ranges.empty()) return true;
  for (const auto& r : s.ranges)
    if (passInRange(r.first, r.second, pass)) return true;
  return false;
}

Status LayerFill::runPass(SlabLayerStorage& storage, const SubpixelPasses& sub, uint32_t pass,
                          FillScratch& s) const {
  const auto& layers = registry_.layers();
  if (s.prev.size() != layers.size()) {
    s.prev.assign(layers.size(), {0, 0, 0, 0});
    s.prevStamp.assign(layers.size(), 0);
    s.setStamp.assign(layers.size(), 0);
  }
  ++s.serial;
  const std::span<const PassShade> through(sub.passes.data(), pass);
  const std::span<const PassShade> before(sub.passes.data(), pass - 1);
  // Contents of every range without and with this pass (only ranges active in it change).
  RangeContents rcBefore[8], rcNow[8];
  std::vector<RangeContents> manyBefore, manyNow;
  RangeContents* pb = rcBefore;
  RangeContents* pn = rcNow;
  if (ranges_.size() > 8) {
    manyBefore.resize(ranges_.size());
    manyNow.resize(ranges_.size());
    pb = manyBefore.data();
    pn = manyNow.data();
  }
  for (size_t r = 0; r < ranges_.size(); ++r) {
    if (!passInRange(ranges_[r].first, ranges_[r].second, pass)) continue;
    pb[r] = rangeContents(before, ranges_[r].first, ranges_[r].second);
    pn[r] = rangeContents(through, ranges_[r].first, ranges_[r].second);
  }
  // 1. The standard layers take the pass.
  for (const size_t li : standardLayers_) {
    const LayerDescription& d = layers[li].description;
    if (!passInRange(d.passFirst, d.passLast, pass)) continue;
    uint8_t* e = storage.element(li, sub.sx, sub.sy);
    elementToArgb(layers[li], e, s.prev[li].data());
    s.prevStamp[li] = s.serial;
    float out[4];
    derive(d.content, s.prev[li].data(), pb[rangeOf_[li]], pn[rangeOf_[li]], sub.facetMask, out);
    argbToElement(layers[li], out, e);
  }
  // 2. The shaders.
  FillCall call;
  call.fill = this;
  call.storage = &storage;
  call.sub = &sub;
  call.pass = pass;
  call.scratch = &s;
  const PassShade& p = sub.passes[pass - 1];
  for (const ShaderRanges& sh : shaders_) {
    if (!shaderActive(sh, pass)) continue;
    // A fresh record for every shader: one that wrote into its record (the API forbids it)
    // must not change what the next one sees.
    EIShaderShadeRec rec;
    std::memset(&rec, 0, sizeof rec);
    rec.passNumber = pass;
    rec.subPixelX = int32_t(sub.sx);
    rec.subPixelY = int32_t(sub.sy);
    rec.pixelX = int32_t(sub.px);
    rec.pixelY = int32_t(sub.py);
    rec.HostLayerShade = &hostLayerShade;
    rec.hit = p.hit ? 1 : 0;
    rec.time = p.surface.time;
    rec.position = {p.surface.position.x, p.surface.position.y, p.surface.position.z};
    rec.normal = {p.surface.normal.x, p.surface.normal.y, p.surface.normal.z};
    rec.geometricNormal = {p.surface.geometricNormal.x, p.surface.geometricNormal.y, p.surface.geometricNormal.z};
    rec.viewDirection = {p.surface.viewDirection.x, p.surface.viewDirection.y, p.surface.viewDirection.z};
    rec.u = p.uv.x;
    rec.v = p.uv.y;
    rec.depth = p.surface.depth;
    rec.groupID = p.groupId;
    rec.materialID = p.surface.material;
    rec.facetID = p.surface.triangle;
    call.shader = sh.shader;
    Status st;
    {
      CurrentCall<FillCall> current(tFillCall, &call);
      st = sh.shader->fillLayers(rec);
    }
    if (!call.error.empty()) return Status::invalidArgument(call.error);
    if (!st.isOk()) return st;
  }
  if (!call.propertySet) return Status::ok();
  // 3. Properties the shaders set: the pass's colour, then the standard layers' share of it.
  PassShade& q = sub.passes[pass - 1];
  if (call.componentSet && !call.shadeSet)
    q.shade = passShadeColour(q);
  for (size_t r = 0; r < ranges_.size(); ++r)
    if (passInRange(ranges_[r].first, ranges_[r].second, pass))
      pn[r] = rangeContents(through, ranges_[r].first, ranges_[r].second);
  for (const size_t li : standardLayers_) {
    const LayerDescription& d = layers[li].description;
    if (!passInRange(d.passFirst, d.passLast, pass) || s.setStamp[li] == s.serial) continue;
    float out[4];
    derive(d.content, s.prev[li].data(), pb[rangeOf_[li]], pn[rangeOf_[li]], sub.facetMask, out);
    argbToElement(layers[li], out, storage.element(li, sub.sx, sub.sy));
  }
  return Status::ok();
}

}  // namespace slabfarm
