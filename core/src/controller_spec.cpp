// What a vehicle and a controller document may hold at their top level, declared once
// (core/params.h): Controller::fromJson and controllerFromDocument check a document against
// them, and Registry::schema generates the "vehicle" and "controller" definitions from them.
// Each node is checked by its type's parameters (Registry::validate); an arbiter's inputs by the
// controller's builder.
#include "controller_spec.h"

#include <limits>

namespace vehicles::detail {

const ParamSpec& controllerSpec() {
  static const ParamSpec spec = param::object(
      "", "a controller",
      {param::string("$schema", nullptr, "the schema this file follows").mayBeAbsent(),
       param::plugins(),
       param::map(
           "behaviors",
           param::json("", nullptr, {{"$ref", "#/definitions/node"}}, "a behaviour or arbiter")
               .called("a behaviour or arbiter object with a \"type\""),
           "the named behaviours (and named arbiters), which inputs refer to by name"),
       param::json("arbiter", nullptr, {{"$ref", "#/definitions/entry"}},
                   "the root arbiter: an arbiter object, or a behaviour name")},
      "named behaviours (and named arbiters) and the root arbiter");
  return spec;
}

const ParamSpec& useEntrySpec() {
  static const ParamSpec spec = param::object(
      "", "an input",
      {param::anyOf("use",
                    {param::string("", nullptr, "").called("a behaviour name"),
                     param::json("", nullptr, {{"$ref", "#/definitions/node"}}, "")
                         .called("an inline behaviour or arbiter object")},
                    "the node used")
           .requiredKey(),
       param::number("weight", 1, 0, std::numeric_limits<double>::max(),
                     "its weight (weighted, winner_take_all, voting)"),
       param::number("threshold", 0, 0, 1, "active when its activation exceeds this, in [0, 1)")
           .alsoInSchema({{"exclusiveMaximum", 1}})},
      "{\"use\": name or node, \"weight\": w, \"threshold\": t}");
  return spec;
}

const ParamSpec& entrySpec() {
  static const ParamSpec spec = param::anyOf(
      "",
      {param::string("", nullptr, "a behaviour defined under \"behaviors\"")
           .called("a behaviour name"),
       useEntrySpec(),
       param::json("", nullptr, {{"$ref", "#/definitions/node"}}, "an inline node")
           .called("an inline behaviour or arbiter object")},
      "an input of an arbiter: a node name, an inline node, or {\"use\": ..., \"weight\": w, "
      "\"threshold\": t}");
  return spec;
}

const ParamSpec& vehicleSpec() {
  static const ParamSpec spec = param::object(
      "", "a vehicle",
      {param::string("$schema", nullptr, "the schema this file follows").mayBeAbsent(),
       param::plugins(), param::string("name", nullptr, "the vehicle's name").mayBeAbsent(),
       param::string("description", nullptr, "what the vehicle does").mayBeAbsent(),
       param::string("robot", nullptr, "robot model file, relative to this one").mayBeAbsent(),
       param::json("controller", nullptr, {{"$ref", "#/definitions/controller"}},
                   "the vehicle's controller")},
      "a vehicle: a controller, optionally with its robot model");
  return spec;
}

}  // namespace vehicles::detail
