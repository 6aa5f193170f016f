vehicles_module(sim vehicles::core vehicles::behaviors vehicles::arbiters)
