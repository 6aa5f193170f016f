// The SVG figures: well-formed XML (a small checker below) holding the expected bars, points and
// error bars for a known input.
#include <catch2/catch.hpp>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "vehicles/experiment/plot.h"

using namespace vehicles::experiment;

namespace {

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
};

// Checks that text is one well-formed XML element tree (tags balanced and properly nested,
// attribute values quoted, names unique per element, only the five predefined entities and
// numeric references) and returns its elements in document order. FAILs on the first problem.
std::vector<Element> parseXml(const std::string& text) {
  std::vector<Element> elements;
  std::vector<std::string> open;
  bool root_closed = false;
  std::size_t i = 0;
  const auto fail = [&](const std::string& what) {
    FAIL("XML: " << what << " at offset " << i << ": " << text.substr(i, 60));
  };
  const auto checkEntities = [&](const std::string& s) {
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (s[k] == '<') fail("'<' in text or attribute");
      if (s[k] != '&') continue;
      const std::size_t end = s.find(';', k);
      if (end == std::string::npos) fail("unterminated entity");
      const std::string entity = s.substr(k + 1, end - k - 1);
      if (entity != "amp" && entity != "lt" && entity != "gt" && entity != "quot" &&
          entity != "apos" && (entity.empty() || entity[0] != '#')) {
        fail("unknown entity &" + entity + ";");
      }
    }
  };
  const auto isName = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':';
  };
  while (i < text.size()) {
    const std::size_t lt = text.find('<', i);
    const std::string between =
        text.substr(i, lt == std::string::npos ? std::string::npos : lt - i);
    checkEntities(between);
    if (open.empty() && between.find_first_not_of(" \t\r\n") != std::string::npos) {
      fail("text outside the root element");
    }
    if (lt == std::string::npos) break;
    i = lt + 1;
    if (text.compare(i, 1, "/") == 0) {  // closing tag
      const std::size_t gt = text.find('>', i);
      if (gt == std::string::npos) fail("unterminated closing tag");
      const std::string name = text.substr(i + 1, gt - i - 1);
      if (open.empty() || open.back() != name) fail("mismatched </" + name + ">");
      open.pop_back();
      if (open.empty()) root_closed = true;
      i = gt + 1;
      continue;
    }
    if (root_closed) fail("a second root element");
    Element e;
    while (i < text.size() && isName(text[i])) e.name.push_back(text[i++]);
    if (e.name.empty()) fail("a tag without a name");
    for (;;) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      if (i >= text.size()) fail("unterminated tag");
      if (text.compare(i, 2, "/>") == 0) {
        i += 2;
        if (open.empty()) root_closed = true;
        break;
      }
      if (text[i] == '>') {
        ++i;
        open.push_back(e.name);
        break;
      }
      std::string name;
      while (i < text.size() && isName(text[i])) name.push_back(text[i++]);
      if (name.empty() || text.compare(i, 2, "=\"") != 0) fail("attribute without =\"...\"");
      i += 2;
      const std::size_t quote = text.find('"', i);
      if (quote == std::string::npos) fail("unterminated attribute value");
      const std::string value = text.substr(i, quote - i);
      checkEntities(value);
      if (!e.attributes.emplace(name, value).second) fail("attribute " + name + " twice");
      i = quote + 1;
    }
    elements.push_back(std::move(e));
  }
  if (!open.empty()) FAIL("XML: unclosed <" << open.back() << ">");
  if (!root_closed) FAIL("XML: no root element");
  return elements;
}

std::size_t count(const std::vector<Element>& elements, const std::string& name,
                  const std::string& cls) {
  std::size_t n = 0;
  for (const auto& e : elements) {
    const auto c = e.attributes.find("class");
    if (e.name == name && c != e.attributes.end() && c->second == cls) ++n;
  }
  return n;
}

const Element& find(const std::vector<Element>& elements, const std::string& cls,
                    const std::map<std::string, std::string>& data) {
  for (const auto& e : elements) {
    const auto c = e.attributes.find("class");
    if (c == e.attributes.end() || c->second != cls) continue;
    bool all = true;
    for (const auto& [key, value] : data) {
      const auto a = e.attributes.find(key);
      all = all && a != e.attributes.end() && a->second == value;
    }
    if (all) return e;
  }
  FAIL("no element of class " << cls);
  return elements.front();
}

