// Checking a value against its spec with every mistake collected
// (checkValue), filling in defaults (withDefaults), and the small readers other code uses.
#include "vehicles/core/params.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace vehicles {

namespace {

std::string rangeText(double min, double max) {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max) return fmt::format(" in [{}, {}]", min, max);
  if (has_min) return fmt::format(" >= {}", min);
  if (has_max) return fmt::format(" <= {}", max);
  return "";
}

// Whether a JSON number is an integer as JSON Schema counts one (draft 6 on): an integer
// literal, or a number with no fractional part (3.0), exactly representable.
bool integral(const Json& value) {
  if (value.is_number_integer()) return true;
  if (!value.is_number_float()) return false;
  const double v = value.get<double>();
  return std::isfinite(v) && std::floor(v) == v && std::abs(v) <= 9007199254740992.0;
}

// The value of a number, exact for 64-bit integer literals (a double rounds beyond 2^53).
long double exactValue(const Json& value) {
  if (value.is_number_unsigned()) return static_cast<long double>(value.get<std::uint64_t>());
  if (value.is_number_integer()) return static_cast<long double>(value.get<std::int64_t>());
  return static_cast<long double>(value.get<double>());
}

// One number: finite (an integer when asked) and in range.
void checkNumber(const Json& value, const JsonPointer& where, double min, double max, bool integer,
                 ErrorList& errors) {
  const std::string expected = (integer ? "an integer" : "a finite number") + rangeText(min, max);
  if (integer ? !integral(value) : !value.is_number()) {
    errors.add(ConfigError("", where.to_string(), expected, describe(value)));
    return;
  }
  if (!std::isfinite(value.get<double>())) {
    errors.add(ConfigError("", where.to_string(), expected, "a non-finite number"));
    return;
  }
  const long double v = exactValue(value);
  if (v < static_cast<long double>(min) || v > static_cast<long double>(max)) {
    errors.add(ConfigError("", where.to_string(), expected, describe(value)));
  }
}

// A key of the object at where that is none of allowed; what names the object ("a box").
ConfigError unknownKey(const JsonPointer& where, const std::string& key,
                       const std::vector<std::string>& allowed, const std::string& what) {
  return ConfigError("", (where / key).to_string(),
                     "one of the keys of " + what + ": " + joinNames(allowed),
                     "the unknown key \"" + key + "\"" + didYouMean(key, allowed));
}

// Whether value has the JSON type spec is written in (to pick an AnyOf's alternative).
bool sameJsonType(const ParamSpec& spec, const Json& value) {
  switch (spec.type) {
    case ParamType::Number:
    case ParamType::Integer:
      return value.is_number();
    case ParamType::Boolean:
      return value.is_boolean();
    case ParamType::String:
    case ParamType::Enum:
      return value.is_string();
    case ParamType::NumberList:
    case ParamType::Matrix:
    case ParamType::Array:
      return value.is_array();
    case ParamType::Json:
    case ParamType::Object:
    case ParamType::Map:
    case ParamType::Variant:
      return value.is_object();
    case ParamType::AnyOf:
      return std::any_of(spec.items.begin(), spec.items.end(),
                         [&](const ParamSpec& a) { return sameJsonType(a, value); });
  }
  return false;
}

// The alternative of an AnyOf a value is: the first of its JSON type whose required keys it has
// (an object), else the first of its JSON type; end() when none.
std::vector<ParamSpec>::const_iterator alternative(const ParamSpec& spec, const Json& value) {
  const auto has_required = [&](const ParamSpec& a) {
    return std::all_of(a.fields.begin(), a.fields.end(),
                       [&](const ParamSpec& f) { return !f.required() || value.contains(f.name); });
  };
  const auto fitting = std::find_if(spec.items.begin(), spec.items.end(), [&](const ParamSpec& a) {
    return sameJsonType(a, value) && (a.type != ParamType::Object || has_required(a));
  });
  if (fitting != spec.items.end()) return fitting;
  return std::find_if(spec.items.begin(), spec.items.end(),
                      [&](const ParamSpec& a) { return sameJsonType(a, value); });
}

std::string noun(const ParamSpec& spec) {
  if (!spec.what.empty()) return spec.what;
  switch (spec.type) {
    case ParamType::Number:
      return "a number";
    case ParamType::Integer:
      return "an integer";
    case ParamType::Boolean:
      return "true or false";
    case ParamType::String:
      return "a string";
    case ParamType::Enum:
      return "one of " + joinNames(spec.choices);
    case ParamType::NumberList:
    case ParamType::Matrix:
    case ParamType::Array:
      return "an array";
    default:
      return "an object";
  }
}

}  // namespace

