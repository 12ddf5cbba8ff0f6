# slabfarm_farm: what the master, the worker and the client share — the scene-bundle format
# (with the files a scene references), shader identities, and a job's render settings on the
# wire (RenderSettings <-> v1::JobSettings).
# May use: base, scene, settings, proto.
slabfarm_library(farm
  USES base scene settings proto
  PRIVATE_LIBS PkgConfig::SODIUM nlohmann_json::nlohmann_json)
