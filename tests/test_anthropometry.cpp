#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/human/anthropometry.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

std::vector<std::vector<std::string>> readCsv(const std::string& file) {
  std::ifstream in(test::sourcePath("data/anthropometry/" + file));
  EXPECT_TRUE(in.good()) << file;
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {  // skip the column names
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    rows.push_back(f);
  }
  return rows;
}

// A CSV cell equals a compiled number bit for bit (strtod and the compiler round the same
// decimal text identically); an empty cell is NaN.
void expectCell(const std::string& cell, double value, const std::string& where) {
  if (cell.empty()) {
    EXPECT_TRUE(std::isnan(value)) << where;
  } else {
    EXPECT_EQ(std::strtod(cell.c_str(), nullptr), value) << where << " cell \"" << cell << "\"";
  }
}

AnthropometryInput input(const std::string& sex, double age, double h, double m, const std::string& pop) {
  AnthropometryInput in;
  in.sex = sex;
  in.age = age;
  in.height = h;
  in.mass = m;
  in.population = pop;
  return in;
}

void expectRejected(const AnthropometryInput& in, const std::string& fragment) {
  try {
    computeAnthropometry(in);
    ADD_FAILURE() << "accepted an input that should fail with \"" << fragment << "\"";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << "message: " << e.what();
  }
}

}  // namespace

TEST(Anthropometry, CompiledTablesEqualVendoredCsv) {
  {
    for (bool female : {false, true}) {
      const auto rows = readCsv(female ? "deleva_female.csv" : "deleva_male.csv");
      const int n = female ? tables::kDeLevaFemaleRows : tables::kDeLevaMaleRows;
      const tables::DeLevaRow* t = female ? tables::kDeLevaFemale : tables::kDeLevaMale;
      ASSERT_EQ(static_cast<int>(rows.size()), n);
      for (int i = 0; i < n; ++i) {
        const auto& r = rows[i];
        ASSERT_EQ(r.size(), 11u);
        EXPECT_EQ(r[0], t[i].segment);
        EXPECT_EQ(r[1], t[i].table4_part);
        EXPECT_EQ(r[2], t[i].proximal_endpoint);
        EXPECT_EQ(r[3], t[i].distal_endpoint);
        const double v[7] = {t[i].length_mm, t[i].length_over_stature, t[i].mass_frac, t[i].com_frac,
                             t[i].r_sag,     t[i].r_trans,             t[i].r_long};
        for (int k = 0; k < 7; ++k) expectCell(r[4 + k], v[k], std::string("de Leva ") + r[0]);
      }
    }
  }
  {
    const auto rows = readCsv("zatsiorsky_regression_male.csv");
    ASSERT_EQ(static_cast<int>(rows.size()), tables::kZatsiorskyRegressionMaleRows);
    for (int i = 0; i < tables::kZatsiorskyRegressionMaleRows; ++i) {
      const auto& r = rows[i];
      const auto& t = tables::kZatsiorskyRegressionMale[i];
      ASSERT_EQ(r.size(), 8u);
      EXPECT_EQ(r[0], t.segment);
      EXPECT_EQ(r[1], t.quantity);
      EXPECT_EQ(r[2], t.unit);
      const double v[5] = {t.B0, t.B1, t.B2, t.R, t.sigma};
      for (int k = 0; k < 5; ++k) expectCell(r[3 + k], v[k], "ZS regression " + r[0] + " " + r[1]);
    }
  }
  for (bool female : {false, true}) {
    const auto rows = readCsv(female ? "zatsiorsky_mean_female.csv" : "zatsiorsky_mean_male.csv");
    const int n = female ? tables::kZatsiorskyMeanFemaleRows : tables::kZatsiorskyMeanMaleRows;
    const tables::ZsMeanRow* t = female ? tables::kZatsiorskyMeanFemale : tables::kZatsiorskyMeanMale;
    ASSERT_EQ(static_cast<int>(rows.size()), n);
    for (int i = 0; i < n; ++i) {
      const auto& r = rows[i];
      ASSERT_EQ(r.size(), 10u);
      EXPECT_EQ(r[0], t[i].segment);
      const double v[9] = {t[i].mass_kg,    t[i].com_pct,      t[i].mass_pct, t[i].I_ap_kgcm2, t[i].I_ml_kgcm2,
                           t[i].I_long_kgcm2, t[i].r_ap_pct, t[i].r_ml_pct, t[i].r_long_pct};
      for (int k = 0; k < 9; ++k) expectCell(r[1 + k], v[k], "ZS mean " + r[0]);
    }
  }
  {
    const auto rows = readCsv("population_segment_mass_percent.csv");
    ASSERT_EQ(static_cast<int>(rows.size()), tables::kPopulationMassPercentRows);
    for (int i = 0; i < tables::kPopulationMassPercentRows; ++i) {
      const auto& r = rows[i];
      const auto& t = tables::kPopulationMassPercent[i];
      ASSERT_EQ(r.size(), 9u) << i;
      EXPECT_EQ(r[0], t.dataset);
      EXPECT_EQ(r[1], t.reference);
      EXPECT_EQ(r[2], t.population);
      EXPECT_EQ(r[3], t.sex);
      EXPECT_EQ(r[4], t.age);
      EXPECT_EQ(r[5], t.segment);
      expectCell(r[6], t.mass_pct, r[0] + " " + r[5]);
      expectCell(r[8], t.com_pct, r[0] + " " + r[5]);
    }
  }
  {
    const auto rows = readCsv("segment_lengths_from_stature.csv");
    ASSERT_EQ(static_cast<int>(rows.size()), tables::kStatureProportionsRows);
    for (int i = 0; i < tables::kStatureProportionsRows; ++i) {
      const auto& r = rows[i];
      const auto& t = tables::kStatureProportions[i];
      EXPECT_EQ(r[0], t.set);
      EXPECT_EQ(r[1], t.quantity);
      expectCell(r[3], t.male_frac_H, r[1]);
      expectCell(r[4], t.female_frac_H, r[1]);
    }
  }
}