// 4 worlds x group_size (3, 10) x range (inf, 0.5, 0.1). Outcomes: inf always unanimous; 0.5
// unanimous for worlds 1-2, partial for 3-4; 0.1 failed for 3 robots, partial (worlds 1-2) or
// failed (3-4) for 10. Participation = 90 at inf, 60 at 0.5, 30 at 0.1, +10 for 10 robots, plus
// the world number (so each cell has a spread).
CsvTable knownRuns() {
  std::string text = "world,group_size,range,outcome,participation\n";
  for (int w = 1; w <= 4; ++w) {
    for (const char* g : {"3", "10"}) {
      for (const char* r : {"inf", "0.5", "0.1"}) {
        const std::string range = r, group = g;
        std::string outcome = "unanimous";
        if (range == "0.5" && w > 2) outcome = "partial";
        if (range == "0.1") outcome = (group == "10" && w <= 2) ? "partial" : "failed";
        const int base = range == "inf" ? 90 : range == "0.5" ? 60 : 30;
        const int p = base + (group == "10" ? 10 : 0) + w - 5;
        text += std::to_string(w) + "," + group + "," + range + "," + outcome + "," +
                std::to_string(p) + "\n";
      }
    }
  }
  return parseCsv(text, "runs.csv");
}

}  // namespace

TEST_CASE("plot: category counts per factor level") {
  StackedBarsSpec spec;
  spec.by = {"range", "group_size"};
  spec.categories = {"unanimous", "partial", "failed"};
  const auto counts = countCategories(knownRuns(), spec);
  REQUIRE(counts.size() == 2);
  CHECK(counts[0].levels == std::vector<std::string>{"inf", "0.5", "0.1"});
  CHECK(counts[0].counts[0] == std::vector<std::size_t>{8, 0, 0});
  CHECK(counts[0].counts[1] == std::vector<std::size_t>{4, 4, 0});
  CHECK(counts[0].counts[2] == std::vector<std::size_t>{0, 2, 6});
  CHECK(counts[1].counts[0] == std::vector<std::size_t>{6, 2, 4});
  CHECK(counts[1].counts[1] == std::vector<std::size_t>{6, 4, 2});
  spec.categories = {"unanimous", "partial"};
  CHECK_THROWS_WITH(countCategories(knownRuns(), spec),
                    Catch::Contains("runs.csv:4: outcome = \"failed\" is not among the "
                                    "categories given (unanimous, partial)"));
}

TEST_CASE("plot: stacked bars are well-formed SVG with one rect per non-empty segment") {
  StackedBarsSpec spec;
  spec.by = {"range", "group_size"};
  spec.categories = {"unanimous", "partial", "failed"};
  const std::string svg = stackedBarsSvg(knownRuns(), spec);
  const auto elements = parseXml(svg);
  REQUIRE(elements.front().name == "svg");
  CHECK(elements.front().attributes.at("xmlns") == "http://www.w3.org/2000/svg");
  // range: 1 + 2 + 2 segments; group_size: 3 + 3.
  CHECK(count(elements, "rect", "bar") == 11);
  CHECK(count(elements, "rect", "swatch") == 3);
  CHECK(count(elements, "text", "axis-label") == 3);      // runs (%), range, group_size
  CHECK(count(elements, "text", "tick-label") == 6 + 5);  // 0..100% and the 5 levels
  // Range 0.1: failed is 75% of the 240 px plot height, partial 25%.
  const auto& failed = find(elements, "bar", {{"data-level", "0.1"}, {"data-category", "failed"}});
  CHECK(std::stod(failed.attributes.at("height")) == Approx(180));
  const auto& partial =
      find(elements, "bar", {{"data-level", "0.1"}, {"data-category", "partial"}});
  CHECK(std::stod(partial.attributes.at("height")) == Approx(60));
  // Stacked in the order given, first at the bottom: failed sits on partial, which sits on the
  // axis (y = 44 + 240: title band plus plot height).
  CHECK(std::stod(failed.attributes.at("y")) + 180 ==
        Approx(std::stod(partial.attributes.at("y"))));
  CHECK(std::stod(partial.attributes.at("y")) + 60 == Approx(44 + 240));
  CHECK_THAT(svg, Catch::Contains(">75%</text>"));
}

