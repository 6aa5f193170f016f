// The repeated-measures ANOVA, sphericity, contrasts and descriptives against reference values
// computed with R (afex/car, emmeans; see tests/experiment/data/README.md), the exact fractions
// of the hand-checkable dataset c, the degenerate cases, invariance properties and errors.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../experiment/src/analysis_spec.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/stats.h"

using namespace vehicles::experiment;
using Json = nlohmann::json;

namespace {

const std::string kData = std::string(VEHICLES_SOURCE_DIR) + "/tests/experiment/data/";
// Every reference number must match to this relative tolerance...
constexpr double kRelative = 1e-6;
// ... or, for reference values that are exactly 0, to this absolute one.
constexpr double kAbsolute = 1e-12;

Json reference(const std::string& name) {
  std::ifstream in(kData + name);
  REQUIRE(in);
  return Json::parse(in);
}

// A reference number: "Inf"/"-Inf" are infinities, "NaN" (0/0) and "NA" (no value) are NaN.
double refNumber(const Json& value) {
  if (value.is_number()) return value.get<double>();
  const std::string s = value.get<std::string>();
  if (s == "Inf") return std::numeric_limits<double>::infinity();
  if (s == "-Inf") return -std::numeric_limits<double>::infinity();
  REQUIRE((s == "NaN" || s == "NA"));
  return std::numeric_limits<double>::quiet_NaN();
}

void checkNumber(double actual, double expected, const std::string& what) {
  INFO(what << ": actual " << actual << ", expected " << expected);
  if (std::isnan(expected)) {
    CHECK(std::isnan(actual));
  } else if (std::isinf(expected)) {
    CHECK(actual == expected);
  } else {
    CHECK(std::abs(actual - expected) <= kRelative * std::abs(expected) + kAbsolute);
  }
}

void checkNumber(double actual, const Json& expected, const std::string& what) {
  checkNumber(actual, refNumber(expected), what);
}

// The reference's design: A = group_size (3, 10), B = range (inf, 0.5, 0.1), cells A-major.
AnovaSpec referenceSpec(const std::string& dv) {
  AnovaSpec spec;
  spec.subject = "world";
  spec.dv = dv;
  spec.within = {"group_size", "range"};
  spec.levels = {{"group_size", {"3", "10"}}, {"range", {"inf", "0.5", "0.1"}}};
  for (const char* text :
       {"range:helmert@helmert2", "range:vs_control@control2",
        "range:vs_control(inf)@control_plus_lowmid3", "range:0,-1,1@control_plus_lowmid3",
        "group_size:adjacent*range:helmert@AxB:helmert2",
        "group_size:adjacent*range:vs_control@AxB:control2",
        "group_size:adjacent*range:vs_control@AxB:control_plus_lowmid3",
        "group_size:adjacent*range:0,-1,1@AxB:control_plus_lowmid3", "group_size:adjacent"}) {
    spec.contrasts.push_back(parseContrast(text));
  }
  return spec;
}

// Where each contrast of referenceSpec is in the reference JSON: (block, name). The reference
// applies its families separately within B_main and AxB, so the interaction families are
// "AxB:<reference family>".
const std::vector<std::pair<std::string, std::string>> kReferenceContrasts = {
    {"B_main", "limited_vs_inf"},
    {"B_main", "r0.1_vs_r0.5"},
    {"B_main", "r0.5_vs_inf"},
    {"B_main", "r0.1_vs_inf"},
    {"B_main", "r0.5_vs_inf"},
    {"B_main", "r0.1_vs_inf"},
    {"B_main", "r0.1_vs_r0.5"},
    {"AxB", "A10_minus_A3_x_limited_vs_inf"},
    {"AxB", "A10_minus_A3_x_r0.1_vs_r0.5"},
    {"AxB", "A10_minus_A3_x_r0.5_vs_inf"},
    {"AxB", "A10_minus_A3_x_r0.1_vs_inf"},
    {"AxB", "A10_minus_A3_x_r0.5_vs_inf"},
    {"AxB", "A10_minus_A3_x_r0.1_vs_inf"},
    {"AxB", "A10_minus_A3_x_r0.1_vs_r0.5"},
    {"", "A_main_10_minus_3"},
};

void checkAgainstReference(const std::string& dataset, const std::string& dv) {
  const Json ref = reference(dataset + ".json").at("outcomes").at(dv);
  const AnovaResult r = rmAnova(readCsv(kData + dataset + ".csv"), referenceSpec(dv));
  const std::string where = dataset + " " + dv + " ";

  // Descriptives.
  const std::vector<std::string> cells = {"3:inf", "3:0.5", "3:0.1", "10:inf", "10:0.5", "10:0.1"};
  REQUIRE(r.descriptives.cells.size() == cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    checkNumber(r.descriptives.cells[i].mean, ref.at("cell_means").at(cells[i]),
                where + "mean " + cells[i]);
    checkNumber(r.descriptives.cells[i].sd, ref.at("cell_sd").at(cells[i]),
                where + "sd " + cells[i]);
  }
  checkNumber(r.grand_mean, ref.at("grand_mean"), where + "grand mean");
  checkNumber(r.ss_subjects, ref.at("SS_subjects"), where + "SS_subjects");

  // Effects, sphericity.
  REQUIRE(r.effects.size() == 3);
  const std::vector<std::string> names = {"A", "B", "AxB"};
  CHECK(r.effects[0].name == "group_size");
  CHECK(r.effects[1].name == "range");
  CHECK(r.effects[2].name == "group_size x range");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const EffectResult& e = r.effects[i];
    const Json& a = ref.at("anova").at(names[i]);
    const std::string w = where + names[i] + " ";
    checkNumber(e.ss, a.at("SS"), w + "SS");
    checkNumber(e.df, a.at("df"), w + "df");
    checkNumber(e.ms, a.at("MS"), w + "MS");
    checkNumber(e.ss_error, a.at("SS_error"), w + "SS_error");
    checkNumber(e.df_error, a.at("df_error"), w + "df_error");
    checkNumber(e.ms_error, a.at("MS_error"), w + "MS_error");
    checkNumber(e.f, a.at("F"), w + "F");
    checkNumber(e.p, a.at("p"), w + "p");
    checkNumber(e.partial_eta_sq, a.at("partial_eta_sq"), w + "partial eta2");
    checkNumber(e.generalized_eta_sq, a.at("generalized_eta_sq"), w + "generalized eta2");
    checkNumber(e.gg_epsilon, a.at("GG_epsilon"), w + "GG epsilon");
    checkNumber(e.gg_epsilon * e.df_error, a.at("GG_df_error"), w + "GG df error");
    checkNumber(e.gg_p, a.at("GG_p"), w + "GG p");
    checkNumber(e.hf_epsilon_raw, a.at("HF_epsilon_raw"), w + "HF epsilon raw");
    checkNumber(e.hf_epsilon, a.at("HF_epsilon"), w + "HF epsilon");
    checkNumber(e.hf_p, a.at("HF_p"), w + "HF p");
    checkNumber(e.lb_epsilon, a.at("LB_epsilon"), w + "LB epsilon");
    checkNumber(e.lb_p, a.at("LB_p"), w + "LB p");
    checkNumber(static_cast<double>(e.mauchly.error_rank), a.at("SSPE_rank_relative"), w + "rank");

    const Json& m = ref.at("mauchly").at(names[i]);
    checkNumber(e.mauchly.w, m.at("W"), w + "Mauchly W");
    checkNumber(e.mauchly.chi2, m.at("chisq"), w + "Mauchly chi2");
    checkNumber(e.mauchly.df, m.at("df"), w + "Mauchly df");
    checkNumber(e.mauchly.p, m.at("p"), w + "Mauchly p");
    CHECK(e.mauchly.tested == (e.df > 1));
  }