// de Leva's own consistency: mass fractions sum to 1.0000 (male) / 0.9999 (female) and
// upper + middle + lower trunk = trunk (to the 4-digit rounding of the table).
TEST(Anthropometry, DeLevaTableConsistency) {
  for (bool female : {false, true}) {
    double sum = 0;
    for (const char* s : {"head", "upper_trunk", "middle_trunk", "lower_trunk"}) sum += tables::deLeva(female, s).mass_frac;
    for (const char* s : {"upper_arm", "forearm", "hand", "thigh", "shank", "foot"})
      sum += 2 * tables::deLeva(female, s).mass_frac;
    EXPECT_NEAR(sum, female ? 0.9999 : 1.0000, 1e-9);
    const double trunk = tables::deLeva(female, "upper_trunk").mass_frac + tables::deLeva(female, "middle_trunk").mass_frac +
                         tables::deLeva(female, "lower_trunk").mass_frac;
    EXPECT_NEAR(trunk, tables::deLeva(female, "trunk").mass_frac, 1.5e-4);
  }
}

// The de Leva reference subjects reproduce Table 4: mass fractions (renormalised by the
// table's own sum: exactly 1 for men, 0.9999 for women), CoM fractions and radii of
// gyration of every segment, and for the limbs the reference lengths themselves
// (trunk and head lengths carry the documented trunk_scale). 1e-12 relative: the values
// pass through a handful of multiplications and one square root.
TEST(Anthropometry, DeLevaReferenceSubjectsReproduceTable4) {
  const char* mass_rows[kNumSegments] = {"lower_trunk", "middle_trunk", "upper_trunk", "head",  "upper_arm", "forearm",
                                         "hand",        "upper_arm",    "forearm",     "hand",  "thigh",     "shank",
                                         "foot",        "thigh",        "shank",       "foot"};
  const char* geom_rows[kNumSegments] = {"lower_trunk", "middle_trunk", "upper_trunk_2", "head_2", "upper_arm", "forearm",
                                         "hand",        "upper_arm",    "forearm",       "hand",   "thigh",     "shank_2",
                                         "foot",        "thigh",        "shank_2",       "foot"};
  for (bool female : {false, true}) {
    const double M = female ? 61.9 : 73.0, H = female ? 1.735 : 1.741;
    const Anthropometry A = computeAnthropometry(input(female ? "female" : "male", 30, H, M, "de_leva"));
    double fsum = 0;
    for (const char* r : mass_rows) fsum += tables::deLeva(female, r).mass_frac;
    for (int s = 0; s < kNumSegments; ++s) {
      const auto& P = A.segments[s];
      const auto& mrow = tables::deLeva(female, mass_rows[s]);
      const auto& grow = tables::deLeva(female, geom_rows[s]);
      const std::string what = std::string(female ? "female " : "male ") + P.name;
      EXPECT_NEAR(P.mass / M, mrow.mass_frac / fsum, 1e-12) << what;
      EXPECT_NEAR(P.mass / M, mrow.mass_frac, 1.5e-4 * mrow.mass_frac) << what;  // renormalisation is tiny
      const double L = P.length;
      if (s >= 4) EXPECT_NEAR(L, grow.length_mm / 1000.0, 1e-12) << what;
      else EXPECT_NEAR(L, A.trunk_scale * grow.length_mm / 1000.0, 1e-12) << what;
      // CoM fraction measured from de Leva's origin endpoint (cranial for head/trunk).
      double frac;
      if (s <= 3) frac = 1.0 - P.com.z() / L;
      else if (P.name.find("foot") != std::string::npos) frac = (P.com.x() + A.heel_offset) / L;
      else frac = -P.com.z() / L;
      EXPECT_NEAR(frac, grow.com_frac, 1e-12) << what;
      // Radii: sagittal -> x, transverse -> y, longitudinal -> z (foot: longitudinal -> x).
      const Vec3 r = (P.inertia / P.mass).cwiseSqrt() / L;
      const bool foot = P.name.find("foot") != std::string::npos;
      EXPECT_NEAR(r.x(), foot ? grow.r_long : grow.r_sag, 1e-12) << what;
      EXPECT_NEAR(r.y(), grow.r_trans, 1e-12) << what;
      EXPECT_NEAR(r.z(), foot ? grow.r_sag : grow.r_long, 1e-12) << what;
    }
    // The head/trunk chain correction: de Leva's oblique pieces stacked overshoot H by
    // ~2 % for men (README of the data); for women they nearly fit.
    EXPECT_GT(A.trunk_scale, 0.9);
    EXPECT_LT(A.trunk_scale, 1.05);
  }
}

