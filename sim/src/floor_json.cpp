#include "floor_json.h"

#include <numbers>

#include "numbers.h"

namespace vehicles::sim::detail {

namespace {

FloorPatch readPatch(const Json& v, const JsonPointer& at, const WorldDef& world) {
  // (keys, types and ranges are checked against floorSpec; what is left is the shape)
  FloorPatch p;
  p.x_m = v["x_m"].get<double>();
  p.y_m = v["y_m"].get<double>();
  p.grey = v["grey"].get<double>();
  if (!(p.x_m >= -world.width_m && p.x_m <= 2 * world.width_m)) {
    throw ConfigError("", (at / "x_m").to_string(), "a centre x in [-width, 2 width] of the arena",
                      describe(v["x_m"]));
  }
  if (!(p.y_m >= -world.height_m && p.y_m <= 2 * world.height_m)) {
    throw ConfigError("", (at / "y_m").to_string(),
                      "a centre y in [-height, 2 height] of the arena", describe(v["y_m"]));
  }
  if (v.contains("radius_m")) {
    for (const char* key : {"size_x_m", "size_y_m", "yaw_rad"}) {
      if (v.contains(key)) {
        throw ConfigError("", (at / key).to_string(),
                          "either radius_m (a disc) or size_x_m and size_y_m (a rectangle)",
                          "both radius_m and " + std::string(key));
      }
    }
    p.radius_m = v["radius_m"].get<double>();
  } else {
    if (!v.contains("size_x_m") || !v.contains("size_y_m")) {
      throw ConfigError(
          "", at.to_string(),
          "a patch's shape: radius_m (a disc) or size_x_m and size_y_m (a rectangle)",
          v.contains("size_x_m") || v.contains("size_y_m") ? "only one side" : "neither");
    }
    p.size_x_m = v["size_x_m"].get<double>();
    p.size_y_m = v["size_y_m"].get<double>();
    p.yaw_rad = v.value("yaw_rad", 0.0);
  }
  return p;
}

}  // namespace

ParamSpec floorSpec() {
  ParamSpec patch =
      param::object(
          "", "a floor patch",
          {param::number("x_m", 0, -kInf, kInf, "centre x, m").requiredKey(),
           param::number("y_m", 0, -kInf, kInf, "centre y, m").requiredKey(),
           param::number("size_x_m", 0, 1e-6, kInf, "a rectangle's length along its x, m")
               .mayBeAbsent(),
           param::number("size_y_m", 0, 1e-6, kInf, "a rectangle's length along its y, m")
               .mayBeAbsent(),
           param::number("yaw_rad", 0, -4 * std::numbers::pi, 4 * std::numbers::pi,
                         "a rectangle's heading, rad")
               .mayBeAbsent(),
           param::number("radius_m", 0, 1e-6, kInf, "a disc's radius, m").mayBeAbsent(),
           param::number("grey", 0, 0, 1, "its grey level (0 black to 1 white)").requiredKey()},
          "a patch of another grey: a disc (radius_m) or a rectangle (size_x_m, size_y_m)")
          .alsoInSchema({{"oneOf",
                          {{{"required", {"radius_m"}},
                            {"not",
                             {{"anyOf",
                               {{{"required", {"size_x_m"}}},
                                {{"required", {"size_y_m"}}},
                                {{"required", {"yaw_rad"}}}}}}}},
                           {{"required", {"size_x_m", "size_y_m"}},
                            {"not", {{"required", {"radius_m"}}}}}}}});
  return param::object("floor", "a floor",
                       {param::number("grey", 1.0, 0, 1, "the floor's grey level"),
                        param::array("patches", patch, "patches of other greys")
                            .called("an array of floor patches")},
                       "the floor's grey level and patches of others, which ground sensors read");
}

Floor readFloor(const Json& v, const JsonPointer& at, const WorldDef& world) {
  Floor f;
  f.grey = v["grey"].get<double>();
  if (v.contains("patches")) {
    for (std::size_t i = 0; i < v["patches"].size(); ++i) {
      f.patches.push_back(readPatch(v["patches"][i], at / "patches" / i, world));
    }
  }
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

}  // namespace vehicles::sim::detail