  // Contrasts.
  REQUIRE(r.contrasts.size() == kReferenceContrasts.size());
  for (std::size_t i = 0; i < r.contrasts.size(); ++i) {
    const ContrastResult& c = r.contrasts[i];
    const auto& [block, name] = kReferenceContrasts[i];
    const Json& x =
        block.empty() ? ref.at("contrasts").at(name) : ref.at("contrasts").at(block).at(name);
    const std::string w = where + c.name + " (" + name + ") ";
    REQUIRE(c.cell_weights.size() == x.at("cell_weights").size());
    for (std::size_t j = 0; j < c.cell_weights.size(); ++j) {
      checkNumber(c.cell_weights[j], x.at("cell_weights")[j], w + "weight");
    }
    checkNumber(c.estimate, x.at("estimate"), w + "estimate");
    checkNumber(c.se, x.at("SE"), w + "SE");
    checkNumber(c.t, x.at("t"), w + "t");
    checkNumber(c.f, x.at("F"), w + "F");
    checkNumber(c.df_error, x.at("df_error"), w + "df error");
    checkNumber(c.p, x.at("p"), w + "p");
    checkNumber(c.ss, x.at("SS_unit"), w + "SS unit");
    checkNumber(c.ss_error, x.at("SS_error_unit"), w + "SS error unit");
    checkNumber(c.partial_eta_sq, x.at("partial_eta_sq"), w + "partial eta2");
    const std::string family = c.family.rfind("AxB:", 0) == 0 ? c.family.substr(4) : c.family;
    if (x.at("p_bonferroni").contains(family)) {
      checkNumber(c.p_bonferroni, x.at("p_bonferroni").at(family), w + "Bonferroni p");
    } else {
      CHECK(c.family_size == 1);
      checkNumber(c.p_bonferroni, c.p, w + "Bonferroni p of a family of one");
    }
  }
}