// Zatsiorsky & Seluyanov regressions at the sample mean (73.0 kg, 174.1 cm) reproduce the
// mean male table: masses within 0.9 %, all 30 principal moments within 1.105 %. The
// sources give no sharp bound: the header of data/anthropometry/zatsiorsky_regression_male.csv
// says only that the moment rows reproduce the mean values "within ~1-2 %". 1.105 % is
// this code's measured worst case (arm I_ml at 1.1003 %, docs/human-model.md sec. 6)
// rounded up, i.e. a regression bound pinning today's agreement, inside the ~1-2 % of the
// data notes; a wrong coefficient or unit would miss it by far more.
TEST(Anthropometry, ZatsiorskyRegressionsReproduceMeanMaleTable) {
  const auto zs = zatsiorskyRegressionMale(73.0, 174.1);
  ASSERT_EQ(static_cast<int>(zs.size()), tables::kZatsiorskyMeanMaleRows);
  int checked = 0;
  for (int i = 0; i < tables::kZatsiorskyMeanMaleRows; ++i) {
    const auto& mean = tables::kZatsiorskyMeanMale[i];
    const ZatsiorskySegment* z = nullptr;
    for (const auto& s : zs)
      if (s.segment == mean.segment) z = &s;
    ASSERT_NE(z, nullptr) << mean.segment;
    EXPECT_NEAR(z->mass, mean.mass_kg, 0.009 * mean.mass_kg) << mean.segment;
    EXPECT_NEAR(z->I_ap, mean.I_ap_kgcm2, 0.01105 * mean.I_ap_kgcm2) << mean.segment;
    EXPECT_NEAR(z->I_ml, mean.I_ml_kgcm2, 0.01105 * mean.I_ml_kgcm2) << mean.segment;
    EXPECT_NEAR(z->I_long, mean.I_long_kgcm2, 0.01105 * mean.I_long_kgcm2) << mean.segment;
    checked += 3;
  }
  EXPECT_EQ(checked, 30);
}

