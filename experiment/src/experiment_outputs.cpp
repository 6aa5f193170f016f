// The outputs an experiment document declares: the summary's measures, the comparison of a
// factor's levels and the analyses, each checked against the metrics and factors.
#include <algorithm>

#include "analysis_spec.h"
#include "experiment_reading.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/stats.h"

namespace vehicles::experiment::detail {

namespace {

std::vector<std::string> stringList(const Json& object, const JsonPointer& at, const char* key) {
  std::vector<std::string> out;
  auto it = object.find(key);
  if (it == object.end()) return out;
  if (!it->is_array())
    throw ConfigError("", (at / key).to_string(), "an array of names", vehicles::describe(*it));
  for (std::size_t i = 0; i < it->size(); ++i) {
    out.push_back(readString((*it)[i], at / key / i, "a measure name"));
  }
  return out;
}

}  // namespace

void readOutputs(Experiment& e, const Json& document, const std::string& file) {
  // Summary (default: every categorical measure, and every other measure as numeric).
  if (document.contains("summary")) {
    const Json& s = document["summary"];
    const JsonPointer at("/summary");
    e.summary.categorical = stringList(s, at, "categorical");
    e.summary.numeric = stringList(s, at, "numeric");
    auto check = [&](const std::vector<std::string>& names, const char* key, bool categorical) {
      const std::vector<std::string> known = e.measureNames(categorical);
      for (std::size_t i = 0; i < names.size(); ++i) {
        const MeasureSpec* spec = e.measure(names[i]);
        if (!spec || categorical == spec->categories.empty()) {
          throw ConfigError("", (at / key / i).to_string(),
                            std::string(categorical ? "a categorical" : "a numeric") +
                                " measure of the metrics: " + joinNames(known),
                            "\"" + names[i] + "\"" + didYouMean(names[i], known));
        }
      }
    };
    check(e.summary.categorical, "categorical", true);
    check(e.summary.numeric, "numeric", false);
  } else {
    e.summary.categorical = e.measureNames(true);
    e.summary.numeric = e.measureNames(false);
  }
  if (document.contains("compare")) {
    const Json& c = document["compare"];
    const JsonPointer at("/compare");
    CompareSpec spec;
    std::vector<std::string> names;
    for (const Factor& f : e.factors) names.push_back(f.name);
    if (!c.contains("factor")) {
      throw ConfigError("", (at / "factor").to_string(),
                        "the compared factor, one of: " + joinNames(names), "no such key");
    }
    spec.factor = readString(c["factor"], at / "factor", "a factor name");
    const Factor* factor = nullptr;
    for (const Factor& f : e.factors) {
      if (f.name == spec.factor) factor = &f;
    }
    if (!factor) {
      throw ConfigError("", (at / "factor").to_string(), "one of the factors: " + joinNames(names),
                        "\"" + spec.factor + "\"" + didYouMean(spec.factor, names));
    }
    std::vector<std::string> labels;
    for (const Level& l : factor->levels) labels.push_back(l.label);
    spec.baseline = c.contains("baseline")
                        ? readString(c["baseline"], at / "baseline", "a level label")
                        : labels.front();
    if (std::find(labels.begin(), labels.end(), spec.baseline) == labels.end()) {
      throw ConfigError("", (at / "baseline").to_string(),
                        "one of the levels of " + spec.factor + ": " + joinNames(labels),
                        "\"" + spec.baseline + "\"" + didYouMean(spec.baseline, labels));
    }
    spec.measures = c.contains("measures") ? stringList(c, at, "measures") : e.measureNames(false);
    for (std::size_t i = 0; i < spec.measures.size(); ++i) {
      const MeasureSpec* m = e.measure(spec.measures[i]);
      if (!m || !m->categories.empty()) {
        const std::vector<std::string> known = e.measureNames(false);
        throw ConfigError("", (at / "measures" / i).to_string(),
                          "a numeric measure of the metrics: " + joinNames(known),
                          "\"" + spec.measures[i] + "\"" + didYouMean(spec.measures[i], known));
      }
    }
    e.compare = spec;
  }
  if (document.contains("analysis")) {
    e.analyses = anovaSpecsFromJson(document["analysis"], file, "/analysis");
    ErrorList errors;
    for (const AnovaSpec& a : e.analyses) checkAnalysisAgainst(a, e, errors);
    errors.throwIfAny();
  }
}

}  // namespace vehicles::experiment::detail