// Every number of a result, in a fixed order (for the invariance properties).
std::vector<double> withinNumbers(const AnovaResult& r) {
  std::vector<double> out;
  for (const auto& e : r.effects) {
    // Generalized eta squared is left out on purpose: it counts the subjects' variation.
    out.insert(out.end(), {e.ss,
                           e.df,
                           e.ms,
                           e.ss_error,
                           e.df_error,
                           e.ms_error,
                           e.f,
                           e.p,
                           e.partial_eta_sq,
                           e.gg_epsilon,
                           e.hf_epsilon_raw,
                           e.hf_epsilon,
                           e.lb_epsilon,
                           e.gg_p,
                           e.hf_p,
                           e.lb_p,
                           e.mauchly.w,
                           e.mauchly.chi2,
                           e.mauchly.df,
                           e.mauchly.p});
  }
  for (const auto& c : r.contrasts) {
    out.insert(out.end(), {c.estimate, c.se, c.t, c.f, c.p, c.p_bonferroni, c.ss, c.ss_error,
                           c.partial_eta_sq});
  }
  return out;
}

void checkSame(const std::vector<double>& a, const std::vector<double>& b, double tolerance) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("number " << i << ": " << a[i] << " vs " << b[i]);
    if (std::isnan(b[i])) {
      CHECK(std::isnan(a[i]));
    } else if (std::isinf(b[i])) {
      CHECK(a[i] == b[i]);
    } else {
      CHECK(std::abs(a[i] - b[i]) <= tolerance * std::abs(b[i]) + kAbsolute);
    }
  }
}

}  // namespace

TEST_CASE("stats: dataset a matches R (afex/car, emmeans) within 1e-6") {
  checkAgainstReference("dataset_a", "participation");
  checkAgainstReference("dataset_a", "unanimous");
}

TEST_CASE("stats: dataset c matches R, including its rank-deficient error matrix") {
  checkAgainstReference("dataset_c", "participation");
  checkAgainstReference("dataset_c", "unanimous");
  const AnovaResult r = rmAnova(readCsv(kData + "dataset_c.csv"), referenceSpec("unanimous"));
  const EffectResult& b = r.effects[1];
  CHECK(b.mauchly.error_rank == 1);
  CHECK(b.mauchly.w == 0);
  CHECK(b.mauchly.chi2 == std::numeric_limits<double>::infinity());
  CHECK(b.mauchly.p == 0);
  CHECK(b.gg_epsilon == 0.5);
  CHECK(b.hf_epsilon == 0.5);
  // r0.5_vs_inf has a zero SE: t = -inf, F = inf, p = 0 exactly.
  CHECK(r.contrasts[2].se == 0);
  CHECK(r.contrasts[2].t == -std::numeric_limits<double>::infinity());
  CHECK(r.contrasts[2].p == 0);
}

TEST_CASE("stats: dataset d (ceiling, every error SS exactly zero) matches the exact reference") {
  checkAgainstReference("dataset_d_edge", "participation");
  checkAgainstReference("dataset_d_edge", "unanimous");
  const AnovaResult r = rmAnova(readCsv(kData + "dataset_d_edge.csv"), referenceSpec("unanimous"));
  // A and AxB: SS = SS_error = 0, F undefined; B: SS > 0 = SS_error, F = inf, p = 0.
  CHECK(r.effects[0].ss == 0);
  CHECK(r.effects[0].ss_error == 0);
  CHECK(std::isnan(r.effects[0].f));
  CHECK(r.effects[1].f == std::numeric_limits<double>::infinity());
  CHECK(r.effects[1].p == 0);
  CHECK(std::isnan(r.effects[2].f));
  CHECK(r.effects[1].mauchly.error_rank == 0);
  CHECK(std::isnan(r.effects[1].mauchly.w));
  // JSON: undefined is null, infinity the string "inf".
  const Json j = anovaToJson(r);
  CHECK(j["effects"][0]["F"].is_null());
  CHECK(j["effects"][1]["F"] == "inf");
  CHECK(j["effects"][0]["mauchly"]["p"].is_null());
  CHECK(j["effects"][0]["mauchly"]["tested"] == false);
  const std::string text = formatAnova(r);
  CHECK_THAT(text, Catch::Contains("undefined"));
  CHECK_THAT(text, Catch::Contains("inf"));
}