// The axis mapping of de Leva's radii: with Zatsiorsky's mean masses and de Leva's
// lengths, m (r L)^2 with the sagittal radius gives Zatsiorsky's I_ap, the transverse one
// his I_ml and the longitudinal one I_long, within 2 % for the segments whose landmarks
// the two share (foot HEEL-TTIP, head VERT-CERV, upper trunk CERV-XYPH, middle trunk
// XYPH-OMPH). Swapping sagittal and transverse would miss the trunk by > 50 %.
TEST(Anthropometry, DeLevaRadiiReproduceZatsiorskyMoments) {
  const std::pair<const char*, const char*> pairs[] = {
      {"foot", "foot"}, {"head", "head_2"}, {"thorax", "upper_trunk_2"}, {"abdo", "middle_trunk"}};
  for (const auto& pr : pairs) {
    const tables::ZsMeanRow* z = nullptr;
    for (int i = 0; i < tables::kZatsiorskyMeanMaleRows; ++i)
      if (std::string(tables::kZatsiorskyMeanMale[i].segment) == pr.first) z = &tables::kZatsiorskyMeanMale[i];
    ASSERT_NE(z, nullptr);
    const auto& d = tables::deLeva(false, pr.second);
    const double Lcm = d.length_mm / 10.0;
    auto I = [&](double r) { return z->mass_kg * (r * Lcm) * (r * Lcm); };
    EXPECT_NEAR(I(d.r_sag), z->I_ap_kgcm2, 0.02 * z->I_ap_kgcm2) << pr.first;
    EXPECT_NEAR(I(d.r_trans), z->I_ml_kgcm2, 0.02 * z->I_ml_kgcm2) << pr.first;
    EXPECT_NEAR(I(d.r_long), z->I_long_kgcm2, 0.02 * z->I_long_kgcm2) << pr.first;
  }
}

// Adult men in the default population take their masses from the regressions: at the
// reference subject they stay within 2 % of de Leva's fractions (0.9 % regression vs
// mean, plus the renormalisation, whose size is reported in raw_mass_sum).
TEST(Anthropometry, DefaultMaleUsesZatsiorskyRegressions) {
  const Anthropometry A = computeAnthropometry(input("male", 30, 1.741, 73.0, "default"));
  EXPECT_NE(A.mass_source.find("Zatsiorsky"), std::string::npos);
  EXPECT_NEAR(A.raw_mass_sum, 73.0, 0.01 * 73.0);
  const auto f = populationMassFractions("de_leva", "male", 30);
  for (int s = 0; s < kNumSegments; ++s) EXPECT_NEAR(A.segments[s].mass / 73.0, f[s], 0.02 * f[s]) << segmentName(s);
  // Outside the regressions' domain (a 0.9 m, 18 kg adult gives a negative pelvis mass)
  // the de Leva fractions are used instead, and the notes say so.
  const Anthropometry S = computeAnthropometry(input("male", 30, 0.9, 18, "default"));
  EXPECT_NE(S.mass_source.find("de Leva"), std::string::npos) << S.mass_source;
  EXPECT_NE(S.notes.find("non-positive"), std::string::npos) << S.notes;
  // A heavier man of the same height gets a heavier trunk share (build through weight-for-height).
  const Anthropometry B = computeAnthropometry(input("male", 30, 1.741, 100.0, "default"));
  EXPECT_GT(B.segments[1].mass / 100.0, A.segments[1].mass / 73.0);
}

