# slabfarm_settings: RenderSettings (the settings table, validation, text forms), shader specs
# and TOML job files (toml++ stays out of the public headers).
# May use: base, psd, layers.
slabfarm_library(settings
  USES base psd layers
  PRIVATE_LIBS tomlplusplus::tomlplusplus)
