vehicles_module(builtins vehicles::behaviors vehicles::arbiters)