// Masses sum to the body mass to 1e-12 (relative) for every population, sex and a sweep
// of ages, including the children's interpolation and extrapolation ranges.
TEST(Anthropometry, MassesSumToBodyMassEverywhere) {
  int cases = 0;
  for (const std::string& pop : populationNames()) {
    const auto range = populationAgeRange(pop);
    for (const char* sex : {"male", "female"}) {
      for (double t : {0.0, 0.13, 0.37, 0.5, 0.81, 1.0}) {
        const double age = range.first + t * (range.second - range.first);
        for (double H : {0.9, 1.3, 1.75, 2.1}) {
          const double M = 22.0 * H * H;  // BMI 22
          const Anthropometry A = computeAnthropometry(input(sex, age, H, M, pop));
          EXPECT_NEAR(A.totalMass(), M, 1e-12 * M) << pop << " " << sex << " " << age << " " << H;
          for (const auto& s : A.segments) EXPECT_GT(s.mass, 0.0) << pop << " " << s.name;
          ++cases;
        }
      }
    }
  }
  EXPECT_GT(cases, 300);
}

// Children: piecewise-linear interpolation between Jensen's tabulated ages (6, 12, 15,
// 18 y); the tabulated ages reproduce their tables; below 6 y the 6-12 line is extended
// and the notes say so.
TEST(Anthropometry, ChildrenInterpolateBetweenJensenTables) {
  const auto f6 = populationMassFractions("children", "male", 6);
  const auto f12 = populationMassFractions("children", "male", 12);
  const auto f9 = populationMassFractions("children", "male", 9);
  for (int s = 0; s < kNumSegments; ++s) EXPECT_NEAR(f9[s], 0.5 * (f6[s] + f12[s]), 1e-15) << segmentName(s);
  // 6 y head+neck = 18.2 %, 12 y = 10.1 % (Jensen 1989, 1986), 9 y halfway.
  EXPECT_NEAR(f6[3], 0.182, 1e-15);
  EXPECT_NEAR(f12[3], 0.101, 1e-15);
  EXPECT_NEAR(f9[3], 0.1415, 1e-15);
  std::string notes;
  populationMassFractions("children", "female", 5, nullptr, &notes);
  EXPECT_NE(notes.find("EXTRAPOLATION"), std::string::npos) << notes;
  EXPECT_NE(notes.find("boys"), std::string::npos) << notes;
  populationMassFractions("children", "male", 13.5, nullptr, &notes);
  EXPECT_NE(notes.find("interpolation between the 12 y and 15 y"), std::string::npos) << notes;
  // The head fraction falls monotonically from 4 to 15 y (from 15 to 18 y it rises
  // again, 6.7 % -> 7.0 %: the 15 y table is Jensen 1986, the 18 y one Jensen 1989).
  double prev = 1.0;
  for (double age = 4; age <= 15; age += 0.5) {
    const double h = populationMassFractions("children", "male", age)[3];
    EXPECT_LT(h, prev + 1e-15) << age;
    prev = h;
  }
  // Default population routes a 10-year-old to the children's tables.
  const Anthropometry A = computeAnthropometry(input("male", 10, 1.4, 32, "default"));
  EXPECT_NE(A.mass_source.find("Jensen"), std::string::npos);
}

// Elderly and the other populations use their own tables, mapped onto the 16 segments.
TEST(Anthropometry, PopulationsUseTheirTables) {
  struct Case {
    const char* pop;
    const char* sex;
    double age;
    const char* source_word;
    double head_pct;  // the table's head+neck %, before renormalisation
  };
  const Case cases[] = {
      {"default", "male", 75, "Pavol", 6.62},
      {"elderly", "female", 70, "Pavol", 7.39},
      {"elderly_jensen_fletcher", "male", 70, "Jensen & Fletcher", 6.9},
      {"elderly_jensen_fletcher", "female", 70, "Jensen & Fletcher", 7.4},
      {"korean", "male", 30, "Ma", 8.090337336},
      {"korean", "female", 30, "Ma", 8.117752007},
      {"chinese", "male", 30, "Cheng", 7.7},
      {"japanese", "female", 30, "Fujikawa", 8.2},
      {"bulgarian", "male", 30, "Nikolova", 6.56},
      {"bulgarian", "female", 30, "Nikolova", 6.89},
  };
  for (const Case& c : cases) {
    const Anthropometry A = computeAnthropometry(input(c.sex, c.age, 1.70, 65, c.pop));
    EXPECT_NE(A.mass_source.find(c.source_word), std::string::npos) << c.pop << ": " << A.mass_source;
    const double head_frac = A.segments[3].mass / 65.0;
    EXPECT_NEAR(head_frac, c.head_pct / 100.0 * 65.0 / A.raw_mass_sum, 1e-12) << c.pop;
  }
  // Chinese (Cheng 2000) percentages sum to 106.2 %, Japanese (Fujikawa 1963) to 96.5 %:
  // renormalised, and reported.
  EXPECT_NEAR(computeAnthropometry(input("male", 30, 1.7, 65, "chinese")).raw_mass_sum / 65.0, 1.0616, 1e-3);
  EXPECT_NEAR(computeAnthropometry(input("male", 30, 1.7, 65, "japanese")).raw_mass_sum / 65.0, 0.965, 1e-3);
}

