vehicles_module(core nlohmann_json::nlohmann_json fmt::fmt)
