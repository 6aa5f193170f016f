vehicles_module(behaviors vehicles::core)
