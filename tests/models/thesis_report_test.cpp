// The main job against the thesis: steady states against the closed-form statics, first
// amplitudes and the translation amplitudes against Dymola's tables.
#include "models/thesis_report.hpp"

#include <gtest/gtest.h>

namespace flexframe {
namespace {

const ThesisReport& report() {
  static const ThesisReport r = run_thesis("");  // no files
  return r;
}

TEST(ThesisReport, SteadyStatesAreTheLinearStaticSolution) {
  int checked = 0;
  for (const ThesisRow& r : report().rows) {
    if (r.closed_form == 0.0) continue;
    // the transient has decayed below 1e-6 by t = 1 s; the closed forms are exact
    EXPECT_NEAR(r.flexframe / r.closed_form, 1.0, 1e-5) << r.table << " " << r.quantity;
    ++checked;
  }
  EXPECT_EQ(checked, 6 + 4 + 6);  // table 4, table 5, reactions
}

TEST(ThesisReport, DampingCalibrationReproducesDymolasFirstAmplitude) {
  int checked = 0;
  for (const ThesisRow& r : report().rows) {
    if (r.table == "4 first amplitude" && r.quantity == "translation y") {
      EXPECT_NEAR(r.flexframe / r.dymola, 1.0, 1e-4);  // calibrated at rtol 1e-9, run at 1e-7
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1);  // the row exists: a renamed row must not pass by comparing nothing
}

TEST(ThesisReport, HasEveryRowOfTablesFourToSixAndTheReactions) {
  // 6 + 6 (table 4), 4 + 4 (table 5), 3 (table 6), 6 (reactions)
  EXPECT_EQ(report().rows.size(), 29u);
}

TEST(ThesisReport, FirstAmplitudesAndTranslationAmplitudesWithinThreePercentOfDymola) {
  int checked = 0;
  for (const ThesisRow& r : report().rows) {
    if (r.table.find("first amplitude") == std::string::npos && r.table[0] != '6') continue;
    // predictions of one calibrated damping setting: the thesis's own Dymola and Abaqus runs
    // differ by up to 1 % from each other, the damping model accounts for the rest
    EXPECT_NEAR(r.flexframe / r.dymola, 1.0, 0.03) << r.table << " " << r.quantity;
    ++checked;
  }
  EXPECT_EQ(checked, 6 + 4 + 3);
}

}  // namespace
}  // namespace flexframe
