# core/: the renderer and its file formats, as eight libraries added bottom-up. Dependencies
# point one way (docs/architecture.md draws them); none of them uses the network.
add_subdirectory(base)
add_subdirectory(psd)
add_subdirectory(scene)
add_subdirectory(layers)
add_subdirectory(settings)
add_subdirectory(shaderhost)
add_subdirectory(render)
add_subdirectory(job)

# Every core library, for the unit tests that cover them all.
set(SLABFARM_CORE_LIBRARIES slabfarm_base slabfarm_psd slabfarm_scene slabfarm_layers
    slabfarm_settings slabfarm_shaderhost slabfarm_render slabfarm_job PARENT_SCOPE)