void checkFields(const std::vector<ParamSpec>& fields, const std::string& what, const Json& value,
                 const JsonPointer& where, ErrorList& errors,
                 const std::vector<std::string>& also_allowed) {
  std::vector<std::string> allowed = also_allowed;
  for (const ParamSpec& f : fields) allowed.push_back(f.name);
  for (const auto& item : value.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
      errors.add(unknownKey(where, item.key(), allowed, what));
    }
  }
  for (const ParamSpec& f : fields) {
    const auto it = value.find(f.name);
    if (it != value.end()) {
      checkValue(f, *it, where / f.name, errors);
    } else if (f.required()) {
      errors.add(ConfigError("", (where / f.name).to_string(),
                             "the required key \"" + f.name + "\" of " + what +
                                 (f.doc.empty() ? "" : " (" + f.doc + ")"),
                             "no such key"));
    }
  }
}

void checkValue(const ParamSpec& spec, const Json& value, const JsonPointer& where,
                ErrorList& errors) {
  const std::string at = where.to_string();
  switch (spec.type) {
    case ParamType::Number:
      checkNumber(value, where, spec.min, spec.max, false, errors);
      break;
    case ParamType::Integer:
      checkNumber(value, where, spec.min, spec.max, true, errors);
      break;
    case ParamType::Boolean:
      if (!value.is_boolean()) errors.add(ConfigError("", at, "true or false", describe(value)));
      break;
    case ParamType::String:
      if (!value.is_string()) errors.add(ConfigError("", at, noun(spec), describe(value)));
      break;
    case ParamType::Enum: {
      const std::string expected = "one of " + joinNames(spec.choices);
      if (!value.is_string()) {
        errors.add(ConfigError("", at, expected, describe(value)));
        break;
      }
      const auto s = value.get<std::string>();
      if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
        errors.add(ConfigError("", at, expected, describe(value) + didYouMean(s, spec.choices)));
      }
      break;
    }
    case ParamType::NumberList:
      if (!value.is_array()) {
        errors.add(ConfigError("", at, "an array of numbers", describe(value)));
        break;
      }
      for (std::size_t i = 0; i < value.size(); ++i) {
        checkNumber(value[i], where / i, spec.min, spec.max, false, errors);
      }
      break;
    case ParamType::Matrix: {
      const std::string expected = spec.rows
                                       ? fmt::format("an array of {} rows of numbers", spec.rows)
                                       : std::string("an array of rows of numbers");
      if (!value.is_array() || (spec.rows && value.size() != spec.rows)) {
        errors.add(ConfigError("", at, expected, describe(value)));
        break;
      }
      for (std::size_t r = 0; r < value.size(); ++r) {
        const Json& row = value[r];
        if (!row.is_array() || row.empty()) {
          errors.add(ConfigError("", (where / r).to_string(), "a non-empty array of numbers",
                                 describe(row)));
        } else if (row.size() != value[0].size()) {
          errors.add(ConfigError("", (where / r).to_string(),
                                 fmt::format("a row of {} numbers like row 0", value[0].size()),
                                 describe(row)));
        } else {
          for (std::size_t c = 0; c < row.size(); ++c) {
            checkNumber(row[c], where / r / c, spec.min, spec.max, false, errors);
          }
        }
      }
      break;
    }
    case ParamType::Json:
      break;  // checked by its reader
    case ParamType::Object:
      if (!value.is_object()) {
        std::vector<std::string> keys;
        for (const ParamSpec& f : spec.fields) keys.push_back(f.name);
        errors.add(ConfigError("", at,
                               noun(spec) + " (an object with the keys " + joinNames(keys) + ")",
                               describe(value)));
        break;
      }
      checkFields(spec.fields, noun(spec), value, where, errors);
      break;
    case ParamType::Array: {
      const ParamSpec& item = spec.items.at(0);
      std::string expected;
      if (spec.min_items == spec.max_items) {  // "an array of 3 elements, each a number"
        expected = spec.what.empty()
                       ? fmt::format("an array of {} elements, each {}", spec.min_items, noun(item))
                       : fmt::format("{}, {} elements", spec.what, spec.min_items);
      } else {  // "an array of state names, at least 1"
        expected = spec.what.empty() ? "an array, each element " + noun(item) : spec.what;
        if (spec.min_items > 0) expected += fmt::format(", at least {}", spec.min_items);
      }
      if (!value.is_array() || value.size() < spec.min_items || value.size() > spec.max_items) {
        errors.add(ConfigError("", at, expected, describe(value)));
        break;
      }
      for (std::size_t i = 0; i < value.size(); ++i) checkValue(item, value[i], where / i, errors);
      break;
    }
    case ParamType::Map:
      if (!value.is_object()) {
        errors.add(ConfigError("", at,
                               spec.what.empty()
                                   ? "an object of named entries, each " + noun(spec.items.at(0))
                                   : spec.what,
                               describe(value)));
        break;
      }
      for (const auto& item : value.items()) {
        checkValue(spec.items.at(0), item.value(), where / item.key(), errors);
      }
      break;
    case ParamType::AnyOf: {
      const auto it = alternative(spec, value);
      if (it == spec.items.end()) {
        std::vector<std::string> nouns;
        for (const ParamSpec& a : spec.items) nouns.push_back(noun(a));
        std::string expected = nouns.empty() ? std::string() : nouns.front();
        for (std::size_t i = 1; i < nouns.size(); ++i) {
          expected += (i + 1 == nouns.size() ? " or " : ", ") + nouns[i];
        }
        errors.add(ConfigError("", at, expected, describe(value)));
        break;
      }
      checkValue(*it, value, where, errors);
      break;
    }
    case ParamType::Variant: {
      std::vector<std::string> tags;
      for (const ParamSpec& v : spec.items) tags.push_back(v.name);
      const std::string expected = "the " + spec.tag + ": one of " + joinNames(tags);
      if (!value.is_object()) {
        errors.add(ConfigError("", at, noun(spec) + " (an object)", describe(value)));
        break;
      }
      const auto tag = value.find(spec.tag);
      const JsonPointer tag_at = where / spec.tag;
      if (tag == value.end()) {
        errors.add(ConfigError("", tag_at.to_string(), expected, "no such key"));
        break;
      }
      if (!tag->is_string()) {
        errors.add(ConfigError("", tag_at.to_string(), expected, describe(*tag)));
        break;
      }
      const auto& name = tag->get_ref<const std::string&>();
      const auto chosen = std::find_if(spec.items.begin(), spec.items.end(),
                                       [&](const ParamSpec& v) { return v.name == name; });
      if (chosen == spec.items.end()) {
        errors.add(
            ConfigError("", tag_at.to_string(), expected, describe(*tag) + didYouMean(name, tags)));
        break;
      }
      checkFields(chosen->fields, noun(*chosen), value, where, errors, {spec.tag});
      break;
    }
  }
}

