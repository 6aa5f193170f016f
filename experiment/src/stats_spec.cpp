// Reading an analysis (an experiment's "analysis" entries, `vehicles analyze --spec`): checked
// against its spec (analysis_spec.cpp), every mistake at once, then the values; and the spec
// written back as JSON, or read from the command line's contrasts.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis_spec.h"
#include "stats_detail.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/stats.h"

namespace vehicles::experiment {

namespace {

using Json = nlohmann::json;

// Contrast weights must sum to 0 within this fraction of their absolute sum (as rmAnova asks).
constexpr double kWeightSumTolerance = 1e-9;

std::vector<std::string> strings(const Json& value) {
  return value.get<std::vector<std::string>>();
}

// What the spec cannot say of a string: that it is not empty.
void nonEmpty(const Json& object, const char* key, const JsonPointer& at, ErrorList& errors) {
  const auto it = object.find(key);
  if (it != object.end() && it->get_ref<const std::string&>().empty()) {
    errors.add(ConfigError("", (at / key).to_string(), "a non-empty string", "an empty string"));
  }
}

void nonEmptyItems(const Json& array, const JsonPointer& at, ErrorList& errors) {
  for (std::size_t i = 0; i < array.size(); ++i) {
    if (array[i].get_ref<const std::string&>().empty()) {
      errors.add(ConfigError("", (at / i).to_string(), "a non-empty string", "an empty string"));
    }
  }
}

// One term of a contrast (checked against its spec), and what ties its keys together.
ContrastTerm readTerm(const Json& t, const JsonPointer& at, const std::vector<std::string>& within,
                      ErrorList& errors) {
  ContrastTerm term;
  term.pointer = at.to_string();
  term.factor = t["factor"].get<std::string>();
  if (!std::count(within.begin(), within.end(), term.factor)) {
    errors.add(ConfigError("", (at / "factor").to_string(),
                           "one of the within factors: " + joinNames(within),
                           "\"" + term.factor + "\"" + didYouMean(term.factor, within)));
  }
  const std::string type =
      t.value("type", t.contains("weights") ? std::string("weights") : std::string("helmert"));
  term.kind = type == "weights"      ? ContrastKind::Weights
              : type == "vs_control" ? ContrastKind::VsControl
              : type == "adjacent"   ? ContrastKind::Adjacent
                                     : ContrastKind::Helmert;
  if (t.contains("weights") != (term.kind == ContrastKind::Weights)) {
    errors.add(ConfigError("", (at / "weights").to_string(),
                           "\"weights\" exactly when the type is weights",
                           t.contains("weights") ? "weights with type " + type : "no weights"));
  }
  if (t.contains("weights")) {
    term.weights = t["weights"].get<std::vector<double>>();
    double sum = 0, size = 0;
    for (double w : term.weights) {
      sum += w;
      size += std::abs(w);
    }
    if (size == 0 || std::abs(sum) > kWeightSumTolerance * size) {
      errors.add(ConfigError("", (at / "weights").to_string(),
                             "weights that sum to 0 and are not all 0",
                             fmt::format("weights that sum to {:g}", sum)));
    }
  }
  if (t.contains("control")) {
    if (term.kind != ContrastKind::VsControl) {
      errors.add(ConfigError("", (at / "control").to_string(), "a control only with vs_control",
                             "a control with type " + type));
    }
    term.control = t["control"].get<std::string>();
    nonEmpty(t, "control", at, errors);
  }
  return term;
}

// One analysis, checked against analysisSpec, with what ties its values together.
AnovaSpec readAnalysis(const Json& value, const std::string& file, const JsonPointer& at,
                       ErrorList& errors) {
  AnovaSpec spec;
  spec.file = file;
  spec.pointer = at.to_string();
  spec.dv = value["dv"].get<std::string>();
  spec.subject = value["subject"].get<std::string>();
  spec.within = strings(value["within"]);
  nonEmpty(value, "dv", at, errors);
  nonEmpty(value, "subject", at, errors);
  nonEmptyItems(value["within"], at / "within", errors);
  for (std::size_t k = 0; k < spec.within.size(); ++k) {
    const std::string& name = spec.within[k];
    if (std::find(spec.within.begin(), spec.within.begin() + static_cast<std::ptrdiff_t>(k),
                  name) != spec.within.begin() + static_cast<std::ptrdiff_t>(k)) {
      errors.add(ConfigError("", (at / "within" / k).to_string(), "a factor not listed before",
                             "\"" + name + "\" a second time"));
    } else if (name == spec.subject || name == spec.dv) {
      errors.add(ConfigError("", (at / "within" / k).to_string(),
                             "a factor other than the subject and the dv", "\"" + name + "\""));
    }
  }
  if (!spec.subject.empty() && spec.subject == spec.dv) {
    errors.add(ConfigError("", (at / "subject").to_string(), "a subject column other than the dv",
                           "\"" + spec.subject + "\""));
  }
  if (value.contains("levels")) {
    for (const auto& item : value["levels"].items()) {
      const JsonPointer where = at / "levels" / item.key();
      if (!std::count(spec.within.begin(), spec.within.end(), item.key())) {
        errors.add(ConfigError("", where.to_string(),
                               "a within factor (" + joinNames(spec.within) + ")",
                               "\"" + item.key() + "\"" + didYouMean(item.key(), spec.within)));
      }
      spec.levels[item.key()] = strings(item.value());
      nonEmptyItems(item.value(), where, errors);
      const auto& levels = spec.levels[item.key()];
      for (std::size_t i = 0; i < levels.size(); ++i) {
        if (std::count(levels.begin(), levels.begin() + static_cast<std::ptrdiff_t>(i),
                       levels[i])) {
          errors.add(ConfigError("", (where / i).to_string(), "a level not listed before",
                                 "\"" + levels[i] + "\" a second time"));
        }
      }
    }
  }
  if (value.contains("contrasts")) {
    const Json& contrasts = value["contrasts"];
    for (std::size_t i = 0; i < contrasts.size(); ++i) {
      const Json& c = contrasts[i];
      const JsonPointer where = at / "contrasts" / i;
      ContrastSpec contrast;
      if (c.contains("interaction") == c.contains("factor")) {
        errors.add(ConfigError("", where.to_string(),
                               "a contrast with \"factor\" or with \"interaction\" (not both)",
                               c.contains("factor") ? "both" : "neither"));
      } else if (c.contains("factor")) {
        contrast.terms.push_back(readTerm(c, where, spec.within, errors));
      } else {
        for (const char* key : {"type", "weights", "control"}) {
          if (c.contains(key)) {
            errors.add(ConfigError(
                "", (where / key).to_string(),
                "no \"" + std::string(key) + "\" beside \"interaction\" (each term has its own)",
                vehicles::describe(c[key])));
          }
        }
        const Json& terms = c["interaction"];
        for (std::size_t t = 0; t < terms.size(); ++t) {
          const JsonPointer term_at = where / "interaction" / t;
          for (const ContrastTerm& before : contrast.terms) {
            if (before.factor == terms[t]["factor"]) {
              errors.add(ConfigError("", (term_at / "factor").to_string(),
                                     "a factor no other term of the contrast names",
                                     "\"" + before.factor + "\" a second time"));
            }
          }
          contrast.terms.push_back(readTerm(terms[t], term_at, spec.within, errors));
        }
      }
      contrast.name = c.value("name", std::string());
      contrast.family = c.value("family", std::string());
      nonEmpty(c, "name", where, errors);
      nonEmpty(c, "family", where, errors);
      spec.contrasts.push_back(std::move(contrast));
    }
  }
  return spec;
}

void throwInFile(const ErrorList& errors, const std::string& file) {
  try {
    errors.throwIfAny();
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
}

Json termToJson(const ContrastTerm& term) {
  Json out = {{"factor", term.factor}};
  switch (term.kind) {
    case ContrastKind::Weights:
      out["weights"] = term.weights;
      break;
    case ContrastKind::VsControl:
      out["type"] = "vs_control";
      if (!term.control.empty()) out["control"] = term.control;
      break;
    case ContrastKind::Adjacent:
      out["type"] = "adjacent";
      break;
    case ContrastKind::Helmert:
      out["type"] = "helmert";
      break;
  }
  return out;
}

}  // namespace

AnovaSpec anovaSpecFromJson(const nlohmann::json& value, const std::string& file,
                            const std::string& pointer) {
  const JsonPointer at(pointer);
  ErrorList errors;
  checkValue(detail::analysisSpec(), value, at, errors);
  throwInFile(errors, file);
  AnovaSpec spec = readAnalysis(withDefaults(detail::analysisSpec(), value), file, at, errors);
  throwInFile(errors, file);
  return spec;
}

std::vector<AnovaSpec> anovaSpecsFromJson(const nlohmann::json& value, const std::string& file,
                                          const std::string& pointer) {
  const JsonPointer at(pointer);
  const ParamSpec spec = detail::analysesSpec("");
  ErrorList errors;
  checkValue(spec, value, at, errors);
  throwInFile(errors, file);
  const Json d = withDefaults(spec, value);
  std::vector<AnovaSpec> out;
  if (d.is_object()) {
    out.push_back(readAnalysis(d, file, at, errors));
  } else {
    for (std::size_t i = 0; i < d.size(); ++i) {
      out.push_back(readAnalysis(d[i], file, at / i, errors));
    }
  }
  throwInFile(errors, file);
  return out;
}

nlohmann::json anovaSpecToJson(const AnovaSpec& spec) {
  Json out = {{"dv", spec.dv}, {"within", spec.within}, {"subject", spec.subject}};
  if (!spec.levels.empty()) out["levels"] = spec.levels;
  if (!spec.contrasts.empty()) {
    Json contrasts = Json::array();
    for (const auto& c : spec.contrasts) {
      Json item;
      if (c.terms.size() == 1) {
        item = termToJson(c.terms[0]);
      } else {
        item["interaction"] = Json::array();
        for (const auto& t : c.terms) item["interaction"].push_back(termToJson(t));
      }
      if (!c.name.empty()) item["name"] = c.name;
      if (!c.family.empty()) item["family"] = c.family;
      contrasts.push_back(item);
    }
    out["contrasts"] = contrasts;
  }
  return out;
}

ContrastSpec parseContrast(const std::string& text) {
  using detail::parseDouble;
  const std::string usage =
      " (expected [NAME=]FACTOR:KIND[*FACTOR:KIND...][@FAMILY], KIND helmert, adjacent, "
      "vs_control, vs_control(LEVEL) or comma-separated weights)";
  ContrastSpec spec;
  std::string rest = text;
  const std::size_t at = rest.rfind('@');
  if (at != std::string::npos) {
    spec.family = rest.substr(at + 1);
    rest = rest.substr(0, at);
    if (spec.family.empty())
      throw std::runtime_error("contrast \"" + text + "\": empty family" + usage);
  }
  const std::size_t equals = rest.find('=');
  if (equals != std::string::npos && equals < rest.find(':')) {
    spec.name = rest.substr(0, equals);
    rest = rest.substr(equals + 1);
  }
  std::size_t start = 0;
  while (start <= rest.size()) {
    const std::size_t star = std::min(rest.find('*', start), rest.size());
    const std::string part = rest.substr(start, star - start);
    const std::size_t colon = part.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == part.size()) {
      throw std::runtime_error("contrast \"" + text + "\": cannot read \"" + part + "\"" + usage);
    }
    ContrastTerm term;
    term.factor = part.substr(0, colon);
    const std::string kind = part.substr(colon + 1);
    if (kind == "helmert") {
      term.kind = ContrastKind::Helmert;
    } else if (kind == "adjacent") {
      term.kind = ContrastKind::Adjacent;
    } else if (kind == "vs_control") {
      term.kind = ContrastKind::VsControl;
    } else if (kind.rfind("vs_control(", 0) == 0 && kind.back() == ')' &&
               kind.size() > std::string("vs_control()").size()) {
      term.kind = ContrastKind::VsControl;
      term.control = kind.substr(11, kind.size() - 12);
    } else {
      term.kind = ContrastKind::Weights;
      std::size_t from = 0;
      while (from <= kind.size()) {
        const std::size_t comma = std::min(kind.find(',', from), kind.size());
        double w = 0;
        if (!parseDouble(kind.substr(from, comma - from), w) || !std::isfinite(w)) {
          throw std::runtime_error("contrast \"" + text + "\": cannot read \"" + kind + "\"" +
                                   usage);
        }
        term.weights.push_back(w);
        from = comma + 1;
      }
    }
    spec.terms.push_back(std::move(term));
    start = star + 1;
  }
  return spec;
}

}  // namespace vehicles::experiment
