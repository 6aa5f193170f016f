// What an experiment document may hold, declared once (core/params.h): experimentFromJson checks
// a document against it before reading, and experimentSchema generates the JSON Schema from it.
// A factor's levels, the metrics and the analyses are checked by their own readers (a level may
// be any value; a metric by its registry; an analysis by stats).
#include "analysis_spec.h"
#include "experiment_reading.h"
#include "vehicles/experiment/experiment.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::experiment::detail {

namespace {

ParamSpec names(std::string name, std::string doc) {
  return param::array(std::move(name), param::string("", nullptr, "").called("a name"),
                      std::move(doc));
}

ParamSpec levelSpec() {
  const Json text = {{"type", "string"}};
  return param::json("", nullptr,
                     {{"anyOf",
                       {{{"type", "object"},
                         {"required", {"label"}},
                         {"additionalProperties", false},
                         {"properties",
                          {{"label", text},
                           {"value", Json::object()},
                           {"set", {{"type", "object"}}},
                           {"doc", text}}},
                         {"oneOf", {{{"required", {"value"}}}, {{"required", {"set"}}}}}},
                        {{"not", {{"type", "object"}, {"required", {"label"}}}}}}}},
                     "a level: the value written at the factor's pointer, or {\"label\", "
                     "\"value\"} or {\"label\", \"set\": {pointer: value}}");
}

}  // namespace

ParamSpec experimentSpec(const MetricRegistry& metrics) {
  const RecordSpec record;
  return param::object(
      "", "an experiment",
      {param::string("$schema", nullptr, "the schema this file follows").mayBeAbsent(),
       param::plugins(),
       param::string("description", nullptr, "what the experiment is").mayBeAbsent(),
       param::string("scenario", nullptr, "the base scenario file, relative to this one"),
       param::number("duration_s", 0, 0, sim::kMaxDuration_s,
                     "each run's duration, s (default: the scenario's)")
           .mayBeAbsent(),
       param::object("worlds", "the worlds",
                     {param::integer("count", 1, 1, 1'000'000, "random worlds"),
                      param::integer("seed", 0, 0, static_cast<double>(sim::kMaxSeed),
                                     "the master seed the worlds' seeds are drawn from")},
                     "how many random worlds, from which seed"),
       param::integer("replicates", 1, 1, 1'000'000, "runs of each cell on each world"),
       param::array("factors",
                    param::object(
                        "", "a factor",
                        {param::string("name", nullptr, "its column in runs.csv"),
                         param::string("pointer", nullptr, "where in the scenario its levels write")
                             .mayBeAbsent()
                             .alsoInSchema({{"pattern", "^/"}}),
                         param::array("levels", levelSpec(), "its levels")
                             .sized(1)
                             .requiredKey()
                             .alsoInSchema({{"uniqueItems", true}})},
                        "a factor: a name and levels"),
                    "the factors; every combination of their levels is a cell"),
       param::array("metrics", param::json("", nullptr, metrics.schema(), "a metric"),
                    "the metrics measured on each run, e.g. [{\"type\": \"mobbing\"}]")
           .sized(1)
           .requiredKey(),
       param::object("summary", "a summary",
                     {names("categorical", "categorical measures tabulated by cell"),
                      names("numeric", "numeric measures tabulated by cell")},
                     "the measures the summary tables show (default: all)"),
       param::object("compare", "a comparison",
                     {param::string("factor", nullptr, "the compared factor"),
                      param::string("baseline", nullptr,
                                    "the level the others are compared "
                                    "with (default: the first)")
                          .mayBeAbsent(),
                      names("measures", "the numeric measures compared (default: all)")},
                     "paired comparisons of one factor's levels against a baseline"),
       analysesSpec("analysis"),
       param::object(
           "record", "the record entry",
           {param::choice("events", "all", {"all", "states", "none"},
                          "the events kept of each run"),
            param::boolean("details", record.details, "keep each run's per-robot details")},
           "what a sweep keeps of each run besides its measures")},
      "an experiment: a base scenario, factors, worlds, metrics");
}

}  // namespace vehicles::experiment::detail
