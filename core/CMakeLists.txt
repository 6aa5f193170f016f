vehicles_module(core nlohmann_json::nlohmann_json fmt::fmt)
# Headers for the project's own modules only (cache hints and their protocol): not installed.
target_include_directories(vehicles_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
target_include_directories(vehicles_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)
