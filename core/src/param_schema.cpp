// The JSON Schema (draft-07) of a ParamSpec, nested specs included: what `vehicles schema`
// prints, generated from the specs the readers check documents against.
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "vehicles/core/params.h"

namespace vehicles {

namespace {

Json objectSchema(const std::vector<ParamSpec>& fields) {
  Json properties = Json::object();
  Json required = Json::array();
  for (const ParamSpec& f : fields) {
    properties[f.name] = paramSchema(f);
    if (f.required()) required.push_back(f.name);
  }
  return {{"type", "object"},
          {"additionalProperties", false},
          {"properties", std::move(properties)},
          {"required", std::move(required)}};
}

}  // namespace

Json paramSchema(const ParamSpec& spec) {
  Json s;
  auto bounds = [&](Json& target) {
    if (std::isfinite(spec.min)) target["minimum"] = spec.min;
    if (std::isfinite(spec.max)) target["maximum"] = spec.max;
  };
  switch (spec.type) {
    case ParamType::Number:
      s["type"] = "number";
      bounds(s);
      break;
    case ParamType::Integer:
      s["type"] = "integer";
      bounds(s);
      break;
    case ParamType::Boolean:
      s["type"] = "boolean";
      break;
    case ParamType::String:
      s["type"] = "string";
      break;
    case ParamType::Enum:
      s["enum"] = spec.choices;
      break;
    case ParamType::NumberList: {
      Json item = {{"type", "number"}};
      bounds(item);
      s = {{"type", "array"}, {"items", item}};
      break;
    }
    case ParamType::Matrix: {
      Json item = {{"type", "number"}};
      bounds(item);
      s = {{"type", "array"}, {"items", {{"type", "array"}, {"minItems", 1}, {"items", item}}}};
      if (spec.rows) s["minItems"] = s["maxItems"] = spec.rows;
      break;
    }
    case ParamType::Json:
      s = spec.schema;
      break;
    case ParamType::Object:
      s = objectSchema(spec.fields);
      break;
    case ParamType::Array:
      s = {{"type", "array"}, {"items", paramSchema(spec.items.at(0))}};
      if (spec.min_items > 0) s["minItems"] = spec.min_items;
      if (spec.max_items != std::numeric_limits<std::size_t>::max()) s["maxItems"] = spec.max_items;
      break;
    case ParamType::Map:
      s = {{"type", "object"}, {"additionalProperties", paramSchema(spec.items.at(0))}};
      break;
    case ParamType::AnyOf:
      s["anyOf"] = Json::array();
      for (const ParamSpec& a : spec.items) s["anyOf"].push_back(paramSchema(a));
      break;
    case ParamType::Variant: {
      Json tags = Json::array();
      s["oneOf"] = Json::array();
      for (const ParamSpec& v : spec.items) {
        tags.push_back(v.name);
        Json one = objectSchema(v.fields);
        one["properties"][spec.tag] = {{"const", v.name}, {"description", v.doc}};
        one["required"].push_back(spec.tag);
        s["oneOf"].push_back(std::move(one));
      }
      s["type"] = "object";
      s["required"] = {spec.tag};
      s["properties"] = {{spec.tag, {{"enum", tags}}}};
      break;
    }
  }
  // What ties the values together, for the schema (the reader checks it itself).
  if (spec.type != ParamType::Json && spec.schema.is_object()) s.update(spec.schema);
  if (!spec.doc.empty()) s["description"] = spec.doc;
  if (!spec.default_value.is_null()) s["default"] = spec.default_value;
  return s;
}

}  // namespace vehicles
