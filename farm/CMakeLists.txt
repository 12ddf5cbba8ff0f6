# slabfarm_farm: what the master, the worker and the client share — the scene-bundle format
# (with the files a scene references), shader identities, the slab-result layout (a slab's
# encoded rows and shader files as a `result` message, encoded by the worker and decoded by the
# master), and a job's render settings on the wire (RenderSettings <-> v1::JobSettings).
# May use: base, scene, layers, settings, proto.
slabfarm_library(farm
  USES base scene layers settings proto
  PRIVATE_LIBS PkgConfig::SODIUM nlohmann_json::nlohmann_json)