TEST_CASE("stats: dataset c gives its exact fractions") {
  const AnovaResult r = rmAnova(readCsv(kData + "dataset_c.csv"), referenceSpec("participation"));
  constexpr double kExact = 1e-12;
  const auto exact = [&](double actual, double expected, const char* what) {
    INFO(what << ": " << actual << " vs " << expected);
    CHECK(std::abs(actual - expected) <= kExact * std::abs(expected));
  };
  exact(r.grand_mean, 625.0 / 9, "grand mean");
  exact(r.ss_subjects, 1225.0 / 9, "SS subjects");
  const EffectResult &a = r.effects[0], &b = r.effects[1], &ab = r.effects[2];
  exact(a.ss, 800, "SS A");
  exact(a.ss_error, 75, "SS error A");
  exact(a.f, 64.0 / 3, "F A");
  exact(a.p, 1 - 8 / std::sqrt(70.0), "p A");
  exact(b.ss, 51100.0 / 9, "SS B");
  exact(b.ss_error, 500.0 / 9, "SS error B");
  exact(b.f, 1022.0 / 5, "F B");
  exact(b.p, std::pow(1 + b.f / 2, -2), "p B");
  exact(ab.ss, 100.0 / 3, "SS AxB");
  exact(ab.ss_error, 500.0 / 3, "SS error AxB");
  exact(ab.f, 2.0 / 5, "F AxB");
  exact(ab.p, std::pow(1.2, -2), "p AxB");
  for (const EffectResult* e : {&b, &ab}) {
    exact(e->mauchly.w, 9.0 / 25, "W");
    exact(e->mauchly.chi2, std::log(25.0 / 9), "chi2");
    CHECK(e->mauchly.df == 2);
    exact(e->mauchly.p, 3.0 / 5, "Mauchly p");
    exact(e->gg_epsilon, 25.0 / 41, "GG");
    exact(e->hf_epsilon_raw, 17.0 / 16, "HF raw");
    CHECK(e->hf_epsilon == 1);
  }
  CHECK_FALSE(a.mauchly.tested);
  exact(r.contrasts[0].estimate, -185.0 / 6, "limited_vs_inf estimate");
  exact(r.contrasts[0].f, 1369, "limited_vs_inf F");
  exact(r.contrasts[1].estimate, -25, "r0.1_vs_r0.5 estimate");
  exact(r.contrasts[1].f, 75, "r0.1_vs_r0.5 F");
  // The unit-scaled Helmert contrasts add up to the effect.
  exact(r.contrasts[0].ss + r.contrasts[1].ss, b.ss, "Helmert SS sum");
  exact(r.contrasts[0].ss_error + r.contrasts[1].ss_error, b.ss_error, "Helmert error sum");
}

TEST_CASE("stats: the order of rows and of subjects does not change a number") {
  const CsvTable table = readCsv(kData + "dataset_a.csv");
  const AnovaSpec spec = referenceSpec("participation");
  const AnovaResult base = rmAnova(table, spec);

  // Rows reversed, then rotated: every number is bit-identical (subjects are sorted).
  CsvTable shuffled = table;
  std::reverse(shuffled.rows.begin(), shuffled.rows.end());
  std::reverse(shuffled.lines.begin(), shuffled.lines.end());
  std::rotate(shuffled.rows.begin(), shuffled.rows.begin() + 7, shuffled.rows.end());
  std::rotate(shuffled.lines.begin(), shuffled.lines.begin() + 7, shuffled.lines.end());
  CHECK(anovaToJson(rmAnova(shuffled, spec)) == anovaToJson(base));

  // Subjects relabelled in reverse (world w -> 11 - w): the same numbers up to rounding.
  CsvTable relabelled = table;
  const std::size_t world = table.column("world");
  for (auto& row : relabelled.rows) row[world] = std::to_string(11 - std::stoi(row[world]));
  const AnovaResult permuted = rmAnova(relabelled, spec);
  constexpr double kRounding = 1e-12;
  checkSame(withinNumbers(permuted), withinNumbers(base), kRounding);
  CHECK(permuted.ss_subjects == Approx(base.ss_subjects).epsilon(kRounding));
}

TEST_CASE("stats: a constant added to one subject leaves every within effect unchanged") {
  const CsvTable table = readCsv(kData + "dataset_a.csv");
  for (const char* dv : {"participation", "unanimous"}) {
    const AnovaSpec spec = referenceSpec(dv);
    const AnovaResult base = rmAnova(table, spec);
    CsvTable shifted = table;
    const std::size_t world = table.column("world"), column = table.column(dv);
    constexpr double kShift = 37.25;
    for (auto& row : shifted.rows) {
      if (row[world] == "4") row[column] = std::to_string(std::stod(row[column]) + kShift);
    }
    const AnovaResult after = rmAnova(shifted, spec);
    constexpr double kRounding = 1e-9;
    checkSame(withinNumbers(after), withinNumbers(base), kRounding);
    CHECK(after.ss_subjects > base.ss_subjects);
  }
}

