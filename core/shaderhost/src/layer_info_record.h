// Conversion between the C API's EI_LayerInfoRec (EILayers.h, spec §3.1) and the host's
// LayerDescription (layer_registry.h): the one place that reads a shader's record field by
// field, so every rule of docs/shader-api.md ("The host: loading and InitLayers") is here.
// Pure functions; thread-safe. The record is the caller's (the shader's) and is only read.
#pragma once

#include <string>

#include "ei/EILayers.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Validates every field of `record` and converts it. `registry` holds the layers that exist
// (the parent must be one of them). An error names the field and why, without the layer:
// "layerDataType = 9: must be 0..3 (LDATA_*)"; the caller adds the shader and the layer name.
// layerID is an output field and is ignored.
Result<LayerDescription> layerDescriptionFromRecord(const EI_LayerInfoRec& record,
                                                    const LayerRegistry& registry);

// The record HostLayerEnumProc hands out for a registered layer: every field filled, the
// name as a Pascal string, layerReserved zero.
EI_LayerInfoRec layerRecordFromLayer(const RegisteredLayer& layer);

// The record's layer name for messages: the name itself when it is printable UTF-8, else its
// bytes as printable ASCII (a bad length byte or bad UTF-8 still gives something to read).
std::string layerRecordNameForMessage(const EI_LayerInfoRec& record);

}  // namespace slabfarm
