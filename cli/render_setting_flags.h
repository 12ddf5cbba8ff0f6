// RenderSettingFlags: the `slabfarm render` flags of the render settings, one CLI11 option per
// row of the settings table that has a flag (render_setting_table.h). Each flag takes the
// setting's text form, so a flag and the job key of the same name accept the same values with
// the same reasons; --help shows the row's values, doc and default.
//
// Ownership: CLI11 writes into the values held here, so the object must outlive parsing and
// stay where it is (hold it in the command's options, not in a container that moves it).
// Thread contract: the main thread, like the rest of option parsing.
#pragma once

#include <deque>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "slabfarm/render_setting_table.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm::cli {

class RenderSettingFlags {
 public:
  // Adds --size, --subpixels, ... to `command`, in table order.
  void addTo(CLI::App& command);
  // Whether the setting's flag was given (REQUIRES: addTo was called; `name` has a flag).
  bool given(std::string_view name) const;
  // Applies each given flag over `settings`, in table order. Error: the flag, its value and the
  // reason ("--subpixels 9: must be 1..8"); `settings` keeps what was applied before it.
  Status applyTo(RenderSettings& settings) const;

 private:
  struct Flag {
    const RenderSettingDescriptor* setting;
    std::string value;
    CLI::Option* option = nullptr;
  };
  std::deque<Flag> flags_;  // a deque: CLI11 holds references to each value
};

}  // namespace slabfarm::cli
