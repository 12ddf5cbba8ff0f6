# slabfarm_farm: what the master, the worker and the client share — the scene-bundle format
# (with the files a scene references), shader identities, the slab-result layout (a slab's
# encoded rows and shader files as a `result` message, encoded by the worker and decoded by the
# master), a job's render settings on the wire (RenderSettings <-> v1::JobSettings), and the
# JSON objects of a job and a worker the CLI's --json and the master's HTTP API share
# (status_json.h; docs/api.md).
# May use: base, scene, layers, settings, proto.
slabfarm_library(farm
  USES base scene layers settings proto
  PUBLIC_LIBS nlohmann_json::nlohmann_json  # status_json.h returns its objects
  PRIVATE_LIBS PkgConfig::SODIUM)
