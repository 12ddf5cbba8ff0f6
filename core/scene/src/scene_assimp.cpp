// Every format but glTF 2.0 -> Scene through Assimp 5.2.5 (OBJ/MTL, FBX, Collada, PLY, STL,
// 3DS, Blender, glTF 1.0, ...), with the corrections of docs/scene-import.md §3 that apply to
// these formats: FOV conventions, cameras and lights placed through their node, spot angles,
// intensity folded into colour, shininess. Decisions: docs/scene-import.md §3.
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include "scene_import.h"
#include "slabfarm/text.h"

namespace slabfarm::scene_import {
namespace {

namespace fs = std::filesystem;

// Assimp gives 0 ticks per second when the file does not say; Assimp's own viewer assumes 25.
constexpr double kDefaultTicksPerSecond = 25.0;

// Deliberate post-processing (docs/scene-import.md §3):
//  Triangulate + SortByPType (with points/lines removed): Embree wants triangles only.
//  JoinIdenticalVertices: OBJ/STL come unindexed; shared vertices for smooth normals and memory.
//  GenSmoothNormals: only acts on meshes without normals; crease angle set below.
//  FindDegenerates (removing them) + FindInvalidData: zero-area faces and NaN normals go.
//  GenUVCoords + TransformUVCoords: spherical/cylindrical mappings and UV transforms become UVs.
//  ValidateDataStructure: Assimp refuses inconsistent scenes instead of handing them to us.
//  Not FlipUVs: we flip v ourselves (glTF convention, top-left origin) and nothing else.
//  Not PreTransformVertices: the node tree is kept, so instances and animation survive.
constexpr unsigned kFlags = aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_JoinIdenticalVertices |
                            aiProcess_GenSmoothNormals | aiProcess_FindDegenerates | aiProcess_FindInvalidData |
                            aiProcess_GenUVCoords | aiProcess_TransformUVCoords | aiProcess_ValidateDataStructure;

Vec3 toVec(const aiVector3D& v) { return {v.x, v.y, v.z}; }
Vec3 toVec(const aiColor3D& c) { return {c.r, c.g, c.b}; }

Mat4 toMat(const aiMatrix4x4& a) {  // aiMatrix4x4 is row-major: a1..a4 is the first row
  Mat4 m;
  const float rows[4][4] = {{a.a1, a.a2, a.a3, a.a4}, {a.b1, a.b2, a.b3, a.b4}, {a.c1, a.c2, a.c3, a.c4}, {a.d1, a.d2, a.d3, a.d4}};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.at(r, c) = rows[r][c];
  return m;
}

void setLocal(Node& n, const Mat4& m) {
  if (!decomposeTrs(m, n.translation, n.rotation, n.scale)) {
    n.useMatrix = true;
    n.matrix = m;
  }
}

// An uncompressed embedded texture (ARGB8888 texels) as a 32-bit TGA file, which the texture
// system reads; compressed ones are kept as they are.
std::vector<std::uint8_t> encodeTga(const aiTexture& t) {
  std::vector<std::uint8_t> out(18, 0);
  out[2] = 2;  // uncompressed true colour
  out[12] = static_cast<std::uint8_t>(t.mWidth & 0xff);
  out[13] = static_cast<std::uint8_t>(t.mWidth >> 8);
  out[14] = static_cast<std::uint8_t>(t.mHeight & 0xff);
  out[15] = static_cast<std::uint8_t>(t.mHeight >> 8);
  out[16] = 32;
  out[17] = 8 | 0x20;  // 8 alpha bits, top-left origin
  const std::size_t n = static_cast<std::size_t>(t.mWidth) * t.mHeight;
  out.reserve(18 + 4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const aiTexel& p = t.pcData[i];
    out.insert(out.end(), {p.b, p.g, p.r, p.a});
  }
  return out;
}

class AssimpConverter {
 public:
  AssimpConverter(const aiScene& s, fs::path file) : s_(s), file_(std::move(file)) {}

  Result<Scene> run() {
    for (unsigned i = 0; i < s_.mNumMaterials; ++i) scene_.materials.push_back(convertMaterial(*s_.mMaterials[i]));
    for (unsigned i = 0; i < s_.mNumMeshes; ++i) convertMesh(*s_.mMeshes[i]);
    if (!s_.mRootNode) return Status::corrupt("no root node");
    convertNodes();
    for (unsigned i = 0; i < s_.mNumCameras; ++i) convertCamera(*s_.mCameras[i]);
    for (unsigned i = 0; i < s_.mNumLights; ++i) convertLight(*s_.mLights[i]);
    for (unsigned i = 0; i < s_.mNumAnimations; ++i) convertAnimation(*s_.mAnimations[i]);
    return std::move(scene_);
  }