TEST_CASE("stats: three within factors give all seven effects, their SS adding up") {
  // A 2 x 2 x 3 design: the effects come main effects first, then two-way, then three-way,
  // with df = the product of (levels - 1), and every effect's SS plus its error SS add up to the
  // within-subject SS (the orthonormal contrasts partition it).
  std::string text = "s,f1,f2,f3,y\n";
  const int subjects = 5;
  for (int s = 1; s <= subjects; ++s) {
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b) {
        for (int c = 0; c < 3; ++c) {
          const double y = 10 * s + 3 * a + 2 * b * a + ((s * 7 + a * 5 + b * 3 + c) % 4);
          text += std::to_string(s) + "," + std::to_string(a) + "," + std::to_string(b) + "," +
                  std::to_string(c) + "," + std::to_string(y) + "\n";
        }
      }
    }
  }
  AnovaSpec spec;
  spec.subject = "s";
  spec.dv = "y";
  spec.within = {"f1", "f2", "f3"};
  const AnovaResult r = rmAnova(parseCsv(text, "three.csv"), spec);
  REQUIRE(r.effects.size() == 7);
  const std::vector<std::string> names = {"f1",      "f2",      "f3",          "f1 x f2",
                                          "f1 x f3", "f2 x f3", "f1 x f2 x f3"};
  for (std::size_t i = 0; i < names.size(); ++i) CHECK(r.effects[i].name == names[i]);
  CHECK(r.effects[2].df == 2);
  CHECK(r.effects[6].df == 2);
  CHECK(r.effects[6].df_error == 8);
  // The total within-subject SS is the sum of every effect and error SS.
  double total = 0;
  for (const auto& e : r.effects) total += e.ss + e.ss_error;
  const CsvTable table = parseCsv(text, "three.csv");
  double within = 0;
  for (int s = 1; s <= subjects; ++s) {
    double sum = 0, squares = 0;
    int count = 0;
    for (const auto& row : table.rows) {
      if (row[0] != std::to_string(s)) continue;
      const double y = std::stod(row[4]);
      sum += y;
      squares += y * y;
      ++count;
    }
    within += squares - sum * sum / count;
  }
  CHECK(total == Approx(within).epsilon(1e-12));
}

TEST_CASE("stats: missing, duplicate and malformed records are errors naming where") {
  const std::string header = "world,group_size,range,participation\n";
  std::string full = header;
  for (int w = 1; w <= 3; ++w) {
    for (const char* g : {"3", "10"}) {
      for (const char* range : {"inf", "0.5", "0.1"}) {
        full += std::to_string(w) + "," + g + "," + range + "," + std::to_string(50 + w) + "\n";
      }
    }
  }
  AnovaSpec spec;
  spec.subject = "world";
  spec.dv = "participation";
  spec.within = {"range", "group_size"};
  CHECK_NOTHROW(rmAnova(parseCsv(full, "runs.csv"), spec));

  // Drop world 3's (group_size 3, range 0.1) record: line 2 + 2*6 + 2 = 16.
  std::string missing;
  {
    std::istringstream in(full);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      if (++number != 16) missing += line + "\n";
    }
  }
  CHECK_THROWS_WITH(rmAnova(parseCsv(missing, "runs.csv"), spec),
                    "runs.csv: subject world=3 has no record for range=0.1, group_size=3");
  CHECK_THROWS_WITH(rmAnova(parseCsv(full + "2,10,0.5,99\n", "runs.csv"), spec),
                    Catch::StartsWith("runs.csv:20: a second record for subject world=2 in "
                                      "range=0.5, group_size=10 (the first is on line 12)"));
  std::string bad = full;
  bad.replace(bad.find("3,inf,51"), 8, "3,inf,x1");
  CHECK_THROWS_WITH(rmAnova(parseCsv(bad, "runs.csv"), spec),
                    "runs.csv:2: column participation: expected a finite number, found \"x1\"");
  AnovaSpec no_column = spec;
  no_column.dv = "outcome";
  CHECK_THROWS_WITH(rmAnova(parseCsv(full, "runs.csv"), no_column),
                    Catch::Contains("runs.csv: no column \"outcome\""));
  AnovaSpec wrong_levels = spec;
  wrong_levels.levels["range"] = {"inf", "0.5"};
  CHECK_THROWS_WITH(rmAnova(parseCsv(full, "runs.csv"), wrong_levels),
                    "runs.csv:4: range = \"0.1\" is not among the levels given (inf, 0.5)");
  AnovaSpec unknown_contrast = spec;
  unknown_contrast.contrasts = {parseContrast("speed:helmert")};
  CHECK_THROWS_WITH(rmAnova(parseCsv(full, "runs.csv"), unknown_contrast),
                    Catch::Contains("\"speed\", which is not a within factor"));
  AnovaSpec bad_weights = spec;
  bad_weights.contrasts = {parseContrast("range:1,1,1")};
  CHECK_THROWS_WITH(rmAnova(parseCsv(full, "runs.csv"), bad_weights),
                    Catch::Contains("must sum to 0"));
  CHECK_THROWS_WITH(rmAnova(parseCsv(header + "1,3,inf,5\n1,10,inf,6\n", "runs.csv"), spec),
                    Catch::Contains("factor range has 1 level(s) (inf)"));
}

