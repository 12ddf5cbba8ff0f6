// LayerShader (see layer_shader.h): finding, opening and checking a plug-in, its life-cycle
// calls, and the InitLayers callbacks.
#include "slabfarm/layer_shader.h"

#include "slabfarm/current_call.h"
#include "slabfarm/running_shader.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <new>
#include <set>
#include <system_error>

#include "layer_info_record.h"

#if !defined(SLABFARM_BUILTIN_SHADER_DIR) || !defined(SLABFARM_INSTALLED_SHADER_DIR)
#error "SLABFARM_BUILTIN_SHADER_DIR and SLABFARM_INSTALLED_SHADER_DIR must be defined (core/shaderhost/CMakeLists.txt)"
#endif

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

std::string hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%X", unsigned(v));
  return buf;
}

std::string versionText(uint32_t version) {
  return std::to_string(EI_LAYERS_API_MAJOR(version)) + "." +
         std::to_string(EI_LAYERS_API_MINOR(version));
}

bool isRegularFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// The InitLayers call in progress on this thread. HostLayerCreateProc and HostLayerEnumProc
// take no context argument (spec §3.1: the record is all they get), so the registry and the
// shader they act for cannot be passed to them; a thread_local set around the one call that
// hands them out finds them, and the API allows the callbacks only on that thread and during
// that call (EILayers.h), so nothing else can observe it. Outside it they return
// EI_ERR_BAD_STATE.
struct InitLayersCall {
  LayerRegistry* registry = nullptr;
  const LayerShader* shader = nullptr;
  std::vector<uint32_t>* created = nullptr;
  std::string error;  // the first bad record's message; fails the call whatever the shader does
};
thread_local InitLayersCall* tCurrentCall = nullptr;

void recordError(InitLayersCall& call, const std::string& message) {
  if (call.error.empty()) call.error = message;
}

SInt32 hostLayerCreate(EI_LayerInfoPtr record) {
  InitLayersCall* call = tCurrentCall;
  if (call == nullptr) return EI_ERR_BAD_STATE;
  try {  // no exception may cross back into the shader's C code
    if (record == nullptr) {
      recordError(*call, call->shader->label() + ": HostLayerCreateProc: record is NULL");
      return EI_ERR_BAD_PARAM;
    }
    const std::string where =
        call->shader->label() + ": layer '" + layerRecordNameForMessage(*record) + "': ";
    Result<LayerDescription> description = layerDescriptionFromRecord(*record, *call->registry);
    if (!description.ok()) {
      recordError(*call, where + description.status().message());
      return EI_ERR_BAD_PARAM;
    }
    Result<uint32_t> id = call->registry->create(description.value());
    if (!id.ok()) {
      recordError(*call, call->shader->label() + ": " + id.status().message());
      return EI_ERR_BAD_PARAM;
    }
    call->created->push_back(id.value());
    record->layerID = id.value();  // spec §3.1: filled on success only
    return EI_ERR_NONE;
  } catch (const std::bad_alloc&) {
    recordError(*call, call->shader->label() + ": HostLayerCreateProc: out of memory");
    return EI_ERR_NO_MEMORY;
  } catch (...) {
    recordError(*call, call->shader->label() + ": HostLayerCreateProc: internal error");
    return EI_ERR_BAD_PARAM;
  }
}

SInt32 hostLayerEnum(UInt32 index, EI_LayerInfoPtr out) {
  InitLayersCall* call = tCurrentCall;
  if (call == nullptr) return EI_ERR_BAD_STATE;
  try {
    const auto& layers = call->registry->layers();
    if (out == nullptr || index >= layers.size()) return EI_ERR_BAD_PARAM;  // the end, too
    *out = layerRecordFromLayer(layers[index]);
    return EI_ERR_NONE;
  } catch (...) {
    return EI_ERR_NO_MEMORY;  // only the copy can throw
  }
}

// Sets the thread's current call for the guard's lifetime (restoring the previous one, so a
// host that runs one InitLayers inside another's callback, which it does not, stays sound).

