// `vehicles list`: every registered kind (behaviours, arbiters, scenario metrics, sensor kinds,
// and the conditions and actions of state machines) with its parameters, as text, JSON, a
// Markdown table, or the whole of docs/reference.md.
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "commands.h"
#include "vehicles/core/condition.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/metric.h"
#include "vehicles/plugins/loader.h"
#include "vehicles/sim/sensor_type.h"

namespace vehicles::cli {

namespace {

std::string typeName(const ParamSpec& p) {
  switch (p.type) {
    case ParamType::Number:
      return "number";
    case ParamType::Integer:
      return "integer";
    case ParamType::Boolean:
      return "boolean";
    case ParamType::String:
      return "string";
    case ParamType::Enum:
      return "enum";
    case ParamType::NumberList:
      return "number[]";
    case ParamType::Matrix:
      return "matrix";
    case ParamType::Json:
      return "json";
    case ParamType::Object:
    case ParamType::Variant:
      return "object";
    case ParamType::Array:
      return "array";
    case ParamType::Map:
      return "object of names";
    case ParamType::AnyOf:
      return "one of several";
  }
  return "?";
}

std::string rangeText(const ParamSpec& p) {
  if (p.type == ParamType::Enum) return joinNames(p.choices);
  const bool lo = std::isfinite(p.min), hi = std::isfinite(p.max);
  if (!lo && !hi) return "";
  return fmt::format("[{}, {}]", lo ? fmt::format("{}", p.min) : "-inf",
                     hi ? fmt::format("{}", p.max) : "inf");
}

bool hasTypicalRange(const ParamSpec& p) {
  return std::isfinite(p.typical_min) || std::isfinite(p.typical_max);
}

// An example node of a kind, with every parameter at its default (a required one as <name>):
// {"type": ...} for types, {"kind": ...} for sensor kinds, the bare keys for conditions and
// actions.
std::string exampleNode(const TypeInfo& type, const std::string& kind) {
  nlohmann::ordered_json node = nlohmann::ordered_json::object();  // (in the declared order)
  if (kind == "sensor") {
    node["kind"] = type.name;
  } else if (kind != "condition" && kind != "action") {
    node["type"] = type.name;
  }
  for (const ParamSpec& p : type.params) {
    if (p.required()) {
      node[p.name] = "<" + p.name + ">";
    } else if (!p.default_value.is_null()) {
      node[p.name] = p.default_value;
    }
  }
  return node.dump();
}

// The plug-in a kind of group kind comes from, or null for a built-in.
const plugins::LoadedPlugin* origin(const std::string& kind, const std::string& name) {
  return plugins::pluginOf(kind == "behavior" ? "behaviour" : kind, name);
}

// " [plug-in NAME VERSION]" for a kind a plug-in added, "" for a built-in.
std::string originText(const std::string& kind, const std::string& name) {
  const plugins::LoadedPlugin* p = origin(kind, name);
  return p ? fmt::format(" [plug-in {} {}]", p->name, p->version) : "";
}

struct Group {
  const char* kind;    // JSON / Markdown kind
  const char* title;   // text heading
  const char* anchor;  // reference.md: the heading's anchor
  const char* where;   // reference.md: where a node of this kind is written
  std::vector<const TypeInfo*> types;
};

// Every kind in its group. The sensor kinds', conditions' and actions' descriptions live here
// (the registries hand out copies or their own structs), and so do the metrics' measures.
struct Catalogue {
  std::vector<TypeInfo> conditions = conditionKinds();
  std::vector<TypeInfo> actions = actionKinds();
  std::vector<TypeInfo> sensor_kinds;
  std::vector<Group> groups = {
      {"behavior",
       "Behaviours",
       "behaviours",
       "`{\"type\": NAME, ...}` under a controller's `\"behaviors\"`, or inline where a node is "
       "expected",
       {}},
      {"arbiter",
       "Arbiters",
       "arbiters",
       "`{\"type\": NAME, ...}` as a controller's or a state's `\"arbiter\"`, or inline where a "
       "node is expected",
       {}},
      {"metric",
       "Metrics (experiment files)",
       "metrics-experiment-files",
       "`{\"type\": NAME, ...}` in an experiment's `\"metrics\"`",
       {}},
      {"sensor",
       "Sensor kinds (robot-model files)",
       "sensor-kinds-robot-model-files",
       "`\"kind\": NAME` of a sensor group in a robot model's `\"sensors\"`, beside the keys "
       "every group has (`kind`, `doc`, `noise`, `lookup_table`, `sensors`)",
       {}},
      {"condition",
       "Conditions (state-machine transitions and rules)",
       "conditions-state-machine-transitions-and-rules",
       "the `\"when\"` of a state machine's transition or `while` rule, and inside `all`, `any`, "
       "`not`",
       {}},
      {"action",
       "Actions (state-machine transitions and rules)",
       "actions-state-machine-transitions-and-rules",
       "keys of a state machine's transition or `while` rule; they run in this order",
       {}}};
  std::map<std::string, std::vector<experiment::MeasureSpec>> measures;  // metric -> measures

