// The shared libraries an ELF file says it needs (its DT_NEEDED entries), read from the file
// without loading it: the loader refuses a sanitizer-built plug-in in a plain vehicles before
// dlopen, because loading one would start the sanitizer's runtime, which ends the process.
#include "elf_needed.h"

#include <elf.h>

#include <cstring>
#include <fstream>

namespace vehicles::plugins {

namespace {

template <class T>
bool readAt(std::ifstream& in, std::uint64_t offset, T& out) {
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(&out), sizeof out);
  return static_cast<bool>(in);
}

}  // namespace

std::vector<std::string> neededLibraries(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  Elf64_Ehdr header{};
  if (!readAt(in, 0, header) || std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0 ||
      header.e_ident[EI_CLASS] != ELFCLASS64 || header.e_shentsize != sizeof(Elf64_Shdr)) {
    return {};
  }
  std::vector<Elf64_Shdr> sections(header.e_shnum);
  for (std::size_t i = 0; i < sections.size(); ++i) {
    if (!readAt(in, header.e_shoff + i * sizeof(Elf64_Shdr), sections[i])) return {};
  }
  std::vector<std::string> needed;
  for (const Elf64_Shdr& s : sections) {
    if (s.sh_type != SHT_DYNAMIC || s.sh_link >= sections.size()) continue;
    const Elf64_Shdr& strings = sections[s.sh_link];
    for (std::uint64_t at = 0; at + sizeof(Elf64_Dyn) <= s.sh_size; at += sizeof(Elf64_Dyn)) {
      Elf64_Dyn entry{};
      if (!readAt(in, s.sh_offset + at, entry) || entry.d_tag == DT_NULL) break;
      if (entry.d_tag != DT_NEEDED || entry.d_un.d_val >= strings.sh_size) continue;
      in.seekg(static_cast<std::streamoff>(strings.sh_offset + entry.d_un.d_val));
      std::string name;
      std::getline(in, name, '\0');
      if (in) needed.push_back(name);
    }
  }
  return needed;
}

}  // namespace vehicles::plugins
