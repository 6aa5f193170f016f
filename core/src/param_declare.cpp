// Declaring values tersely (param::): the constructors of ParamSpec for each type.
#include <algorithm>

#include "vehicles/core/params.h"

namespace vehicles {

namespace param {
ParamSpec number(std::string name, double def, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Number,
          .default_value = def,
          .min = min,
          .max = max,
          .doc = std::move(doc)};
}
ParamSpec integer(std::string name, long long def, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Integer,
          .default_value = def,
          .min = min,
          .max = max,
          .doc = std::move(doc)};
}
ParamSpec boolean(std::string name, bool def, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Boolean,
          .default_value = def,
          .doc = std::move(doc)};
}
ParamSpec string(std::string name, Json def, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::String,
          .default_value = std::move(def),
          .doc = std::move(doc)};
}
ParamSpec choice(std::string name, std::string def, std::vector<std::string> choices,
                 std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Enum,
          .default_value = std::move(def),
          .choices = std::move(choices),
          .doc = std::move(doc)};
}
ParamSpec numbers(std::string name, Json def, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::NumberList,
          .default_value = std::move(def),
          .min = min,
          .max = max,
          .doc = std::move(doc)};
}
ParamSpec matrix(std::string name, std::size_t rows, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Matrix,
          .optional = true,
          .min = min,
          .max = max,
          .rows = rows,
          .doc = std::move(doc)};
}
ParamSpec json(std::string name, Json def, Json schema, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Json,
          .default_value = std::move(def),
          .doc = std::move(doc),
          .schema = std::move(schema)};
}
ParamSpec object(std::string name, std::string what, std::vector<ParamSpec> fields,
                 std::string doc) {
  const bool has_doc =
      std::any_of(fields.begin(), fields.end(), [](const ParamSpec& f) { return f.name == "doc"; });
  if (!has_doc) fields.push_back(string("doc", nullptr, "free-text note").mayBeAbsent());
  return {.name = std::move(name),
          .type = ParamType::Object,
          .optional = true,
          .doc = std::move(doc),
          .what = std::move(what),
          .fields = std::move(fields)};
}
ParamSpec array(std::string name, ParamSpec item, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Array,
          .optional = true,
          .doc = std::move(doc),
          .items = {std::move(item)}};
}
ParamSpec map(std::string name, ParamSpec value, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Map,
          .optional = true,
          .doc = std::move(doc),
          .items = {std::move(value)}};
}
ParamSpec plugins() {
  return array("plugins",
               string("", nullptr, "")
                   .called("a plug-in library path")
                   .alsoInSchema({{"minLength", 1}}),
               "plug-in libraries (.so) this document's types come from, relative to its folder; "
               "loaded before it is read (docs/extending.md)")
      .mayBeAbsent();
}
ParamSpec anyOf(std::string name, std::vector<ParamSpec> alternatives, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::AnyOf,
          .optional = true,
          .doc = std::move(doc),
          .items = std::move(alternatives)};
}
ParamSpec variant(std::string name, std::string tag, std::vector<ParamSpec> objects,
                  std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Variant,
          .optional = true,
          .doc = std::move(doc),
          .items = std::move(objects),
          .tag = std::move(tag)};
}
}  // namespace param

const ParamSpec* ParamSpec::field(const std::string& key) const {
  for (const ParamSpec& f : fields) {
    if (f.name == key) return &f;
  }
  return nullptr;
}

}  // namespace vehicles
