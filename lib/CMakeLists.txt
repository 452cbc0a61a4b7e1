# The product libraries; dependencies point down only (docs/architecture.md):
# pipeline -> {search, core}, io -> core, search -> core, sim -> core.
add_subdirectory(core)
add_subdirectory(search)
add_subdirectory(sim)
add_subdirectory(io)
add_subdirectory(pipeline)
