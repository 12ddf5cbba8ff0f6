// The render settings' flags (render_setting_flags.h).
#include "render_setting_flags.h"

namespace slabfarm::cli {

void RenderSettingFlags::addTo(CLI::App& command) {
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    if (row.flag == nullptr) continue;  // a job key only (width, height)
    Flag& f = flags_.emplace_back(Flag{&row, {}, nullptr});
    const std::string help = std::string(row.doc) + " (" + renderSettingValues(row) +
                             "; default: " + renderSettingDefault(row) + ")";
    f.option = command.add_option(row.flag, f.value, help)->type_name(row.flagValue);
  }
}

bool RenderSettingFlags::given(std::string_view name) const {
  for (const Flag& f : flags_) {
    if (name == f.setting->name) return f.option->count() > 0;
  }
  return false;
}

Status RenderSettingFlags::applyTo(RenderSettings& settings) const {
  for (const Flag& f : flags_) {
    if (f.option->count() == 0) continue;
    if (Status st = f.setting->apply(settings, f.value); !st.isOk())
      return st.withContext(std::string(f.setting->flag) + " " + f.value);
  }
  return Status::ok();
}

}  // namespace slabfarm::cli