 private:
  void warn(const std::string& w) {
    if (std::find(scene_.warnings.begin(), scene_.warnings.end(), w) == scene_.warnings.end()) scene_.warnings.push_back(w);
  }

  // --- materials and textures ---------------------------------------------------------------

  TextureRef texture(const aiMaterial& m, aiTextureType type) {
    aiString path;
    unsigned uv = 0;
    if (m.GetTexture(type, 0, &path, nullptr, &uv) != AI_SUCCESS || path.length == 0) return {};
    std::string p = path.C_Str();
    auto [it, fresh] = textureIndex_.try_emplace(p, static_cast<std::int32_t>(scene_.textures.size()));
    if (fresh) {
      Texture t;
      t.name = p;
      if (const aiTexture* e = s_.GetEmbeddedTexture(p.c_str())) {
        if (e->mHeight == 0) {  // compressed: mWidth bytes of an image file
          const auto* bytes = reinterpret_cast<const std::uint8_t*>(e->pcData);
          t.encoded.assign(bytes, bytes + e->mWidth);
          t.mimeType = std::string("image/") + e->achFormatHint;
        } else {
          t.encoded = encodeTga(*e);
          t.mimeType = "image/x-tga";
        }
      } else {
        std::replace(p.begin(), p.end(), '\\', '/');  // Windows paths in OBJ/3DS/FBX files
        fs::path rel(p);
        t.path = rel.is_absolute() ? rel : file_.parent_path() / rel;
        std::error_code ec;
        if (!fs::exists(t.path, ec)) {
          // Exporters often write an absolute path from the artist's machine: try the bare name.
          const fs::path beside = file_.parent_path() / rel.filename();
          if (fs::exists(beside, ec)) t.path = beside;
          else warn("texture file " + t.path.string() + " not found");
        }
      }
      scene_.textures.push_back(std::move(t));
    }
    if (uv != 0) warn("a texture uses UV set " + std::to_string(uv) + "; set 0 is used instead");
    return {it->second, 0};
  }

  Material convertMaterial(const aiMaterial& m) {
    Material out;
    aiString name;
    if (m.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) out.name = name.C_Str();
    if (!applyPbr(m, out)) applyPhong(m, out);
    out.luminanceTexture = texture(m, aiTextureType_EMISSIVE);
    applyTransparency(m, out);
    int i = 0;
    if (m.Get(AI_MATKEY_TWOSIDED, i) == AI_SUCCESS) out.twoSided = i != 0;
    else out.twoSided = true;  // most of these formats have no culling flag: render both sides
    return out;
  }

  // PBR sources (FBX Stingray/3ds Max Physical): the glTF mapping applies. False when the
  // material has no base colour and metallic factor.
  bool applyPbr(const aiMaterial& m, Material& out) {
    aiColor4D base;
    aiColor3D c;
    float f = 0;
    if (m.Get(AI_MATKEY_BASE_COLOR, base) != AI_SUCCESS || m.Get(AI_MATKEY_METALLIC_FACTOR, f) != AI_SUCCESS)
      return false;
    PbrInput in;
    in.baseColor = {base.r, base.g, base.b};
    in.alpha = base.a;
    in.metallic = f;
    if (m.Get(AI_MATKEY_ROUGHNESS_FACTOR, f) == AI_SUCCESS) in.roughness = f;
    if (m.Get(AI_MATKEY_COLOR_EMISSIVE, c) == AI_SUCCESS) in.emissive = toVec(c);
    applyMetallicRoughness(in, out);
    out.diffuseTexture = texture(m, aiTextureType_BASE_COLOR);
    if (!out.diffuseTexture.valid()) out.diffuseTexture = texture(m, aiTextureType_DIFFUSE);
    return true;
  }

