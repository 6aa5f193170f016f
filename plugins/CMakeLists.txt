# Loading plug-in libraries (vehicles/plugin.h) into the process's registries: for the `vehicles`
# command, and for any program that wants its users' plug-ins.
vehicles_module(plugins vehicles::experiment vehicles::arbiters ${CMAKE_DL_LIBS})
