// The one description of what a JSON document may hold: a ParamSpec names a value (a node's
// parameter, or a document's key) and gives its type, default, hard range, doc (with units), an
// optional typical range, and for objects, arrays, maps and alternatives the specs inside. Every
// reader checks its document against its spec (checkValue: every mistake, each at its JSON
// pointer), reads the values with the defaults filled in (withDefaults), and the JSON Schema is
// generated from the same spec (paramSchema), so that reader and schema cannot disagree.
#pragma once

#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vehicles/core/errors.h"

namespace vehicles {

using Json = nlohmann::json;
using JsonPointer = nlohmann::json::json_pointer;

enum class ParamType {
  Number,      // finite double within [min, max]
  Integer,     // integer within [min, max]
  Boolean,     //
  String,      // any string
  Enum,        // one of choices
  NumberList,  // array of finite numbers, each within [min, max]
  Matrix,      // array of `rows` arrays of finite numbers (rows == 0: any), each within [min, max]
  Json,        // checked by its reader; `schema` gives its JSON Schema
  Object,      // an object of `fields` (and "doc"); other keys are refused
  Array,       // an array of items[0], with min_items..max_items elements
  Map,         // an object of names (any key) to items[0]
  AnyOf,       // one of `items`, told apart by their JSON type (a Json alternative: an object)
  Variant,     // an object whose `tag` key names which of `items` (Objects named by tag) it is
};

struct ParamSpec {
  std::string name;  // the key ("" for an array's item, a map's value or an alternative)
  ParamType type = ParamType::Number;
  Json default_value;     // null with optional == false: the parameter is required
  bool optional = false;  // may be absent with no default
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // Enum
  std::size_t rows = 0;              // Matrix
  std::string doc;                   // one line, with units
  // Json: the JSON Schema of the value; any other type: keywords added to its generated schema
  // for what ties values together, which the reader checks itself (e.g. "oneOf" of key sets).
  Json schema;
  // Number: the range values usually fall in, inside [min, max]; a value outside it is allowed
  // but warned about (typicalRangeWarnings), with typical_hint (e.g. "is it in milliseconds?").
  double typical_min = -std::numeric_limits<double>::infinity();
  double typical_max = std::numeric_limits<double>::infinity();
  std::string typical_hint;
  // Object, Map, Variant, AnyOf and their alternatives: the value's name in messages
  // ("a box", "a vehicle file name").
  std::string what;
  std::vector<ParamSpec> fields;  // Object
  std::vector<ParamSpec> items;   // Array and Map: one; AnyOf: the alternatives; Variant: objects
  std::size_t min_items = 0;      // Array
  std::size_t max_items = std::numeric_limits<std::size_t>::max();
  std::string tag;  // Variant: the key naming the variant ("kind", "type")

  bool required() const { return default_value.is_null() && !optional; }
  const ParamSpec* field(const std::string& key) const;