  // Classic Phong/Lambert (OBJ Kd Ks Ka Ke Ns, FBX, Collada, 3DS).
  void applyPhong(const aiMaterial& m, Material& out) {
    aiColor3D c;
    float f = 0;
    if (m.Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) out.diffuse = toVec(c);
    out.ambient = out.diffuse;  // ambient light reflects like diffuse (Ka is usually 0 or a copy)
    out.specular = {0, 0, 0};
    if (m.Get(AI_MATKEY_COLOR_SPECULAR, c) == AI_SUCCESS) out.specular = toVec(c);
    if (m.Get(AI_MATKEY_SHININESS_STRENGTH, f) == AI_SUCCESS && f >= 0) out.specular = out.specular * f;
    // SHININESS is a Phong exponent for these formats (the 1 - roughness of the glTF importer is
    // not involved: glTF goes through tinygltf). 0 or absent: a broad highlight.
    out.phongExponent = 1;
    if (m.Get(AI_MATKEY_SHININESS, f) == AI_SUCCESS && f > 1) out.phongExponent = std::min(f, 10000.0f);
    if (m.Get(AI_MATKEY_COLOR_EMISSIVE, c) == AI_SUCCESS) out.luminance = toVec(c);
    if (m.Get(AI_MATKEY_REFLECTIVITY, f) == AI_SUCCESS && f > 0) {
      Vec3 rc{1, 1, 1};
      if (m.Get(AI_MATKEY_COLOR_REFLECTIVE, c) == AI_SUCCESS) rc = toVec(c);
      out.reflectivity = rc * std::min(f, 1.0f);
    }
    out.diffuseTexture = texture(m, aiTextureType_DIFFUSE);
  }

  // Opacity (or 1 - transparency), transmission and the index of refraction.
  void applyTransparency(const aiMaterial& m, Material& out) {
    float f = 0;
    if (m.Get(AI_MATKEY_OPACITY, f) == AI_SUCCESS) out.opacity = std::clamp(f, 0.0f, 1.0f);
    if (m.Get(AI_MATKEY_TRANSPARENCYFACTOR, f) == AI_SUCCESS && f > 0 && f <= 1 && out.opacity == 1) out.opacity = 1 - f;
    out.alphaMode = out.opacity < 1 ? AlphaMode::kBlend : AlphaMode::kOpaque;
    if (m.Get(AI_MATKEY_TRANSMISSION_FACTOR, f) == AI_SUCCESS && f > 0) {
      out.refraction = out.diffuse * f;
      out.diffuse = out.diffuse * (1 - f);
    }
    if (m.Get(AI_MATKEY_REFRACTI, f) == AI_SUCCESS && f >= 1) out.ior = f;
  }

  // --- meshes, nodes ------------------------------------------------------------------------

  void convertMesh(const aiMesh& m) {
    meshMap_.push_back(-1);
    if (!(m.mPrimitiveTypes & aiPrimitiveType_TRIANGLE) || m.mNumVertices == 0) return;
    Mesh out;
    out.name = m.mName.C_Str();
    out.material = m.mMaterialIndex;
    out.positions.resize(m.mNumVertices);
    for (unsigned v = 0; v < m.mNumVertices; ++v) out.positions[v] = toVec(m.mVertices[v]);
    if (m.mNormals) {
      out.normals.resize(m.mNumVertices);
      for (unsigned v = 0; v < m.mNumVertices; ++v) out.normals[v] = toVec(m.mNormals[v]);
    }
    if (m.mTextureCoords[0]) {
      out.uvs.resize(m.mNumVertices);
      for (unsigned v = 0; v < m.mNumVertices; ++v) out.uvs[v] = {m.mTextureCoords[0][v].x, 1.0f - m.mTextureCoords[0][v].y};
    }
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.indices.insert(out.indices.end(), {face.mIndices[0], face.mIndices[1], face.mIndices[2]});
    }
    if (out.indices.empty()) return;
    meshMap_.back() = static_cast<std::int32_t>(scene_.meshes.size());
    scene_.meshes.push_back(std::move(out));
  }

