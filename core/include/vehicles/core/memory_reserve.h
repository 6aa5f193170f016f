// Running out of memory as a clear error, not an abort. nlohmann::json's destructor allocates (a
// stack for the nested values it frees), and an allocation that fails inside a destructor ends
// the process. An application keeps a reserve of memory for that moment: the first failed
// allocation draws on half of it and succeeds, and the library, at points where an exception
// unwinds safely (each robot built, each tick), then throws std::bad_alloc; the second half
// lets that unwinding and the error message allocate.
#pragma once

#include <cstddef>

namespace vehicles {

// Sets aside size_bytes and installs a new-handler: at the first failed allocation it frees
// half the reserve and lets the allocation retry, marking memory as exhausted; at the second it
// frees the rest and throws std::bad_alloc; after that allocations fail as usual. For
// applications (the vehicles command calls it first thing); a library must not.
void installMemoryReserve(std::size_t size_bytes);

// True once the reserve has been drawn on.
bool memoryExhausted() noexcept;

// Throws std::bad_alloc when memory is exhausted; called where unwinding is safe.
void throwIfMemoryExhausted();

}  // namespace vehicles
