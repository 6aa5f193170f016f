add_executable(vehicles_cli main.cpp commands.cpp)
set_target_properties(vehicles_cli PROPERTIES OUTPUT_NAME vehicles)
target_link_libraries(vehicles_cli PRIVATE vehicles::sim CLI11::CLI11 fmt::fmt vehicles_warnings)
install(TARGETS vehicles_cli RUNTIME DESTINATION bin)
