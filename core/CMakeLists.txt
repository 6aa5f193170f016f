vehicles_module(core Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt)
