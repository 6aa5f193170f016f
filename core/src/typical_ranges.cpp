// Warnings for allowed but unusual parameter values: a number outside its parameter's typical
// range (ParamSpec::typically), e.g. a period written in milliseconds where seconds are meant.
#include <fmt/format.h>

#include "vehicles/core/registry.h"

namespace vehicles {

std::string ConfigWarning::text() const {
  return (file.empty() ? std::string("<inline>") : file) + ": at " +
         (pointer.empty() ? std::string("the document root") : pointer) + ": warning: " + message;
}

namespace {

void walk(const Json& value, const JsonPointer& at, const Registry& registry,
          const std::string& file, std::vector<ConfigWarning>& out) {
  if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) walk(value[i], at / i, registry, file, out);
    return;
  }
  if (!value.is_object()) return;
  const auto type = value.find("type");
  const TypeInfo* info = type != value.end() && type->is_string()
                             ? registry.find(type->get_ref<const std::string&>())
                             : nullptr;
  for (const auto& [key, child] : value.items()) {
    // (a node's own numbers; nested nodes are walked in turn)
    const ParamSpec* spec = info ? info->param(key) : nullptr;
    if (spec && spec->type == ParamType::Number) typicalWarnings(*spec, child, at / key, file, out);
    walk(child, at / key, registry, file, out);
  }
}

}  // namespace

void typicalWarnings(const ParamSpec& spec, const Json& value, const JsonPointer& where,
                     const std::string& file, std::vector<ConfigWarning>& out) {
  switch (spec.type) {
    case ParamType::Number:
      if (value.is_number()) {
        const double v = value.get<double>();
        if (v < spec.typical_min || v > spec.typical_max) {
          out.push_back(
              {file, where.to_string(),
               fmt::format("\"{}\" is {}, outside its typical range {} to {} ({}){}", spec.name,
                           value.dump(), spec.typical_min, spec.typical_max, spec.doc,
                           spec.typical_hint.empty() ? "" : "; " + spec.typical_hint)});
        }
      }
      break;
    case ParamType::Object:
      for (const ParamSpec& f : spec.fields) {
        if (value.is_object() && value.contains(f.name)) {
          typicalWarnings(f, value[f.name], where / f.name, file, out);
        }
      }
      break;
    case ParamType::Array:
      for (std::size_t i = 0; value.is_array() && i < value.size(); ++i) {
        typicalWarnings(spec.items.at(0), value[i], where / i, file, out);
      }
      break;
    case ParamType::Map:
      for (const auto& item : value.items()) {
        typicalWarnings(spec.items.at(0), item.value(), where / item.key(), file, out);
      }
      break;
    default:
      break;  // (alternatives and variants hold no typical ranges yet)
  }
}

std::vector<ConfigWarning> typicalRangeWarnings(const Json& document, const Registry& registry,
                                                const std::string& file) {
  std::vector<ConfigWarning> out;
  walk(document, JsonPointer(), registry, file, out);
  return out;
}

}  // namespace vehicles
