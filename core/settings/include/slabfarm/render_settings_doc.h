// renderSettingsMarkdown: the settings table of docs/render-settings.md, made from the rows of
// the settings table (render_setting_table.h) — key, flag, TOML type, default, accepted values
// and the one-line doc of every setting, one markdown row each. `slabfarm render
// --settings-table` prints it; tests/unit/render_settings_doc_test.cpp fails when the docs'
// copy differs. Thread contract: a pure function.
#pragma once

#include <string>

namespace slabfarm {

// The table, header line first, each line ending in '\n'.
std::string renderSettingsMarkdown();

}  // namespace slabfarm
