// The thread's running shader (slabfarm/running_shader.h).
#include "slabfarm/running_shader.h"

namespace slabfarm {
namespace {
thread_local const char* tRunningShader = nullptr;
}  // namespace

const char* runningShaderName() noexcept { return tRunningShader; }

RunningShader::RunningShader(const char* name) noexcept : previous_(tRunningShader) { tRunningShader = name; }
RunningShader::~RunningShader() { tRunningShader = previous_; }

}  // namespace slabfarm
