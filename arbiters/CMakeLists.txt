vehicles_module(arbiters vehicles::core)