  explicit Catalogue(const Registry& registry) {
    for (const TypeInfo& t : conditions) groups[4].types.push_back(&t);
    for (const TypeInfo& t : actions) groups[5].types.push_back(&t);
    // Sensor kinds declare their parameters as types do (the keys of a group besides the
    // common ones).
    sensor_kinds.reserve(sim::sensorTypes().types().size());
    for (const auto& [name, type] : sim::sensorTypes().types()) {
      sensor_kinds.push_back({.name = name, .doc = type.doc, .params = type.params});
      groups[3].types.push_back(&sensor_kinds.back());
    }
    for (const auto& [name, type] : registry.types()) {
      groups[type.kind == NodeKind::Behavior ? 0 : 1].types.push_back(&type);
    }
    for (const auto& [name, metric] : experiment::metricTypes().types()) {
      groups[2].types.push_back(&metric.info);
      std::vector<experiment::MeasureSpec> specs = metric.measures;
      if (metric.measures_for) {
        // Measures that depend on parameters: shown for a behaviour named <b>.
        const Json node = {{"type", name}, {"behaviors", {"<b>"}}};
        specs = metric.measuresFor(experiment::metricTypes().validate(node, JsonPointer()));
      }
      measures[name] = specs;
    }
  }
  Catalogue(const Catalogue&) = delete;  // (the groups point into the vectors)
  Catalogue& operator=(const Catalogue&) = delete;

