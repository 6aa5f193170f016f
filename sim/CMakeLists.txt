vehicles_module(sim vehicles::core)
