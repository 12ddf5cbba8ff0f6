// LayerShader: one loaded layer-shader plug-in instance (a shared library implementing
// ei/EILayers.h), from dlopen to dlclose: load() finds the file, checks its entry points,
// API version and feature bits, and calls EIShaderInformation and EIShaderInitialize;
// initLayers() runs EIShaderInitLayers against a LayerRegistry; fillLayers/slabLayers/
// procLayers make the render-phase calls (the records and callbacks are the caller's: the
// renderer and the Proc phase); cleanup() (or the destructor) calls EIShaderCleanup, only after
// a successful Initialize, and the destructor then dlclose. docs/shader-api.md has the search
// order, the errors and the validation rules.
//
// Ownership: the instance owns the library handle and the shader's private data (through the
// shader's Cleanup). Layers it creates belong to the registry.
// Thread contract: one thread at a time per instance (the API's serial calls), except
// fillLayers, which render threads call concurrently (the API's one concurrent entry point);
// initLayers uses a thread_local context, so instances on different threads do not interfere.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ei/EILayers.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/shader_spec.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Where names are looked up: `directories` (--shader-path) first, then SLABFARM_SHADER_PATH
// (colon-separated, read at load time), then `builtInDirectory`.
struct ShaderSearchPath {
  std::vector<std::string> directories;
  std::string builtInDirectory = defaultBuiltInDirectory();
  // The bundled shaders' folder: BINARY/../lib/slabfarm/shaders when it exists (an installed
  // binary, docs/packaging.md), else this build's ${CMAKE_BINARY_DIR}/lib/shaders.
  static std::string defaultBuiltInDirectory();
};
// The folders a name is looked up in, in order (empty entries dropped).
std::vector<std::string> shaderSearchDirectories(const ShaderSearchPath& searchPath);

class LayerShader {
 public:
  // Finds, opens and initialises the plug-in. Errors are one line naming the shader and file.
  static Result<std::unique_ptr<LayerShader>> load(const ShaderSpec& spec,
                                                   const ShaderSearchPath& searchPath);
  ~LayerShader();
  LayerShader(const LayerShader&) = delete;
  LayerShader& operator=(const LayerShader&) = delete;

  // Calls EIShaderInitLayers; the layers it creates are appended to `registry` (its
  // HostLayerEnumProc sees what `registry` already holds). Once per instance. A bad layer
  // record fails this even when the shader ignores the callback's code. On failure the
  // registry keeps the layers created before the error; the frame fails, so callers drop it.
  Status initLayers(LayerRegistry& registry);

  const std::string& name() const { return name_; }          // the spec's name (or file stem)
  const std::string& fileName() const { return fileName_; }  // absolute path of the .so
  const std::string& displayName() const { return displayName_; }  // EIShaderInfoRec name
  uint32_t apiVersion() const { return info_.apiVersion; }
  uint32_t features() const { return info_.shaderFeaturesFlag; }
  uint32_t shaderVersion() const { return info_.shaderVersion; }
  // Ids of the layers this instance created, in creation order.
  const std::vector<uint32_t>& layerIds() const { return layerIds_; }

  bool fills() const { return (info_.shaderFeaturesFlag & shaderFillLayersFlag) != 0; }
  bool slabs() const { return (info_.shaderFeaturesFlag & shaderSlabLayersFlag) != 0; }
  bool processes() const { return (info_.shaderFeaturesFlag & shaderProcLayersFlag) != 0; }
  // The shader's private data (from Initialize), which every record's shaderData carries.
  void* shaderData() const { return shaderData_; }

  // The render-phase entry points. Each sets rec.shaderData and calls the shader; a non-zero
  // return (or an exception out of a C++ plug-in) is "shader 'NAME' (FILE): EIShaderX returned
  // N". REQUIRES the matching feature (fills(), slabs(), processes()).
  Status fillLayers(EIShaderShadeRec& rec) const;  // concurrent
  Status slabLayers(EIShaderSlabLayersRec& rec);
  Status procLayers(EIShaderProcLayersRec& rec);
  // Calls EIShaderCleanup now (once; the destructor does it otherwise): a non-zero return fails
  // the render that used the shader.
  Status cleanup();

  // "shader 'NAME' (FILE)": the prefix of every message about this instance.
  std::string label() const;

 private:
  LayerShader() = default;
  // The steps of load(), in order: dlopen and the entry points; EIShaderInformation and its
  // checks (API version, features against exports); EIShaderInitialize with the spec's params.
  Status open();
  Status readInformation();
  Status initialize(const ShaderSpec& spec);
  Status failure(const std::string& what) const;  // "shader 'NAME' (FILE): what"

  std::string name_, fileName_, displayName_;
  void* handle_ = nullptr;
  EIShaderInfoRec info_{};
  EIShaderInformationEntry information_ = nullptr;
  EIShaderInitializeEntry initialize_ = nullptr;
  EIShaderCleanupEntry cleanup_ = nullptr;
  EIShaderInitLayersEntry initLayers_ = nullptr;
  EIShaderFillLayersEntry fillLayers_ = nullptr;
  EIShaderSlabLayersEntry slabLayers_ = nullptr;
  EIShaderProcLayersEntry procLayers_ = nullptr;
  void* shaderData_ = nullptr;
  bool initialized_ = false;      // Initialize returned 0 and Cleanup has not run yet
  bool layersInitialized_ = false;
  std::vector<uint32_t> layerIds_;
};

}  // namespace slabfarm
