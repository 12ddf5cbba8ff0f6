# slabfarm_settings: RenderSettings and the settings table (every setting declared once: name,
# TOML type, range, flag, doc, parser; validation, text forms and the docs' table derive from
# it), shader specs, TOML job files read and written (toml++ stays out of the public
# headers), and a job's size limits (job_limits.h).
# May use: base, psd, layers.
slabfarm_library(settings
  USES base psd layers
  PRIVATE_LIBS tomlplusplus::tomlplusplus)