Json withDefaults(const ParamSpec& spec, const Json& value) {
  switch (spec.type) {
    case ParamType::Object: {
      Json out = value;
      for (const ParamSpec& f : spec.fields) {
        const auto it = value.find(f.name);
        if (it != value.end()) {
          out[f.name] = withDefaults(f, *it);
        } else if (!f.default_value.is_null()) {
          out[f.name] = f.default_value;
        }
      }
      return out;
    }
    case ParamType::Array: {
      Json out = Json::array();
      for (const Json& v : value) out.push_back(withDefaults(spec.items.at(0), v));
      return out;
    }
    case ParamType::Map: {
      Json out = Json::object();
      for (const auto& item : value.items()) {
        out[item.key()] = withDefaults(spec.items.at(0), item.value());
      }
      return out;
    }
    case ParamType::AnyOf: {
      const auto it = alternative(spec, value);
      return it == spec.items.end() ? value : withDefaults(*it, value);
    }
    case ParamType::Variant:
      for (const ParamSpec& v : spec.items) {
        if (value.value(spec.tag, Json()) == v.name) return withDefaults(v, value);
      }
      return value;
    default:
      return value;
  }
}

Json checked(const ParamSpec& spec, const Json& value, const JsonPointer& where) {
  ErrorList errors;
  checkValue(spec, value, where, errors);
  errors.throwIfAny();
  return withDefaults(spec, value);
}

Json readDocument(const ParamSpec& spec, const Json& document, const std::string& file) {
  try {
    return checked(spec, document, JsonPointer());
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
}

void rejectUnknownKeys(const Json& object, const JsonPointer& where,
                       const std::vector<std::string>& allowed, const std::string& what) {
  for (const auto& item : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
      throw unknownKey(where, item.key(), allowed, what);
    }
  }
}

void requireObject(const Json& value, const JsonPointer& where, const std::string& what) {
  if (!value.is_object()) throw ConfigError("", where.to_string(), what, describe(value));
}

double readNumber(const Json& value, const JsonPointer& where, double min, double max) {
  ErrorList errors;
  checkNumber(value, where, min, max, false, errors);
  errors.throwIfAny();
  return value.get<double>();
}

long long readInteger(const Json& value, const JsonPointer& where, long long min, long long max) {
  const std::string expected =
      "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!integral(value)) throw ConfigError("", where.to_string(), expected, describe(value));
  // (exact for integer literals, which a double would round beyond 2^53)
  const bool below = value.is_number_unsigned()  ? false
                     : value.is_number_integer() ? value.get<long long>() < min
                                                 : value.get<double>() < static_cast<double>(min);
  const bool above = value.is_number_unsigned()
                         ? value.get<unsigned long long>() > static_cast<unsigned long long>(max)
                     : value.is_number_integer() ? value.get<long long>() > max
                                                 : value.get<double>() > static_cast<double>(max);
  if (below || above) throw ConfigError("", where.to_string(), expected, describe(value));
  return value.is_number_float() ? static_cast<long long>(value.get<double>())
                                 : value.get<long long>();
}

std::string readString(const Json& value, const JsonPointer& where, const std::string& what) {
  if (!value.is_string()) throw ConfigError("", where.to_string(), what, describe(value));
  return value.get<std::string>();
}

}  // namespace vehicles
