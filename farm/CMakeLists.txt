# slabfarm_farm: what the master, the worker and the client share — the scene-bundle format
# (with the files a scene references) and shader identities.
# May use: base, scene.
slabfarm_library(farm
  USES base scene
  PRIVATE_LIBS PkgConfig::SODIUM nlohmann_json::nlohmann_json)
