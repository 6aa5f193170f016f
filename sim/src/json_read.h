// Small readers for the simulator's JSON documents (robot models, scenarios): each checks type
// and range and throws ConfigError with the value's JSON pointer.
#pragma once

#include <limits>
#include <string>

#include "numbers.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"

namespace vehicles::sim::detail {

// A number at object[key] in [min, max], or def when absent.
inline double number(const Json& object, const JsonPointer& where, const char* key, double def,
                     double min, double max) {
  auto it = object.find(key);
  return it == object.end() ? def : readNumber(*it, where / key, min, max);
}

// A required number at object[key] in [min, max].
inline double requiredNumber(const Json& object, const JsonPointer& where, const char* key,
                             double min, double max) {
  auto it = object.find(key);
  if (it == object.end()) {
    throw ConfigError("", (where / key).to_string(), std::string("the number \"") + key + "\"",
                      "no such key");
  }
  return readNumber(*it, where / key, min, max);
}

inline bool boolean(const Json& object, const JsonPointer& where, const char* key, bool def) {
  auto it = object.find(key);
  if (it == object.end()) return def;
  if (!it->is_boolean()) {
    throw ConfigError("", (where / key).to_string(), "true or false", describe(*it));
  }
  return it->get<bool>();
}

inline long long integer(const Json& object, const JsonPointer& where, const char* key,
                         long long def, long long min, long long max) {
  auto it = object.find(key);
  return it == object.end() ? def : readInteger(*it, where / key, min, max);
}

inline std::string string(const Json& object, const JsonPointer& where, const char* key,
                          const std::string& def) {
  auto it = object.find(key);
  return it == object.end() ? def : readString(*it, where / key, "a string");
}

}  // namespace vehicles::sim::detail