  void convertNodes() {
    std::vector<std::pair<const aiNode*, std::int32_t>> stack{{s_.mRootNode, -1}};
    while (!stack.empty()) {
      const auto [an, parent] = stack.back();
      stack.pop_back();
      const std::uint32_t id = static_cast<std::uint32_t>(scene_.nodes.size());
      Node n;
      n.name = an->mName.C_Str();
      n.parent = parent;
      setLocal(n, toMat(an->mTransformation));
      for (unsigned k = 0; k < an->mNumMeshes; ++k)
        if (an->mMeshes[k] < meshMap_.size() && meshMap_[an->mMeshes[k]] >= 0)
          n.meshes.push_back(static_cast<std::uint32_t>(meshMap_[an->mMeshes[k]]));
      scene_.nodes.push_back(n);
      nodeByName_.try_emplace(n.name, id);
      if (parent >= 0) scene_.nodes[static_cast<std::size_t>(parent)].children.push_back(id);
      else scene_.roots.push_back(id);
      for (unsigned c = an->mNumChildren; c-- > 0;)
        if (an->mChildren[c]) stack.push_back({an->mChildren[c], static_cast<std::int32_t>(id)});
    }
  }

  // A child of the node named `name` carrying the source's local frame (position, direction, up
  // in node space): render.md §5.3 item 2, lights and cameras arrive in node space.
  std::uint32_t frameNode(const std::string& name, Vec3 position, Vec3 forward, Vec3 up, const char* what) {
    auto it = nodeByName_.find(name);
    std::uint32_t parent = 0;
    if (it != nodeByName_.end()) parent = it->second;
    else warn(std::string(what) + " '" + name + "' has no node of the same name; placed at the root");
    if (!(length(forward) > 0)) forward = {0, 0, -1};
    if (!(length(up) > 0)) up = {0, 1, 0};
    Node n;
    n.name = name + " (" + what + " frame)";
    n.parent = static_cast<std::int32_t>(parent);
    setLocal(n, lookAlong(position, forward, up));
    const std::uint32_t id = static_cast<std::uint32_t>(scene_.nodes.size());
    scene_.nodes.push_back(n);
    scene_.nodes[parent].children.push_back(id);
    return id;
  }

  void convertCamera(const aiCamera& c) {
    Camera out;
    out.name = c.mName.C_Str();
    out.node = frameNode(out.name, toVec(c.mPosition), toVec(c.mLookAt), toVec(c.mUp), "camera");
    out.znear = c.mClipPlaneNear > 0 ? c.mClipPlaneNear : 1e-3f;
    out.zfar = c.mClipPlaneFar > out.znear ? c.mClipPlaneFar : std::numeric_limits<float>::infinity();
    out.aspect = c.mAspect > 0 ? c.mAspect : 0;
    if (c.mOrthographicWidth > 0) {
      out.projection = Projection::kOrthographic;
      out.xmag = c.mOrthographicWidth;
      out.ymag = out.aspect > 0 ? out.xmag / out.aspect : out.xmag;
      return scene_.cameras.push_back(out);
    }
    // aiCamera documents a half angle, but the Collada, FBX, 3DS and Blender readers of 5.2.5 all
    // store the full horizontal angle (Collada xfov 49.13 deg arrives as 0.8576 rad): keep it
    // full and horizontal; the vertical angle follows the image aspect (Camera::verticalFov).
    float h = c.mHorizontalFOV;
    if (!(h > 0 && h < 3.1f)) h = 0.8575560f;
    out.xfov = h;
    out.yfov = 2 * std::atan(std::tan(h / 2) / (out.aspect > 0 ? out.aspect : 1.0f));
    scene_.cameras.push_back(out);
  }

  void convertLight(const aiLight& l) {
    const std::string name = l.mName.C_Str();
    if (l.mType == aiLightSource_AMBIENT) {
      scene_.ambient = scene_.ambient + toVec(l.mColorAmbient) + toVec(l.mColorDiffuse);
      return;
    }
    Light out;
    out.name = name;
    switch (l.mType) {
      case aiLightSource_DIRECTIONAL: out.type = LightType::kDirectional; break;
      case aiLightSource_SPOT: out.type = LightType::kSpot; break;
      case aiLightSource_POINT: out.type = LightType::kPoint; break;
      default:
        warn("light '" + name + "': area and undefined lights become point lights");
        out.type = LightType::kPoint;
    }
    // Assimp folds intensity into the colour: split it back as max component x unit colour.
    const Vec3 c = toVec(l.mColorDiffuse);
    const float peak = std::max({c.x, c.y, c.z});
    out.intensity = peak > 0 ? peak : 0;
    out.color = peak > 0 ? c / peak : Vec3{1, 1, 1};
    out.attenuation = {std::max(0.0f, l.mAttenuationConstant), std::max(0.0f, l.mAttenuationLinear),
                       std::max(0.0f, l.mAttenuationQuadratic)};
    if (out.type == LightType::kSpot) {
      // Assimp's cone angles are full angles for every reader but glTF (which is not used here).
      out.innerCone = std::clamp(l.mAngleInnerCone / 2, 0.0f, 1.5707963f);
      out.outerCone = std::clamp(l.mAngleOuterCone / 2, 0.0f, 1.5707963f);
      if (out.outerCone <= out.innerCone) out.outerCone = std::min(out.innerCone + 1e-3f, 1.5707963f);
    }
    const Vec3 dir = out.type == LightType::kPoint ? Vec3{0, 0, -1} : toVec(l.mDirection);
    out.node = frameNode(name, toVec(l.mPosition), dir, toVec(l.mUp), "light");
    scene_.lights.push_back(out);
  }