  // The same parameter with a typical range.
  ParamSpec typically(double lo, double hi, std::string hint = "") && {
    typical_min = lo;
    typical_max = hi;
    typical_hint = std::move(hint);
    return std::move(*this);
  }
  // The same, required (no default).
  ParamSpec requiredKey() && {
    default_value = nullptr;
    optional = false;
    return std::move(*this);
  }
  // The same, allowed to be absent, with no default.
  ParamSpec mayBeAbsent() && {
    default_value = nullptr;
    optional = true;
    return std::move(*this);
  }
  // The same, with another default.
  ParamSpec withDefault(Json value) && {
    default_value = std::move(value);
    optional = false;
    return std::move(*this);
  }
  // The same, with keywords added to its generated schema.
  ParamSpec alsoInSchema(Json keywords) && {
    schema = std::move(keywords);
    return std::move(*this);
  }
  // An Array with min..max items.
  ParamSpec sized(std::size_t lo, std::size_t hi = std::numeric_limits<std::size_t>::max()) && {
    min_items = lo;
    max_items = hi;
    return std::move(*this);
  }
  ParamSpec called(std::string noun) && {
    what = std::move(noun);
    return std::move(*this);
  }
};

// Helpers to declare parameters tersely. Containers and alternatives may be absent unless made
// requiredKey(); their defaults are those of what they hold.
namespace param {
ParamSpec number(std::string name, double def, double min, double max, std::string doc);
ParamSpec integer(std::string name, long long def, double min, double max, std::string doc);
ParamSpec boolean(std::string name, bool def, std::string doc);
ParamSpec string(std::string name, Json def, std::string doc);  // def null: required
ParamSpec choice(std::string name, std::string def, std::vector<std::string> choices,
                 std::string doc);
ParamSpec numbers(std::string name, Json def, double min, double max, std::string doc);
ParamSpec matrix(std::string name, std::size_t rows, double min, double max, std::string doc);
ParamSpec json(std::string name, Json def, Json schema, std::string doc);  // def null: required
// An object of fields, with a "doc" field added; what names it in messages ("a box").
ParamSpec object(std::string name, std::string what, std::vector<ParamSpec> fields,
                 std::string doc);
ParamSpec array(std::string name, ParamSpec item, std::string doc);
ParamSpec map(std::string name, ParamSpec value, std::string doc);
ParamSpec anyOf(std::string name, std::vector<ParamSpec> alternatives, std::string doc);
// objects: each an Object whose name is its tag value.
ParamSpec variant(std::string name, std::string tag, std::vector<ParamSpec> objects,
                  std::string doc);
// A document's "plugins": the plug-in libraries its types come from (document_plugins.h).
ParamSpec plugins();
}  // namespace param

// Checks value against spec (JSON type, range, choices, keys, required fields, items, nested
// specs), adding every mistake found to errors, each at its JSON pointer and without a file.
void checkValue(const ParamSpec& spec, const Json& value, const JsonPointer& where,
                ErrorList& errors);

// Checks an object's keys: each of fields (by its spec), the required ones present, no other
// key but also_allowed (unchecked); `what` names the object ("a box", "\"fear\"").
void checkFields(const std::vector<ParamSpec>& fields, const std::string& what, const Json& value,
                 const JsonPointer& where, ErrorList& errors,
                 const std::vector<std::string>& also_allowed = {});

// The value with the defaults of absent fields filled in, all the way down (for a value that
// passed checkValue).
Json withDefaults(const ParamSpec& spec, const Json& value);

// Checks a value (at where) against spec and returns it with its defaults; throws
// ConfigError::all of every mistake, without a file.
Json checked(const ParamSpec& spec, const Json& value, const JsonPointer& where);

// checked for a whole document, its mistakes in file.
Json readDocument(const ParamSpec& spec, const Json& document, const std::string& file);

// The JSON Schema of one value (with its doc and default), nested specs included.
Json paramSchema(const ParamSpec& spec);

// A value outside its typical range, said where it is written.
struct ConfigWarning {
  std::string file;
  std::string pointer;
  std::string message;
  // "file: at pointer: warning: message"
  std::string text() const;
};

// Warnings for the numbers of value (checked against spec) outside their typical ranges.
void typicalWarnings(const ParamSpec& spec, const Json& value, const JsonPointer& where,
                     const std::string& file, std::vector<ConfigWarning>& out);

// Throws ConfigError naming the first key of object (at where) not in allowed, with the closest
// allowed key suggested. `what` names the object for the message ("a state", "a transition").
void rejectUnknownKeys(const Json& object, const JsonPointer& where,
                       const std::vector<std::string>& allowed, const std::string& what);

// Checks that value is an object; ConfigError otherwise.
void requireObject(const Json& value, const JsonPointer& where, const std::string& what);

// Reads a finite number in [min, max]; ConfigError otherwise.
double readNumber(const Json& value, const JsonPointer& where, double min, double max);

// Reads an integer in [min, max] (max >= 0): an integer literal, or a number with no fractional
// part such as 3.0, as JSON Schema's "integer" allows; ConfigError otherwise.
long long readInteger(const Json& value, const JsonPointer& where, long long min, long long max);

// Reads a string; ConfigError otherwise.
std::string readString(const Json& value, const JsonPointer& where, const std::string& what);

}  // namespace vehicles
