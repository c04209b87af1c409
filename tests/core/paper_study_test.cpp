// The paper's simulation claims (docs/model.md, 'Claims to reproduce') held
// against its three studies, flown in full as sblimp-sweep flies them.
// Labelled "paper", not "unit": they fly 35 million steps, too many for
// the sanitizer build; the engine they rely on is unit-tested in
// planar_sweep_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sblimp/core/planar_sweep.h"

namespace sblimp::core {
namespace {

struct Study {
  std::vector<double> values;
  std::vector<SweepPoint> points;
  std::vector<RunMetrics> runs;
  SweepFindings findings;
};

Study Fly(const std::string& preset_name, const PlanarParams& vehicle = ReproductionSet()) {
  const Preset* preset = FindPreset(preset_name);
  EXPECT_NE(preset, nullptr);
  Study s;
  s.values = Values(preset->range);
  const auto* swept = FindParam(SweepParamTable(), preset->range.param);
  for (double v : s.values) {
    SweepPoint p;
    p.vehicle = vehicle;
    preset->base(&p);
    swept->ref(p) = v;
    s.points.push_back(p);
  }
  s.runs.resize(s.points.size());
  EXPECT_TRUE(FlyCircles(s.points.data(), s.points.size(), s.runs.data()));
  s.findings = Summarize(s.values, s.points, s.runs);
  return s;
}

// ------------------------------------------------------------ L_b study ---

TEST(PaperLbStudy, VelocityErrorStaysBelowOneCentimetrePerSecond) {
  const Study s = Fly("lb");
  ASSERT_EQ(s.values.size(), 100u);
  for (std::size_t i = 0; i < s.runs.size(); ++i)
    EXPECT_LT(s.runs[i].max_velocity_error_mps, 0.01) << "L_b = " << s.values[i];
}

TEST(PaperLbStudy, PitchFallsWithLbAndStaysBelowTwoHundredthsOfADegreeFromPointThree) {
  const Study s = Fly("lb");
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    if (s.values[i] >= 0.3) {
      EXPECT_LT(s.runs[i].max_pitch_deg, 0.02) << "L_b = " << s.values[i];
    }
    if (i > 0) {
      EXPECT_LT(s.runs[i].max_pitch_deg, s.runs[i - 1].max_pitch_deg) << "L_b = " << s.values[i];
      EXPECT_LT(s.runs[i].mean_pitch_deg, s.runs[i - 1].mean_pitch_deg) << "L_b = " << s.values[i];
    }
  }
  EXPECT_FALSE(s.findings.first_saturation_value) << "the L_b study never saturates";
}

TEST(PaperLbStudy, TheVehicleCutPitchesJustAboveThePapersFigureAtPointThree) {
  // docs/model.md: c = 0.056 m for the cut, max pitch ~0.022 deg at L_b = 0.3 m
  // (the paper says below 0.02). Reported, not tuned away.
  const Study s = Fly("lb", VehicleCutSet());
  const auto at = std::find(s.values.begin(), s.values.end(), 0.3) - s.values.begin();
  ASSERT_LT(static_cast<std::size_t>(at), s.values.size());
  EXPECT_NEAR(s.runs[at].max_pitch_deg, 0.022, 0.001);
  EXPECT_GT(s.runs[at].max_pitch_deg, 0.02);
}

// ----------------------------------------------------------- mass study ---

TEST(PaperMassStudy, HeightIsLostAtTheAnalyticBoundsWithinOneStep) {
  const Study s = Fly("mass");
  const PlanarParams p = ReproductionSet();
  const double g = p.body.gravity_mps2, f_b = p.buoyancy.f_b_N;
  const double low = f_b / g;
  const double high = (f_b + 2 * p.rotor_limits.u_max_N * std::cos(p.geometry.eta_deg * kDegToRad)) / g;
  ASSERT_TRUE(s.findings.height_held_from && s.findings.height_held_to);
  const double step = FindPreset("mass")->range.step;
  EXPECT_GE(*s.findings.height_held_from, low);
  EXPECT_LT(*s.findings.height_held_from - low, step + 1e-12);
  EXPECT_LE(*s.findings.height_held_to, high);
  EXPECT_LT(high - *s.findings.height_held_to, step + 1e-12);
  // Outside the bounds height is lost at both ends, and the rotors saturate.
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    if (s.values[i] < low || s.values[i] > high) {
      EXPECT_GT(std::abs(s.runs[i].height_change_m), 1.0) << "m = " << s.values[i];
      EXPECT_TRUE(s.runs[i].saturated) << "m = " << s.values[i];
    }
  }
}

TEST(PaperMassStudy, UnsaturatedErrorsStayNearZeroWhileOnlyRotorForceGrows) {
  const Study s = Fly("mass");
  const RunMetrics* previous = nullptr;
  int unsaturated = 0;
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    const RunMetrics& r = s.runs[i];
    if (r.saturated) continue;
    ++unsaturated;
    EXPECT_LT(r.max_velocity_error_mps, 0.01) << "m = " << s.values[i];
    EXPECT_LT(r.max_pitch_deg, 0.02) << "m = " << s.values[i];
    if (previous) {
      EXPECT_GT(r.max_rotor_demand_N, previous->max_rotor_demand_N) << "m = " << s.values[i];
      EXPECT_NEAR(r.max_velocity_error_mps, previous->max_velocity_error_mps, 1e-3);
    }
    previous = &r;
  }
  EXPECT_GE(unsaturated, 20);
}

// ---------------------------------------------------------- speed study ---

TEST(PaperSpeedStudy, ErrorsGrowWithSpeedUntilTheRotorsSaturate) {
  const Study s = Fly("speed");
  ASSERT_EQ(s.values.size(), 200u);
  ASSERT_TRUE(s.findings.first_saturation_value);
  for (std::size_t i = 1; i < s.runs.size(); ++i) {
    if (s.values[i] > *s.findings.first_saturation_value) break;
    EXPECT_GT(s.runs[i].max_velocity_error_mps, s.runs[i - 1].max_velocity_error_mps)
        << "v = " << s.values[i];
    EXPECT_GT(s.runs[i].mean_velocity_error_mps, s.runs[i - 1].mean_velocity_error_mps)
        << "v = " << s.values[i];
  }
}

TEST(PaperSpeedStudy, FirstSaturationFallsBetweenPointFiveFiveAndPointSeven) {
  const Study s = Fly("speed");
  ASSERT_TRUE(s.findings.first_saturation_value);
  EXPECT_GE(*s.findings.first_saturation_value, 0.55);
  EXPECT_LE(*s.findings.first_saturation_value, 0.70);
}

TEST(PaperSpeedStudy, TrackingIsLostByPointNine) {
  const Study s = Fly("speed");
  ASSERT_TRUE(s.findings.tracking_lost_value);
  EXPECT_LE(*s.findings.tracking_lost_value, 0.9);
  EXPECT_GT(*s.findings.tracking_lost_value, *s.findings.first_saturation_value);
}

}  // namespace
}  // namespace sblimp::core