  // --- animation ----------------------------------------------------------------------------

  void convertAnimation(const aiAnimation& a) {
    const double tps = a.mTicksPerSecond > 0 ? a.mTicksPerSecond : kDefaultTicksPerSecond;
    Animation out;
    out.name = a.mName.C_Str();
    for (unsigned k = 0; k < a.mNumChannels; ++k) {
      const aiNodeAnim& ch = *a.mChannels[k];
      auto it = nodeByName_.find(ch.mNodeName.C_Str());
      if (it == nodeByName_.end() || scene_.nodes[it->second].useMatrix) continue;
      // Assimp keeps only linear keys (render.md §5.3 item 4): STEP/CUBICSPLINE are lost.
      auto add = [&](AnimPath path, unsigned n, auto key) {
        if (n == 0) return;
        AnimChannel c;
        c.node = it->second;
        c.path = path;
        for (unsigned i = 0; i < n; ++i) {
          const auto [t, v] = key(i);
          if (!c.times.empty() && !(t >= c.times.back())) continue;  // drop out-of-order keys
          c.times.push_back(static_cast<float>(t / tps));
          c.values.push_back(v);
        }
        out.channels.push_back(std::move(c));
      };
      add(AnimPath::kTranslation, ch.mNumPositionKeys, [&](unsigned i) {
        const aiVectorKey& key = ch.mPositionKeys[i];
        return std::pair<double, Vec4>{key.mTime, {key.mValue.x, key.mValue.y, key.mValue.z, 0}};
      });
      add(AnimPath::kRotation, ch.mNumRotationKeys, [&](unsigned i) {
        const aiQuatKey& key = ch.mRotationKeys[i];
        return std::pair<double, Vec4>{key.mTime, {key.mValue.x, key.mValue.y, key.mValue.z, key.mValue.w}};
      });
      add(AnimPath::kScale, ch.mNumScalingKeys, [&](unsigned i) {
        const aiVectorKey& key = ch.mScalingKeys[i];
        return std::pair<double, Vec4>{key.mTime, {key.mValue.x, key.mValue.y, key.mValue.z, 0}};
      });
    }
    if (!out.channels.empty()) scene_.animations.push_back(std::move(out));
  }

  const aiScene& s_;
  fs::path file_;
  Scene scene_;
  std::vector<std::int32_t> meshMap_;  // aiMesh -> scene mesh, -1 when it had no triangles
  std::map<std::string, std::uint32_t> nodeByName_;
  std::map<std::string, std::int32_t> textureIndex_;
};

}  // namespace

// Assimp's OFF reader reserves memory for the header's vertex and face counts before reading
// them: a file claiming 3.5e11 vertices (assimp-testmodels invalid/OutOfMemory.off) keeps it
// busy for many seconds before it fails. Each vertex and face needs at least 6 bytes of text, so
// counts the file cannot hold are refused up front.
static Status checkOffCounts(const fs::path& file) {
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".off") return Status::ok();
  std::ifstream in(file, std::ios::binary);
  std::string magic;
  unsigned long long vertices = 0, faces = 0;
  if (!(in >> magic) || magic.find("OFF") == std::string::npos || !(in >> vertices >> faces)) return Status::ok();
  std::error_code ec;
  const unsigned long long size = fs::file_size(file, ec);
  if (ec) return Status::ok();
  if (vertices > size / 6 || faces > size / 6)
    return Status::corrupt("OFF header declares " + std::to_string(vertices) + " vertices and " + std::to_string(faces) +
                           " faces, more than a " + std::to_string(size) + "-byte file can hold");
  return Status::ok();
}

