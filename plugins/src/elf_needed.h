#pragma once

#include <string>
#include <vector>

namespace vehicles::plugins {

// The DT_NEEDED entries of a 64-bit ELF file ("libasan.so.8", ...); empty when the file is not
// one or cannot be read (dlopen then says why).
std::vector<std::string> neededLibraries(const std::string& path);

}  // namespace vehicles::plugins
