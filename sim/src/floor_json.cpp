#include "floor_json.h"

#include <numbers>

#include "json_read.h"
#include "numbers.h"

namespace vehicles::sim::detail {

namespace {

FloorPatch readPatch(const Json& v, const JsonPointer& at, const WorldDef& world) {
  requireObject(v, at,
                "a floor patch {x_m, y_m, size_x_m, size_y_m, yaw_rad, grey} or {x_m, y_m, "
                "radius_m, grey}");
  rejectUnknownKeys(v, at,
                    {"x_m", "y_m", "yaw_rad", "size_x_m", "size_y_m", "radius_m", "grey", "doc"},
                    "a floor patch");
  FloorPatch p;
  p.x_m = requiredNumber(v, at, "x_m", -world.width_m, 2 * world.width_m);
  p.y_m = requiredNumber(v, at, "y_m", -world.height_m, 2 * world.height_m);
  p.grey = requiredNumber(v, at, "grey", 0.0, 1.0);
  const bool disc = v.contains("radius_m");
  if (disc) {
    for (const char* key : {"size_x_m", "size_y_m", "yaw_rad"}) {
      if (v.contains(key)) {
        throw ConfigError("", (at / key).to_string(),
                          "either radius_m (a disc) or size_x_m and size_y_m (a rectangle)",
                          "both radius_m and " + std::string(key));
      }
    }
    p.radius_m = requiredNumber(v, at, "radius_m", 1e-6, kInf);
  } else {
    if (!v.contains("size_x_m") && !v.contains("size_y_m")) {
      throw ConfigError("", at.to_string(),
                        "a patch's shape: radius_m (a disc) or size_x_m and size_y_m (a rectangle)",
                        "neither");
    }
    p.size_x_m = requiredNumber(v, at, "size_x_m", 1e-6, kInf);
    p.size_y_m = requiredNumber(v, at, "size_y_m", 1e-6, kInf);
    p.yaw_rad = number(v, at, "yaw_rad", 0.0, -4 * std::numbers::pi, 4 * std::numbers::pi);
  }
  if (v.contains("doc")) readString(v["doc"], at / "doc", "a string");
  return p;
}

}  // namespace

Floor readFloor(const Json& v, const JsonPointer& at, const WorldDef& world) {
  requireObject(v, at, "a floor object {grey, patches}");
  rejectUnknownKeys(v, at, {"grey", "patches", "doc"}, "a floor");
  Floor f;
  f.grey = number(v, at, "grey", 1.0, 0.0, 1.0);
  if (v.contains("patches")) {
    const Json& patches = v["patches"];
    if (!patches.is_array()) {
      throw ConfigError("", (at / "patches").to_string(), "an array of floor patches",
                        describe(patches));
    }
    for (std::size_t i = 0; i < patches.size(); ++i) {
      f.patches.push_back(readPatch(patches[i], at / "patches" / i, world));
    }
  }
  if (v.contains("doc")) readString(v["doc"], at / "doc", "a string");
  return f;
}

Json floorToJson(const Floor& floor) {
  Json patches = Json::array();
  for (const FloorPatch& p : floor.patches) {
    Json j = {{"x_m", p.x_m}, {"y_m", p.y_m}, {"grey", p.grey}};
    if (p.radius_m > 0) {
      j["radius_m"] = p.radius_m;
    } else {
      j["size_x_m"] = p.size_x_m;
      j["size_y_m"] = p.size_y_m;
      j["yaw_rad"] = p.yaw_rad;
    }
    patches.push_back(j);
  }
  return {{"grey", floor.grey}, {"patches", patches}};
}

Json floorSchema() {
  const Json number = {{"type", "number"}};
  const Json positive = {{"type", "number"}, {"exclusiveMinimum", 0}};
  const Json grey = {{"type", "number"}, {"minimum", 0}, {"maximum", 1}};
  const Json doc = {{"type", "string"}};
  const Json rectangle = {{"type", "object"},
                          {"additionalProperties", false},
                          {"required", {"x_m", "y_m", "size_x_m", "size_y_m", "grey"}},
                          {"properties",
                           {{"x_m", number},
                            {"y_m", number},
                            {"size_x_m", positive},
                            {"size_y_m", positive},
                            {"yaw_rad", number},
                            {"grey", grey},
                            {"doc", doc}}}};
  const Json disc = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"x_m", "y_m", "radius_m", "grey"}},
      {"properties",
       {{"x_m", number}, {"y_m", number}, {"radius_m", positive}, {"grey", grey}, {"doc", doc}}}};
  return {
      {"type", "object"},
      {"description", "the floor's grey level and patches of others, which ground sensors read"},
      {"additionalProperties", false},
      {"properties",
       {{"grey", grey},
        {"patches", {{"type", "array"}, {"items", {{"oneOf", {rectangle, disc}}}}}},
        {"doc", doc}}}};
}

}  // namespace vehicles::sim::detail