// Assimp 5.2's PLY reader never returns on a header without its `end_header` line: at the end
// of the file it reads the last line again, for ever (found by the scene_assimp fuzz target,
// docs/fuzzing.md). A worker would hang on such a scene, so a PLY file (by extension, or by the
// "ply" magic Assimp also recognises) whose first 64 KiB hold no `end_header` line is refused.
// Real headers are a few hundred bytes.
static Status checkPlyHeader(const fs::path& file) {
  constexpr std::size_t kMaxHeaderBytes = 64 << 10;
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::ifstream in(file, std::ios::binary);
  std::string head(kMaxHeaderBytes, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  if (ext != ".ply" && head.rfind("ply", 0) != 0) return Status::ok();
  for (std::size_t at = head.find("end_header"); at != std::string::npos; at = head.find("end_header", at + 1)) {
    std::size_t lineStart = at;  // the keyword may follow blanks, not other text (a comment)
    while (lineStart > 0 && (head[lineStart - 1] == ' ' || head[lineStart - 1] == '\t')) --lineStart;
    std::size_t lineEnd = at + 10;  // and nothing but blanks after it (Assimp loops on "end_headerX")
    while (lineEnd < head.size() && (head[lineEnd] == ' ' || head[lineEnd] == '\t')) ++lineEnd;
    const bool wholeLine = lineEnd == head.size() || head[lineEnd] == '\n' || head[lineEnd] == '\r';
    if (wholeLine && (lineStart == 0 || head[lineStart - 1] == '\n' || head[lineStart - 1] == '\r')) return Status::ok();
  }
  return Status::corrupt("PLY header has no end_header line in its first " + std::to_string(kMaxHeaderBytes) + " bytes");
}

// Assimp's validation lets a face without indices through (an ASCII PLY face line it could not
// parse), and its post-processing (Triangulate + SortByPType + FindDegenerates) then reads
// outside the mesh: the process dies (found by the scene_assimp fuzz target, docs/fuzzing.md).
// Every face must have indices, each naming a vertex of its mesh.
static Status checkFaces(const aiScene& scene) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      const std::string where = "mesh " + std::to_string(m) + " face " + std::to_string(f);
      if (face.mNumIndices == 0 || face.mIndices == nullptr) return Status::corrupt(where + ": no vertex indices");
      for (unsigned i = 0; i < face.mNumIndices; ++i)
        if (face.mIndices[i] >= mesh.mNumVertices)
          return Status::corrupt(where + ": vertex index " + std::to_string(face.mIndices[i]) + " of a mesh of " +
                                 std::to_string(mesh.mNumVertices) + " vertices");
    }
  }
  return Status::ok();
}

Result<Scene> importAssimp(const fs::path& file) {
  if (Status s = checkOffCounts(file); !s.isOk()) return s;
  if (Status s = checkPlyHeader(file); !s.isOk()) return s;
  try {
    // Assimp logs only through DefaultLogger, a null logger unless someone creates one: we
    // never do, so importing prints nothing.
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    importer.SetPropertyFloat(AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 80.0f);
    importer.SetPropertyBool(AI_CONFIG_PP_FD_REMOVE, true);
    importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
    // Read and validated first, post-processed only once checkFaces passed: the steps trust
    // the faces (ReadFile(kFlags) would run the same steps in the same order).
    const aiScene* s = importer.ReadFile(file.string(), aiProcess_ValidateDataStructure);
    if (!s) return Status::corrupt(firstLine(importer.GetErrorString(), "Assimp could not read the file"));
    if (Status faces = checkFaces(*s); !faces.isOk()) return faces;
    s = importer.ApplyPostProcessing(kFlags & ~unsigned(aiProcess_ValidateDataStructure));
    if (!s) return Status::corrupt(firstLine(importer.GetErrorString(), "Assimp could not process the file"));
    // AI_SCENE_FLAGS_INCOMPLETE (no meshes, e.g. a lights-only file) is left to validateScene,
    // which refuses a scene without triangles with a clearer message.
    return AssimpConverter(*s, file).run();
  } catch (const std::exception& e) {
    return Status::corrupt(std::string("Assimp import failed: ") + e.what());
  } catch (...) {
    return Status::corrupt("Assimp import failed");
  }
}

}  // namespace slabfarm::scene_import