// Standing whole-body CoM of adults at ~55-58 % of stature (Winter 2009 gives ~0.55-0.57 H
// for the sacral level): a physical plausibility check on geometry and masses together.
TEST(Anthropometry, StandingComHeightIsPlausible) {
  for (const char* sex : {"male", "female"}) {
    const Anthropometry A = computeAnthropometry(input(sex, 30, 1.75, 70, "default"));
    const Vec3 c = A.standingCom();
    EXPECT_GT(c.z(), 0.53 * 1.75) << sex;
    EXPECT_LT(c.z(), 0.60 * 1.75) << sex;
    EXPECT_NEAR(c.y(), 0.0, 1e-12);
  }
}

TEST(Anthropometry, InvalidInputsRejectedWithMessages) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  expectRejected(input("other", 30, 1.75, 75, "default"), "sex = \"other\": must be \"male\" or \"female\"");
  expectRejected(input("male", 30, 1.75, 75, "martian"), "population = \"martian\": must be one of default, de_leva");
  expectRejected(input("male", 30, -1.7, 75, "default"), "height_m = -1.7: must be in [0.5, 2.5]");
  expectRejected(input("male", 30, 0.49, 75, "default"), "height_m = 0.49: must be in [0.5, 2.5]");
  expectRejected(input("male", 30, 2.6, 75, "default"), "height_m = 2.6: must be in [0.5, 2.5]");
  expectRejected(input("male", 30, nan, 75, "default"), "height_m = nan: must be in [0.5, 2.5]");
  expectRejected(input("male", 30, inf, 75, "default"), "height_m = inf: must be in [0.5, 2.5]");
  expectRejected(input("male", 30, 1.75, 1.5, "default"), "mass_kg = 1.5: must be in [2, 300]");
  expectRejected(input("male", 30, 1.75, 301, "default"), "mass_kg = 301: must be in [2, 300]");
  expectRejected(input("male", 30, 1.75, nan, "default"), "mass_kg = nan: must be in [2, 300]");
  expectRejected(input("male", 30, 1.75, -inf, "default"), "mass_kg = -inf: must be in [2, 300]");
  expectRejected(input("male", 30, 2.0, 30, "default"), "BMI = 7.5: must be in [10, 80]");
  expectRejected(input("male", 30, 1.5, 200, "default"), "BMI = 88.8889: must be in [10, 80]");
  expectRejected(input("male", 3, 1.0, 15, "default"), "age_years = 3: must be in [4, 90]");
  expectRejected(input("male", 91, 1.7, 70, "default"), "age_years = 91: must be in [4, 90]");
  expectRejected(input("male", nan, 1.7, 70, "default"), "age_years = nan: must be in [4, 90]");
  expectRejected(input("female", 19, 1.6, 55, "children"), "age_years = 19: must be in [4, 18]");
  expectRejected(input("female", 17, 1.6, 55, "korean"), "age_years = 17: must be in [18, 65]");
  expectRejected(input("male", 66, 1.7, 70, "de_leva"), "age_years = 66: must be in [18, 65]");
  expectRejected(input("male", 60, 1.7, 70, "elderly"), "age_years = 60: must be in [65, 90]");
  EXPECT_THROW(populationAgeRange("nobody"), std::invalid_argument);
  EXPECT_THROW(populationMassFractions("default", "x", 30), std::invalid_argument);
}