  std::string measureNames(const std::string& metric) const {
    std::vector<std::string> names;
    for (const auto& m : measures.at(metric)) names.push_back(m.name);
    return joinNames(names);
  }
};

void printMarkdown(const Catalogue& c, std::ostream& out) {
  out << "| type | kind | what it does | parameters (default) |\n|---|---|---|---|\n";
  for (const Group& g : c.groups) {
    for (const TypeInfo* type : g.types) {
      std::string params;
      for (const auto& p : type->params) {
        params += (params.empty() ? "" : ", ") + ("`" + p.name) +
                  (p.required()                ? " (required)`"
                   : p.default_value.is_null() ? " (optional)`"
                   : p.type == ParamType::Json ? "`"
                                               : " = " + p.default_value.dump() + "`");
      }
      const std::string kind = std::string(g.kind) == "behavior" ? "behaviour" : g.kind;
      out << fmt::format("| `{}` | {}{} | {} | {} |\n", type->name, kind,
                         originText(g.kind, type->name), type->doc, params);
    }
  }
}

void printJson(const Catalogue& c, std::ostream& out) {
  Json all = Json::array();
  for (const Group& g : c.groups) {
    for (const TypeInfo* type : g.types) {
      Json params = Json::array();
      for (const auto& p : type->params) {
        Json entry = {{"name", p.name},
                      {"type", typeName(p)},
                      {"doc", p.doc},
                      {"required", p.required()},
                      {"default", p.default_value}};
        if (std::isfinite(p.min)) entry["min"] = p.min;
        if (std::isfinite(p.max)) entry["max"] = p.max;
        if (!p.choices.empty()) entry["choices"] = p.choices;
        params.push_back(entry);
      }
      Json entry = {{"type", type->name}, {"kind", g.kind}, {"doc", type->doc}, {"params", params}};
      if (std::string(g.kind) == "metric") entry["measures"] = c.measureNames(type->name);
      if (const plugins::LoadedPlugin* p = origin(g.kind, type->name)) {
        entry["plugin"] = {{"name", p->name}, {"version", p->version}, {"path", p->path}};
      }
      all.push_back(entry);
    }
  }
  out << all.dump(2) << "\n";
}

void printText(const Catalogue& c, bool one, std::ostream& out) {
  bool first = true;
  for (const Group& g : c.groups) {
    if (one && g.types.empty()) continue;
    out << (first ? "" : "\n") << g.title << "\n";
    first = false;
    for (const TypeInfo* type : g.types) {
      out << fmt::format("\n  {}: {}{}\n", type->name, type->doc, originText(g.kind, type->name));
      for (const auto& p : type->params) {
        const std::string def =
            p.required() ? "required"
                         : (p.default_value.is_null() ? "optional" : "= " + p.default_value.dump());
        out << fmt::format(
            "    {:<22} {:<9} {:<18} {:<16} {}{}\n", p.name, typeName(p), def, rangeText(p), p.doc,
            hasTypicalRange(p) ? fmt::format(" (typically {} to {})", p.typical_min, p.typical_max)
                               : "");
      }
      if (std::string(g.kind) == "metric") {
        out << fmt::format("    measures: {}\n", c.measureNames(type->name));
      }
      if (one) out << "    example: " << exampleNode(*type, g.kind) << "\n";
    }
  }
}

// A Markdown table cell: '|' would end it, a line break the row.
std::string cell(const std::string& text) {
  std::string escaped;
  for (char ch : text) {
    if (ch == '|') {
      escaped += "\\|";
    } else {
      escaped += ch == '\n' ? ' ' : ch;
    }
  }
  return escaped;
}

void printKindReference(const Catalogue& c, const Group& g, const TypeInfo& type,
                        std::ostream& out) {
  out << fmt::format("\n### `{}`\n\n{}{}\n", type.name, type.doc, originText(g.kind, type.name));
  if (!type.params.empty()) {
    out << "\n| parameter | type | default | range | typical | what it is |\n"
           "|---|---|---|---|---|---|\n";
    for (const ParamSpec& p : type.params) {
      std::string def = "required";
      if (!p.required()) {
        def = p.default_value.is_null() ? "optional (none)"
                                        : fmt::format("`{}`", p.default_value.dump());
      }
      std::string typical;
      if (hasTypicalRange(p)) {
        typical = fmt::format("{} to {}", p.typical_min, p.typical_max);
        if (!p.typical_hint.empty()) typical += " (" + p.typical_hint + ")";
      }
      out << fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", p.name, typeName(p), cell(def),
                         cell(rangeText(p)), cell(typical), cell(p.doc));
    }
  }
  if (std::string(g.kind) == "metric") {
    out << "\n| measure | what it is |\n|---|---|\n";
    for (const auto& m : c.measures.at(type.name)) {
      std::string doc = m.doc;
      if (!m.categories.empty()) doc += " (one of: " + joinNames(m.categories) + ")";
      out << fmt::format("| `{}` | {} |\n", m.name, cell(doc));
    }
  }
  out << "\nExample (every parameter at its default, a required one as <name>):\n\n```json\n"
      << exampleNode(type, g.kind) << "\n```\n";
}

void printReference(const Catalogue& c, std::ostream& out) {
  out << "# Reference\n\n"
         "<!-- Generated by `vehicles list --reference` from the registry; do not edit. The\n"
         "     test `cli: reference` compares the two: regenerate this file with\n"
         "     `vehicles list --reference > docs/reference.md`. -->\n\n"
         "Every kind the registry knows, with its parameters: type, default, hard range (a value\n"
         "outside it is an error), typical range (a value outside it is allowed, but\n"
         "`vehicles validate` and `vehicles run` warn), and what it is, with its unit. The same\n"
         "declarations check documents (`vehicles validate`), make the JSON Schema\n"
         "(`vehicles schema`) and are printed by `vehicles list` (`vehicles list NAME` for one\n"
         "kind). What the behaviours and arbiters compute:\n"
         "[architecture.md](architecture.md#semantics).\n\n"
         "| group | kinds |\n|---|---|\n";
  for (const Group& g : c.groups) {
    if (g.types.empty()) continue;  // (vehicles list --reference NAME: only NAME's group)
    std::string names;
    for (const TypeInfo* type : g.types) {
      names += fmt::format("{}[`{}`](#{})", names.empty() ? "" : ", ", type->name, type->name);
    }
    out << fmt::format("| [{}](#{}) | {} |\n", g.title, g.anchor, names);
  }
  for (const Group& g : c.groups) {
    if (g.types.empty()) continue;
    out << fmt::format("\n## {}\n\nWritten as {}.\n", g.title, g.where);
    for (const TypeInfo* type : g.types) printKindReference(c, g, *type, out);
  }
}

}  // namespace

int list(const Registry& registry, ListFormat format, std::ostream& out, const std::string& name,
         std::ostream& err) {
  Catalogue c(registry);
  if (!name.empty()) {
    std::vector<std::string> known;
    bool found = false;
    for (Group& g : c.groups) {
      std::vector<const TypeInfo*> kept;
      for (const TypeInfo* t : g.types) {
        known.push_back(t->name);
        if (t->name == name) kept.push_back(t);
      }
      found = found || !kept.empty();
      g.types = kept;
    }
    if (!found) {
      err << "vehicles list: there is no kind \"" << name << "\"" << didYouMean(name, known)
          << "; vehicles list shows them all\n";
      return 1;
    }
  }
  switch (format) {
    case ListFormat::Markdown:
      printMarkdown(c, out);
      break;
    case ListFormat::Json:
      printJson(c, out);
      break;
    case ListFormat::Reference:
      printReference(c, out);
      break;
    case ListFormat::Text:
      printText(c, !name.empty(), out);
      break;
  }
  return 0;
}

}  // namespace vehicles::cli