TEST_CASE("stats: contrasts parse from the command-line form") {
  const ContrastSpec c = parseContrast("lm=group_size:adjacent*range:vs_control(inf)@fam");
  CHECK(c.name == "lm");
  CHECK(c.family == "fam");
  REQUIRE(c.terms.size() == 2);
  CHECK(c.terms[0].factor == "group_size");
  CHECK(c.terms[0].kind == ContrastKind::Adjacent);
  CHECK(c.terms[1].kind == ContrastKind::VsControl);
  CHECK(c.terms[1].control == "inf");
  const ContrastSpec w = parseContrast("range:-1,0.5,0.5");
  CHECK(w.terms[0].weights == std::vector<double>{-1, 0.5, 0.5});
  CHECK_THROWS_WITH(parseContrast("range"), Catch::Contains("cannot read \"range\""));
  CHECK_THROWS_WITH(parseContrast("range:1,x"), Catch::Contains("cannot read \"1,x\""));
}

TEST_CASE("stats: an analysis spec reads from JSON and errors name the pointer") {
  const Json doc = Json::parse(R"({"analysis": [{
      "dv": "participation", "within": ["group_size", "range"], "subject": "world",
      "levels": {"group_size": ["3", "10"], "range": ["inf", "0.5", "0.1"]},
      "contrasts": [
        {"factor": "range", "type": "helmert", "family": "helmert2"},
        {"factor": "range", "type": "vs_control", "control": "inf", "family": "control2"},
        {"name": "low_vs_mid", "factor": "range", "weights": [0, -1, 1]},
        {"interaction": [{"factor": "group_size", "type": "adjacent"},
                         {"factor": "range", "type": "helmert"}], "family": "helmert2"}]}]})");
  const AnovaSpec spec = anovaSpecFromJson(doc["analysis"][0], "exp.json", "/analysis/0");
  CHECK(spec.within == std::vector<std::string>{"group_size", "range"});
  REQUIRE(spec.contrasts.size() == 4);
  CHECK(spec.contrasts[2].name == "low_vs_mid");
  CHECK(spec.contrasts[3].terms.size() == 2);
  // Round trip.
  CHECK(anovaSpecToJson(anovaSpecFromJson(anovaSpecToJson(spec), "x", "")) ==
        anovaSpecToJson(spec));
  // The analysis runs: the contrasts match the reference's names and families.
  const AnovaResult r = rmAnova(readCsv(kData + "dataset_a.csv"), spec);
  REQUIRE(r.contrasts.size() == 2 + 2 + 1 + 2);
  CHECK(r.contrasts[0].name == "range: mean(0.5, 0.1) - inf");
  CHECK(r.contrasts[1].name == "range: 0.1 - 0.5");
  CHECK(r.contrasts[2].name == "range: 0.5 - inf");
  CHECK(r.contrasts[4].name == "low_vs_mid");
  CHECK(r.contrasts[4].family_size == 1);
  CHECK(r.contrasts[5].name == "group_size: 10 - 3 x range: mean(0.5, 0.1) - inf");
  CHECK(r.contrasts[5].family_size == 4);  // helmert2 holds both sets

  const auto error = [&](const char* text) {
    try {
      anovaSpecFromJson(Json::parse(text), "exp.json", "/analysis/0");
    } catch (const vehicles::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error(R"({"dv": "p", "within": ["a"], "subject": "s", "contrast": []})"),
             Catch::Contains("/analysis/0/contrast") && Catch::Contains("did you mean"));
  CHECK_THAT(error(R"({"dv": "p", "within": [], "subject": "s"})"),
             Catch::Contains("exp.json: at /analysis/0/within: expected an array of factor names, "
                             "at least 1"));
  CHECK_THAT(error(R"({"dv": "p", "within": ["a"], "subject": "s",
                       "contrasts": [{"factor": "a", "type": "polynomial"}]})"),
             Catch::Contains("/analysis/0/contrasts/0/type"));
  CHECK_THAT(error(R"({"dv": "p", "within": ["a"], "subject": "s", "levels": {"b": ["1"]}})"),
             Catch::Contains("/analysis/0/levels/b"));
  CHECK_THAT(error(R"({"within": ["a"], "subject": "s"})"), Catch::Contains("\"dv\""));
  // What ties values together: a contrast on a factor that is not within, weights that do not
  // sum to 0, weights with another type, a term contrast that is also an interaction.
  CHECK_THAT(error(R"({"dv": "p", "within": ["range"], "subject": "s",
                       "contrasts": [{"factor": "rnage"}]})"),
             Catch::Contains("at /analysis/0/contrasts/0/factor: expected one of the within "
                             "factors: range, found \"rnage\" (did you mean \"range\"?)"));
  CHECK_THAT(error(R"({"dv": "p", "within": ["a"], "subject": "s",
                       "contrasts": [{"factor": "a", "weights": [1, 1]}]})"),
             Catch::Contains("at /analysis/0/contrasts/0/weights: expected weights that sum to 0"));
  CHECK_THAT(error(R"({"dv": "p", "within": ["a"], "subject": "s",
                       "contrasts": [{"factor": "a", "type": "adjacent", "weights": [1, -1]}]})"),
             Catch::Contains("/analysis/0/contrasts/0/weights: expected \"weights\" exactly"));
  CHECK_THAT(error(R"({"dv": "p", "within": ["a", "b"], "subject": "s",
                       "contrasts": [{"factor": "a", "interaction": [{"factor": "a"},
                                                                     {"factor": "b"}]}]})"),
             Catch::Contains("at /analysis/0/contrasts/0: expected a contrast with \"factor\" or "
                             "with \"interaction\""));
}