// A shader's C entry point must not throw, but one written in C++ might; the exception stops
// here instead of unwinding through the host.
// The shader's name is recorded for the thread meanwhile (running_shader.h): a crash inside
// the call names it.
template <class F>
bool callShader(const std::string& name, F&& f, SInt32& rc) {
  const RunningShader running(name.c_str());
  try {
    rc = f();
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace

// An installed binary (cmake --install, the .deb) finds the shaders installed beside it, from
// wherever it was put (docs/packaging.md "Where the shaders are"); a binary of the build tree,
// with no such folder next to it, finds the build's. Decided once per process.
std::string ShaderSearchPath::defaultBuiltInDirectory() {
  static const std::string dir = [] {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      const fs::path installed = self.parent_path().parent_path() / SLABFARM_INSTALLED_SHADER_DIR;
      if (fs::is_directory(installed, ec)) return installed.lexically_normal().string();
    }
    return std::string(SLABFARM_BUILTIN_SHADER_DIR);
  }();
  return dir;
}

std::vector<std::string> shaderSearchDirectories(const ShaderSearchPath& searchPath) {
  std::vector<std::string> dirs;
  for (const std::string& d : searchPath.directories)
    if (!d.empty()) dirs.push_back(d);
  if (const char* env = std::getenv("SLABFARM_SHADER_PATH")) {
    std::string_view rest(env);
    while (true) {
      const size_t colon = rest.find(':');
      const std::string_view d = rest.substr(0, colon);
      if (!d.empty()) dirs.emplace_back(d);
      if (colon == std::string_view::npos) break;
      rest = rest.substr(colon + 1);
    }
  }
  if (!searchPath.builtInDirectory.empty()) dirs.push_back(searchPath.builtInDirectory);
  return dirs;
}

std::string LayerShader::label() const { return "shader '" + name_ + "' (" + fileName_ + ")"; }

namespace {

// The file a spec names: the path itself, or NAME.so in the first search folder holding it.
// `name` gets the shader's name (the spec's, or the file's stem).
Result<std::string> locateShaderFile(const ShaderSpec& spec, const ShaderSearchPath& searchPath,
                                     std::string& name) {
  if (shaderSpecIsPath(spec.nameOrPath)) {
    name = fs::path(spec.nameOrPath).stem().string();
    if (!isRegularFile(spec.nameOrPath))
      return Status::ioError("shader '" + name + "' (" + spec.nameOrPath + "): no such file");
    return spec.nameOrPath;
  }
  name = spec.nameOrPath;
  const std::vector<std::string> dirs = shaderSearchDirectories(searchPath);
  for (const std::string& dir : dirs) {
    const std::string candidate = dir + "/" + spec.nameOrPath + ".so";
    if (isRegularFile(candidate)) return candidate;
  }
  std::string list;
  for (const std::string& dir : dirs) list += (list.empty() ? "" : ", ") + dir;
  return Status::ioError("shader '" + spec.nameOrPath + "': " + spec.nameOrPath +
                         ".so not found in " + (list.empty() ? "(no folders)" : list) +
                         " (--shader-path, SLABFARM_SHADER_PATH, built-in)");
}

}  // namespace

Result<std::unique_ptr<LayerShader>> LayerShader::load(const ShaderSpec& spec,
                                                       const ShaderSearchPath& searchPath) {
  if (spec.nameOrPath.empty()) return Status::invalidArgument("shader '': no name or path");
  std::unique_ptr<LayerShader> shader(new LayerShader());
  Result<std::string> file = locateShaderFile(spec, searchPath, shader->name_);
  if (!file.ok()) return file.status();
  std::error_code ec;
  const fs::path absolute = fs::absolute(file.value(), ec);
  shader->fileName_ = ec ? file.value() : absolute.lexically_normal().string();
  if (Status st = shader->open(); !st.isOk()) return st;
  if (Status st = shader->readInformation(); !st.isOk()) return st;
  if (Status st = shader->initialize(spec); !st.isOk()) return st;
  return shader;
}

Status LayerShader::failure(const std::string& what) const {
  return Status::invalidArgument(label() + ": " + what);
}

Status LayerShader::open() {
  // dlopen with a '/' in the name never searches LD_LIBRARY_PATH, so we open exactly this file.
  handle_ = dlopen(fileName_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle_ == nullptr) {
    const char* why = dlerror();
    return failure(std::string("dlopen failed: ") + (why ? why : "unknown error"));
  }
  auto symbol = [&](const char* name) { return dlsym(handle_, name); };
  information_ = reinterpret_cast<EIShaderInformationEntry>(symbol(EI_SYMBOL_SHADER_INFORMATION));
  initialize_ = reinterpret_cast<EIShaderInitializeEntry>(symbol(EI_SYMBOL_SHADER_INITIALIZE));
  cleanup_ = reinterpret_cast<EIShaderCleanupEntry>(symbol(EI_SYMBOL_SHADER_CLEANUP));
  initLayers_ = reinterpret_cast<EIShaderInitLayersEntry>(symbol(EI_SYMBOL_SHADER_INIT_LAYERS));
  fillLayers_ = reinterpret_cast<EIShaderFillLayersEntry>(symbol(EI_SYMBOL_SHADER_FILL_LAYERS));
  slabLayers_ = reinterpret_cast<EIShaderSlabLayersEntry>(symbol(EI_SYMBOL_SHADER_SLAB_LAYERS));
  procLayers_ = reinterpret_cast<EIShaderProcLayersEntry>(symbol(EI_SYMBOL_SHADER_PROC_LAYERS));
  const std::pair<const char*, bool> required[] = {
      {EI_SYMBOL_SHADER_INFORMATION, information_ != nullptr},
      {EI_SYMBOL_SHADER_INITIALIZE, initialize_ != nullptr},
      {EI_SYMBOL_SHADER_CLEANUP, cleanup_ != nullptr},
      {EI_SYMBOL_SHADER_INIT_LAYERS, initLayers_ != nullptr}};
  for (const auto& [name, found] : required)
    if (!found) return failure(std::string("does not export ") + name + " (required)");
  return Status::ok();
}

Status LayerShader::readInformation() {
  std::memset(&info_, 0, sizeof info_);  // the API: the host zeroes *info
  SInt32 rc = 0;
  if (!callShader(name_, [&] { return information_(&info_); }, rc))
    return failure("EIShaderInformation threw an exception");
  if (rc != 0) return failure("EIShaderInformation returned " + std::to_string(rc));
  const uint32_t version = info_.apiVersion;
  if (EI_LAYERS_API_MAJOR(version) != EI_LAYERS_API_VERSION_MAJOR)
    return failure("built for API " + versionText(version) + ", this host is " +
                   versionText(EI_LAYERS_API_VERSION));
  const uint32_t features = info_.shaderFeaturesFlag;
  constexpr uint32_t kKnownFeatures =
      shaderFillLayersFlag | shaderSlabLayersFlag | shaderProcLayersFlag | shaderProcPSDNameFlag;
  if (features & ~kKnownFeatures)
    return failure("feature bits " + hex(features & ~kKnownFeatures) + " unknown to this host (API " +
                   versionText(EI_LAYERS_API_VERSION) + ")");
  const struct { uint32_t flag; const char* flagName; const char* symbolName; bool found; } optional[] = {
      {shaderFillLayersFlag, "shaderFillLayersFlag", EI_SYMBOL_SHADER_FILL_LAYERS, fillLayers_ != nullptr},
      {shaderSlabLayersFlag, "shaderSlabLayersFlag", EI_SYMBOL_SHADER_SLAB_LAYERS, slabLayers_ != nullptr},
      {shaderProcLayersFlag, "shaderProcLayersFlag", EI_SYMBOL_SHADER_PROC_LAYERS, procLayers_ != nullptr}};
  for (const auto& o : optional)
    if ((features & o.flag) && !o.found)
      return failure(std::string("sets ") + o.flagName + " but does not export " + o.symbolName);
  if ((features & shaderProcPSDNameFlag) && !(features & shaderProcLayersFlag))
    return failure("sets shaderProcPSDNameFlag without shaderProcLayersFlag");
  // The display name is informational: a bad one is replaced, not refused.
  const size_t nameLength = std::min<size_t>(info_.shaderName[0], 63);
  displayName_.assign(reinterpret_cast<const char*>(info_.shaderName + 1), nameLength);
  return Status::ok();
}

Status LayerShader::initialize(const ShaderSpec& spec) {
  std::vector<EIShaderParam> params;
  params.reserve(spec.params.size());
  for (const auto& [key, value] : spec.params) params.push_back({key.c_str(), value.c_str()});
  EIShaderInitializeRec init;
  std::memset(&init, 0, sizeof init);
  init.paramCount = UInt32(params.size());
  init.params = params.empty() ? nullptr : params.data();
  init.shaderFileName = fileName_.c_str();
  SInt32 rc = 0;
  if (!callShader(name_, [&] { return initialize_(&init); }, rc))
    return failure("EIShaderInitialize threw an exception");
  if (rc != 0) return failure("EIShaderInitialize returned " + std::to_string(rc));
  shaderData_ = init.shaderData;
  initialized_ = true;
  return Status::ok();
}

Status LayerShader::initLayers(LayerRegistry& registry) {
  if (layersInitialized_)
    return Status::invalidArgument(label() + ": EIShaderInitLayers called twice");
  layersInitialized_ = true;
  InitLayersCall call;
  call.registry = &registry;
  call.shader = this;
  call.created = &layerIds_;
  // The record's fields are all the spec lists for this phase (§3.1): the private data and
  // theRenderPassID, "reserved, actually not used", so 0.
  EIShaderInitLayersRec rec;
  std::memset(&rec, 0, sizeof rec);
  rec.shaderData = shaderData_;
  rec.theRenderPassID = 0;
  rec.HostLayerCreateProc = &hostLayerCreate;
  rec.HostLayerEnumProc = &hostLayerEnum;
  SInt32 rc = 0;
  bool returned;
  {
    CurrentCall<InitLayersCall> current(tCurrentCall, &call);
    returned = callShader(name_, [&] { return initLayers_(&rec); }, rc);
  }
  // A bad record is the more useful message, and fails the call even if the shader went on.
  if (!call.error.empty()) return Status::invalidArgument(call.error);
  if (!returned) return Status::invalidArgument(label() + ": EIShaderInitLayers threw an exception");
  if (rc != 0)
    return Status::invalidArgument(label() + ": EIShaderInitLayers returned " + std::to_string(rc));
  return Status::ok();
}

// The result of one call into a shader, as the frame's error when it failed.
static Status entryResult(const LayerShader& shader, const char* entry, bool returned, SInt32 rc) {
  if (!returned) return Status::invalidArgument(shader.label() + ": " + entry + " threw an exception");
  if (rc != 0) return Status::invalidArgument(shader.label() + ": " + entry + " returned " + std::to_string(rc));
  return Status::ok();
}

Status LayerShader::fillLayers(EIShaderShadeRec& rec) const {
  rec.shaderData = shaderData_;
  SInt32 rc = 0;
  const bool returned = callShader(name_, [&] { return fillLayers_(&rec); }, rc);
  if (returned && rc == 0) return Status::ok();  // the hot path: no message built
  return entryResult(*this, EI_SYMBOL_SHADER_FILL_LAYERS, returned, rc);
}

Status LayerShader::slabLayers(EIShaderSlabLayersRec& rec) {
  rec.shaderData = shaderData_;
  SInt32 rc = 0;
  const bool returned = callShader(name_, [&] { return slabLayers_(&rec); }, rc);
  return entryResult(*this, EI_SYMBOL_SHADER_SLAB_LAYERS, returned, rc);
}

Status LayerShader::procLayers(EIShaderProcLayersRec& rec) {
  rec.shaderData = shaderData_;
  SInt32 rc = 0;
  const bool returned = callShader(name_, [&] { return procLayers_(&rec); }, rc);
  return entryResult(*this, EI_SYMBOL_SHADER_PROC_LAYERS, returned, rc);
}

Status LayerShader::cleanup() {
  if (!initialized_) return Status::ok();
  initialized_ = false;
  SInt32 rc = 0;
  const bool returned = callShader(name_, [&] { return cleanup_(shaderData_); }, rc);
  return entryResult(*this, EI_SYMBOL_SHADER_CLEANUP, returned, rc);
}

LayerShader::~LayerShader() {
  // Nothing can report a failed Cleanup from a destructor; callers that can, call cleanup().
  (void)cleanup();
  if (handle_ != nullptr) dlclose(handle_);  // last: the shader's code lives in it
}

}  // namespace slabfarm