TEST_CASE("plot: interaction plot has a point, an error bar and two caps per cell") {
  InteractionPlotSpec spec;
  spec.measure = "participation";
  spec.x = "range";
  spec.lines = "group_size";
  const std::string svg = interactionPlotSvg(knownRuns(), spec);
  const auto elements = parseXml(svg);
  CHECK(count(elements, "circle", "point") == 6);
  CHECK(count(elements, "line", "errorbar") == 6);
  CHECK(count(elements, "line", "errorbar-cap") == 12);
  CHECK(count(elements, "polyline", "series") == 2);
  CHECK(count(elements, "line", "swatch") == 2);
  // Cell (10, 0.5): participation 66, 67, 68, 69: mean 67.5; the error bar spans the t CI
  // 67.5 +- 3.182446 * sd / 2 with sd = sqrt(5/3), symmetric about the point.
  const auto& point = find(elements, "point", {{"data-series", "10"}, {"data-level", "0.5"}});
  const auto& bar = find(elements, "errorbar", {{"data-series", "10"}, {"data-level", "0.5"}});
  const double cy = std::stod(point.attributes.at("cy"));
  const double y1 = std::stod(bar.attributes.at("y1")), y2 = std::stod(bar.attributes.at("y2"));
  CHECK((y1 + y2) / 2 == Approx(cy).margin(0.01));
  CHECK(point.attributes.at("cx") == bar.attributes.at("x1"));
  CHECK_THAT(svg, Catch::Contains("mean 67.5"));
  // The 10-robot series is above the 3-robot one at every range (smaller y).
  for (const char* range : {"inf", "0.5", "0.1"}) {
    const auto& ten = find(elements, "point", {{"data-series", "10"}, {"data-level", range}});
    const auto& three = find(elements, "point", {{"data-series", "3"}, {"data-level", range}});
    CHECK(std::stod(ten.attributes.at("cy")) < std::stod(three.attributes.at("cy")));
  }
}

TEST_CASE("plot: default figures of an analysis, written atomically into a directory") {
  const CsvTable runs = knownRuns();
  AnovaSpec analysis;
  analysis.dv = "participation";
  analysis.subject = "world";
  analysis.within = {"range", "group_size"};
  analysis.levels = {{"range", {"inf", "0.5", "0.1"}}};
  const FigureSet set = defaultFigures(runs, analysis);
  REQUIRE(set.interactions.size() == 1);
  REQUIRE(set.bars.size() == 1);
  CHECK(set.interactions[0].x == "range");
  CHECK(set.interactions[0].lines == "group_size");
  CHECK(figureFileName(set.bars[0]) == "outcome_by_range_group_size.svg");
  CHECK(figureFileName(set.interactions[0]) == "participation_by_range_and_group_size.svg");
  // Level orders of factors the plot does not show are ignored.
  InteractionPlotSpec extra = set.interactions[0];
  extra.levels["seed"] = {"1", "2"};
  CHECK(count(parseXml(interactionPlotSvg(runs, extra)), "circle", "point") == 6);

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "vehicles_test_plot_figures" / "nested";
  std::filesystem::remove_all(dir.parent_path());
  const auto paths = writeFigures(runs, set, dir.string());
  REQUIRE(paths.size() == 2);
  for (const auto& path : paths) {
    std::ifstream in(path);
    const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(svg == (path == paths[0] ? stackedBarsSvg(runs, set.bars[0])
                                   : interactionPlotSvg(runs, set.interactions[0])));
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  }
  std::filesystem::remove_all(dir.parent_path());
}

TEST_CASE("plot: labels are escaped and cells with one run have no error bar") {
  const CsvTable runs =
      parseCsv("a,b,y,o\nx<1,\"p&q\",1,\"say \"\"hi\"\"\"\nx<1,r,2,o'k\n", "t.csv");
  InteractionPlotSpec spec{"y", "a", "b", {}, "", ""};
  const auto elements = parseXml(interactionPlotSvg(runs, spec));
  CHECK(count(elements, "circle", "point") == 2);
  CHECK(count(elements, "line", "errorbar") == 0);
  StackedBarsSpec bars;
  bars.outcome = "o";
  bars.by = {"a", "b"};
  const auto bar_elements = parseXml(stackedBarsSvg(runs, bars));
  CHECK(count(bar_elements, "rect", "bar") == 2 + 2);
  CHECK_THROWS_WITH(interactionPlotSvg(runs, {"z", "a", "b", {}, "", ""}),
                    Catch::Contains("no column \"z\""));
}