TEST_CASE("stats: every mistake of an analysis spec is reported at once") {
  try {
    anovaSpecsFromJson(Json::parse(R"([{"dv": "p", "within": "a,b", "subject": "s"},
        {"dv": "p", "within": ["a"], "subject": 3,
         "contrasts": [{"factor": "a", "type": "vs-control"}, {"factr": "a"}]}])"),
                       "exp.json", "/analysis");
    FAIL("no error");
  } catch (const vehicles::ConfigError& e) {
    const std::string text = e.what();
    CHECK(e.file() == "exp.json");
    CHECK_THAT(text, Catch::Contains("at /analysis/0/within: expected an array of factor names"));
    CHECK_THAT(text, Catch::Contains("at /analysis/1/subject: expected a string"));
    CHECK_THAT(text, Catch::Contains("at /analysis/1/contrasts/0/type: expected one of helmert, "
                                     "adjacent, vs_control, weights, found the string "
                                     "\"vs-control\" (did you mean \"vs_control\"?)"));
    CHECK_THAT(text, Catch::Contains("at /analysis/1/contrasts/1/factr"));
    CHECK(e.more().size() == 3);
  }
  // A weight that is not a number: a type the spec holds.
  CHECK_THROWS_WITH(anovaSpecFromJson(Json::parse(R"({"dv": "p", "within": ["a"], "subject": "s",
                                        "contrasts": [{"factor": "a", "weights": [1, "x"]}]})"),
                                      "exp.json", ""),
                    Catch::Contains("at /contrasts/0/weights/1: expected a finite number"));
}

