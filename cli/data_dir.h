// Where the `vehicles` command finds its shipped data (configs/, schema/): `vehicles --data-dir`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace vehicles::cli {

// The folder of the shipped data, found from the executable's own location (/proc/self/exe):
// <executable's folder>/../share/vehicles when it holds configs/robots/epuck.json (the command
// installed in a prefix, or in an extracted .deb tree), else the source tree this build came
// from when that still holds it (the command in its build folder); nullopt when neither does.
std::optional<std::filesystem::path> dataDir();

// What --data-dir says when dataDir() finds nothing: the two places it looked.
std::string dataDirNotFound();

}  // namespace vehicles::cli