TEST_CASE("stats: a contrast that does not fit the data is said where the spec writes it") {
  const std::string csv = "world,range,y\n1,inf,1\n1,0.1,2\n2,inf,2\n2,0.1,4\n3,inf,1\n3,0.1,5\n";
  const CsvTable table = parseCsv(csv, "runs.csv");
  const auto error = [&](const char* contrast) {
    const std::string text = std::string(R"({"analysis": [{"dv": "y", "within": ["range"],
        "subject": "world", "contrasts": [)") +
                             contrast + "]}]}";
    const AnovaSpec spec =
        anovaSpecsFromJson(Json::parse(text)["analysis"], "exp.json", "/analysis")[0];
    try {
      rmAnova(table, spec);
    } catch (const vehicles::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error(R"({"factor": "range", "type": "vs_control", "control": "infinite"})"),
             Catch::Contains("exp.json: at /analysis/0/contrasts/0/control: expected one of the "
                             "levels of range in runs.csv: inf, 0.1, found \"infinite\""));
  CHECK_THAT(error(R"({"factor": "range", "weights": [1, -0.5, -0.5]})"),
             Catch::Contains("exp.json: at /analysis/0/contrasts/0/weights: expected one weight "
                             "per level of range in runs.csv (2: inf, 0.1), found 3 weights"));
  CHECK(error(R"({"factor": "range", "type": "vs_control", "control": "0.1"})") == "no error");
}

TEST_CASE("stats: descriptives give mean, SD, n and the t-based 95% CI") {
  const Descriptives d = describe(parseCsv("g,y\na,1\na,2\na,3\nb,10\n", "d.csv"), "y", {"g"});
  REQUIRE(d.cells.size() == 2);
  CHECK(d.cells[0].levels == std::vector<std::string>{"a"});
  CHECK(d.cells[0].n == 3);
  CHECK(d.cells[0].mean == Approx(2));
  CHECK(d.cells[0].sd == Approx(1));
  // With 2 df the t quantile has a closed form: t(u) = (2u - 1) / sqrt(2u (1 - u)).
  const double u = 0.975;
  const double t = (2 * u - 1) / std::sqrt(2 * u * (1 - u));
  CHECK(d.cells[0].ci_high - d.cells[0].mean == Approx(t / std::sqrt(3.0)).epsilon(1e-12));
  CHECK(d.cells[0].mean - d.cells[0].ci_low == Approx(t / std::sqrt(3.0)).epsilon(1e-12));
  CHECK(d.cells[1].n == 1);
  CHECK(std::isnan(d.cells[1].sd));
}

TEST_CASE("stats: the text tables hold every section and the JSON every effect") {
  const AnovaResult r = rmAnova(readCsv(kData + "dataset_a.csv"), referenceSpec("participation"));
  const std::string text = formatAnova(r);
  for (const char* part :
       {"Descriptive statistics", "Mauchly's test of sphericity",
        "Tests of within-subjects effects", "Greenhouse-Geisser", "Huynh-Feldt", "Lower-bound",
        "Error(group_size x range)", "Planned contrasts", "410.15", "0.6080"}) {
    CHECK_THAT(text, Catch::Contains(part));
  }
  const Json j = anovaToJson(r);
  REQUIRE(j["effects"].size() == 3);
  CHECK(j["effects"][1]["effect"] == "range");
  CHECK(j["effects"][1]["F"].get<double>() == Approx(410.1525470599782).epsilon(1e-9));
  CHECK(j["contrasts"].size() == kReferenceContrasts.size());
}

TEST_CASE("stats: an experiment's analysis is checked against its measures and factors") {
  Experiment e;
  e.factors = {{"range", {{"inf", {}, {}}, {"0.1", {}, {}}}}, {"group_size", {{"10", {}, {}}}}};
  e.metric_measures = {{{"participation", "", {}}, {"outcome", "", {"mob", "flee"}}}};
  const auto errors = [&](const char* text) {
    const AnovaSpec a = anovaSpecFromJson(Json::parse(text), "exp.json", "/analysis/0");
    vehicles::ErrorList list;
    vehicles::experiment::detail::checkAnalysisAgainst(a, e, list);
    try {
      list.throwIfAny();
    } catch (const vehicles::ConfigError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  CHECK(errors(R"({"dv": "participation", "within": ["range", "replicate"], "subject": "world",
                   "contrasts": [{"factor": "range", "type": "vs_control", "control": "inf"}]})") ==
        "no error");
  const std::string all = errors(R"({"dv": "participaton", "within": ["range", "groupsize"],
      "subject": "wrld", "levels": {"range": ["inf", "0.2"]},
      "contrasts": [{"factor": "range", "type": "vs_control", "control": "infinite"},
                    {"factor": "range", "weights": [1, -0.5, -0.5]}]})");
  CHECK_THAT(all, Catch::Contains("exp.json: at /analysis/0/dv: expected a numeric measure of the "
                                  "metrics: participation, found \"participaton\" (did you mean "
                                  "\"participation\"?)"));
  CHECK_THAT(all, Catch::Contains("at /analysis/0/within/1: expected a factor of the experiment "
                                  "(or replicate): range, group_size, replicate, found "
                                  "\"groupsize\" (did you mean \"group_size\"?)"));
  CHECK_THAT(all, Catch::Contains("at /analysis/0/subject: expected a column of runs.csv"));
  CHECK_THAT(all, Catch::Contains("at /analysis/0/levels/range/1: expected a level of range: inf, "
                                  "0.1, found \"0.2\""));
  CHECK_THAT(all, Catch::Contains("at /analysis/0/contrasts/0/control: expected one of the levels "
                                  "of range: inf, 0.2, found \"infinite\""));
  CHECK_THAT(all, Catch::Contains("at /analysis/0/contrasts/1/weights: expected one weight per "
                                  "level of range (2: inf, 0.2), found 3 weights"));
}
