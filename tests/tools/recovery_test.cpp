// The recovery scorer on recordings with known error profiles: the time a
// vehicle is back to stay, the hold window, "never" when the run ends
// first, a burst of contacts as one episode, and a run without contacts.

#include "sblimp/report/recovery.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "sblimp/record/record_db.h"
#include "sblimp/report/report.h"
#include "synthetic_recording.h"

namespace sblimp::report {
namespace {

namespace fs = std::filesystem;
using sblimp::testing::SyntheticRecording;
constexpr double kTol = 1e-9;

std::string TempFile(const char* name) {
  return ::testing::TempDir() + "/sblimp_recovery_" + name + "_" + std::to_string(::getpid()) +
         ".sqlite";
}

// Off by `far` m from `out_s` to `in_s`, 0.01 m otherwise.
auto Bump(double out_s, double in_s, double far = 0.3) {
  return [=](double t) { return t >= out_s - 1e-9 && t < in_s - 1e-9 ? far : 0.01; };
}

TEST(Recovery, FoundAtTheFirstSampleBackThatStays) {
  const std::string path = TempFile("found");
  {
    SyntheticRecording r(path);
    r.Fly(1, 30.0, [](double t) {
      if (t < 10.0 - 1e-9) return 0.01;
      if (t < 12.0 - 1e-9) return 0.3 - 0.1 * (t - 10.0);  // thrown 0.3 m off, coming back
      return 0.02;
    });
    r.Contact(1, 10.0, sblimp_BODY_KIND_OBSTACLE, 2, 0.0125, 0.21);
  }
  const record::RecordDb db(path);
  const VehicleRecovery rec = ScoreRecovery(db, 1, RecoveryOptions{});
  EXPECT_TRUE(rec.has_contact_table);
  ASSERT_EQ(rec.contacts.size(), 1u);
  const ContactRecord& c = rec.contacts[0];
  EXPECT_NEAR(c.t_s, 10.0, kTol);
  EXPECT_EQ(c.other_kind, "obstacle");
  EXPECT_EQ(c.other_id, 2);
  EXPECT_EQ(c.impulse_Ns, 0.0125);
  EXPECT_EQ(c.normal_speed_mps, 0.21);
  EXPECT_EQ(c.episode, 1);
  ASSERT_EQ(rec.episodes.size(), 1u);
  const RecoveryEpisode& e = rec.episodes[0];
  EXPECT_TRUE(e.recovered);
  EXPECT_NEAR(e.recovered_at_s, 12.0, kTol);  // 0.1 m at 11.99 s, 0.02 m from 12.00 s
  EXPECT_NEAR(e.recovery_s, 2.0, kTol);
  EXPECT_NEAR(e.max_excursion_m, 0.3, kTol);
  EXPECT_NEAR(e.max_excursion_at_s, 10.0, kTol);
  EXPECT_NEAR(e.window_end_s, 17.0, kTol);
  EXPECT_TRUE(e.unrecovered_why.empty());

  // Through ScoreRecording: the vehicle's score carries it, the table and
  // summary.json show it.
  const RunScore run = ScoreRecording(db, ScoreOptions{});
  ASSERT_EQ(run.vehicles.size(), 1u);
  EXPECT_EQ(run.vehicles[0].recovery.episodes.size(), 1u);
  const std::string table = SummaryTable(run);
  EXPECT_NE(table.find("contacts (ContactEvent):"), std::string::npos) << table;
  EXPECT_NE(table.find("obstacle 2"), std::string::npos) << table;
  EXPECT_NE(table.find("12.00"), std::string::npos) << table;
  const std::string json = SummaryJson(run);
  for (const char* field :
       {"\"recovery\": {\"tolerance_m\": 0.05, \"hold_s\": 5", "\"other_kind\": \"obstacle\"",
        "\"impulse_Ns\": 0.0125", "\"normal_speed_mps\": 0.21", "\"recovered\": true",
        "\"recovered_at_s\": 12", "\"recovery_s\": 2", "\"max_excursion_m\": 0.3", "\"why_not\": null"})
    EXPECT_NE(json.find(field), std::string::npos) << field << "\n" << json;

  // A looser tolerance: back as soon as the error is under 0.15 m (11.5 s).
  RecoveryOptions loose;
  loose.tolerance_m = 0.15;
  EXPECT_NEAR(ScoreRecovery(db, 1, loose).episodes[0].recovered_at_s, 11.5, 1e-6);
  fs::remove(path);
}

TEST(Recovery, TheHoldWindowIsEnforced) {
  const std::string path = TempFile("hold");
  {
    SyntheticRecording r(path);
    // Out 5..8 s, back 8..10 s (2 s: shorter than the hold), out 10..11 s,
    // back from 11 s on.
    r.Fly(1, 30.0, [](double t) {
      if (t >= 5.0 - 1e-9 && t < 8.0 - 1e-9) return 0.4;
      if (t >= 10.0 - 1e-9 && t < 11.0 - 1e-9) return 0.2;
      return 0.01;
    });
    r.Contact(1, 5.0, sblimp_BODY_KIND_GROUND, 0);
  }
  const record::RecordDb db(path);
  const RecoveryEpisode e = ScoreRecovery(db, 1, RecoveryOptions{}).episodes.at(0);
  EXPECT_TRUE(e.recovered);
  EXPECT_NEAR(e.recovered_at_s, 11.0, kTol);  // not 8 s: it left again at 10 s
  EXPECT_NEAR(e.recovery_s, 6.0, kTol);
  EXPECT_NEAR(e.max_excursion_m, 0.4, kTol);
  RecoveryOptions short_hold;
  short_hold.hold_s = 1.5;
  EXPECT_NEAR(ScoreRecovery(db, 1, short_hold).episodes.at(0).recovered_at_s, 8.0, kTol);
  RecoveryOptions exact;  // exactly the 2 s it stayed: enough
  exact.hold_s = 1.99;
  EXPECT_NEAR(ScoreRecovery(db, 1, exact).episodes.at(0).recovered_at_s, 8.0, kTol);
  fs::remove(path);
}

TEST(Recovery, NeverWhenTheRunEndsFirstOrTheVehicleNeverGetsBack) {
  const std::string path = TempFile("never");
  {
    SyntheticRecording r(path);
    r.Fly(1, 20.0, Bump(10.0, 17.0));  // back at 17 s: 3 s before the end, hold 5 s
    r.Contact(1, 10.0, sblimp_BODY_KIND_VEHICLE, 2);
    r.Fly(2, 20.0, Bump(10.0, 99.0));  // never back
    r.Contact(2, 10.0, sblimp_BODY_KIND_VEHICLE, 1, 0.002, 0.2, true);  // as sblimp-sim sends it
  }
  const record::RecordDb db(path);
  const RecoveryEpisode ended = ScoreRecovery(db, 1, RecoveryOptions{}).episodes.at(0);
  EXPECT_FALSE(ended.recovered);
  EXPECT_TRUE(std::isnan(ended.recovered_at_s));
  EXPECT_TRUE(std::isnan(ended.recovery_s));
  EXPECT_NE(ended.unrecovered_why.find("back within 0.05 m at 17.00 s, but the run ended 3.00 s later"),
            std::string::npos)
      << ended.unrecovered_why;
  EXPECT_NEAR(ended.window_end_s, 20.0, kTol);
  const RecoveryEpisode lost = ScoreRecovery(db, 2, RecoveryOptions{}).episodes.at(0);
  EXPECT_FALSE(lost.recovered);
  EXPECT_NE(lost.unrecovered_why.find("never back within 0.05 m before the run ended at 20.00 s"),
            std::string::npos)
      << lost.unrecovered_why;
  EXPECT_NEAR(lost.max_excursion_m, 0.3, kTol);
  const VehicleRecovery two = ScoreRecovery(db, 2, RecoveryOptions{});
  EXPECT_EQ(two.contacts.at(0).other_kind, "vehicle");
  EXPECT_EQ(two.contacts.at(0).other_id, 1);  // the other, not itself, whichever side it is
  EXPECT_EQ(ScoreRecovery(db, 1, RecoveryOptions{}).contacts.at(0).other_id, 2);

  const RunScore run = ScoreRecording(db, ScoreOptions{});
  const std::string json = SummaryJson(run);
  EXPECT_NE(json.find("\"recovered\": false, \"recovered_at_s\": null, \"recovery_s\": null"),
            std::string::npos)
      << json;
  EXPECT_NE(SummaryTable(run).find("never: never back within"), std::string::npos);
  fs::remove(path);
}

TEST(Recovery, ABurstOfContactsIsOneEpisodeMeasuredFromItsFirst) {
  const std::string path = TempFile("burst");
  {
    SyntheticRecording r(path);
    r.Fly(1, 40.0, [](double t) {
      if (t >= 10.0 - 1e-9 && t < 11.0 - 1e-9) return 0.25;
      if (t >= 25.0 - 1e-9 && t < 26.0 - 1e-9) return 0.15;
      return 0.01;
    });
    // A bounce: three events within half a second, the frame hit twice.
    r.Contact(1, 10.0, sblimp_BODY_KIND_OBSTACLE, 0);
    r.Contact(1, 10.2, sblimp_BODY_KIND_OBSTACLE, 0);
    r.Contact(1, 10.45, sblimp_BODY_KIND_OBSTACLE, 1);
    // A touch during the hold (back at 11 s, hold until 16 s): it joins the
    // episode, and recovery is searched again after it.
    r.Contact(1, 13.0, sblimp_BODY_KIND_OBSTACLE, 1);
    // Long after the first recovered (13 s + 5 s hold): a second episode.
    r.Contact(1, 25.0, sblimp_BODY_KIND_GROUND, 0);
  }
  const record::RecordDb db(path);
  const VehicleRecovery rec = ScoreRecovery(db, 1, RecoveryOptions{});
  ASSERT_EQ(rec.contacts.size(), 5u);
  ASSERT_EQ(rec.episodes.size(), 2u);
  for (int k : {0, 1, 2, 3}) EXPECT_EQ(rec.contacts[static_cast<std::size_t>(k)].episode, 1);
  EXPECT_EQ(rec.contacts[4].episode, 2);
  const RecoveryEpisode& first = rec.episodes[0];
  EXPECT_EQ(first.contacts, 4);
  EXPECT_NEAR(first.first_contact_s, 10.0, kTol);
  EXPECT_NEAR(first.last_contact_s, 13.0, kTol);
  EXPECT_TRUE(first.recovered);
  EXPECT_NEAR(first.recovered_at_s, 13.0, kTol);  // within tolerance at its last contact, and stays
  EXPECT_NEAR(first.recovery_s, 3.0, kTol);
  EXPECT_NEAR(first.max_excursion_m, 0.25, kTol);
  const RecoveryEpisode& second = rec.episodes[1];
  EXPECT_EQ(second.contacts, 1);
  EXPECT_NEAR(second.recovered_at_s, 26.0, kTol);
  EXPECT_NEAR(second.recovery_s, 1.0, kTol);
  EXPECT_NEAR(second.max_excursion_m, 0.15, kTol);
  EXPECT_EQ(rec.contacts[4].other_kind, "ground");
  fs::remove(path);
}

TEST(Recovery, AnEpisodeThatNeverRecoversTakesEveryLaterContact) {
  std::vector<ContactRecord> contacts(3);
  contacts[0].t_s = 1.0;
  contacts[1].t_s = 20.0;
  contacts[2].t_s = 40.0;
  std::vector<ErrorSample> errors;
  for (int k = 0; k <= 500; ++k) errors.push_back({k * 0.1, k < 10 ? 0.0 : 1.0});
  const auto episodes = GroupAndRecover(&contacts, errors, RecoveryOptions{});
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].contacts, 3);
  EXPECT_FALSE(episodes[0].recovered);
  EXPECT_EQ(contacts[2].episode, 1);
}

TEST(Recovery, ARunWithoutContactsHasNoEpisodes) {
  const std::string path = TempFile("none");
  {
    SyntheticRecording r(path);
    r.Fly(1, 10.0, Bump(3.0, 4.0));  // off its reference, but nothing hit
  }
  const record::RecordDb db(path);
  const VehicleRecovery rec = ScoreRecovery(db, 1, RecoveryOptions{});
  EXPECT_TRUE(rec.has_contact_table);
  EXPECT_TRUE(rec.contacts.empty());
  EXPECT_TRUE(rec.episodes.empty());
  EXPECT_EQ(rec.samples, 1001);
  const RunScore run = ScoreRecording(db, ScoreOptions{});
  EXPECT_EQ(SummaryTable(run).find("recovery ("), std::string::npos);
  EXPECT_NE(SummaryJson(run).find("\"contact_events\": [], \"episodes\": []"), std::string::npos);
  fs::remove(path);
}

TEST(Recovery, AContactWithoutReferenceIsSaidNotScored) {
  const std::string path = TempFile("noref");
  {
    SyntheticRecording r(path);
    r.Contact(3, 1.0, sblimp_BODY_KIND_GROUND, 0);  // a vehicle with contacts only
  }
  const record::RecordDb db(path);
  const RecoveryEpisode e = ScoreRecovery(db, 3, RecoveryOptions{}).episodes.at(0);
  EXPECT_FALSE(e.recovered);
  EXPECT_TRUE(std::isnan(e.max_excursion_m));
  EXPECT_NE(e.unrecovered_why.find("no joined truth and reference sample"), std::string::npos);
  fs::remove(path);
}

TEST(Recovery, OptionsOutOfRangeAreRefused) {
  EXPECT_EQ(ValidateRecoveryOptions(RecoveryOptions{}), "");
  for (const auto& [tolerance, hold, what] :
       {std::tuple{0.0, 5.0, "tolerance_m = 0 is outside [0.0001, 10] m"},
        std::tuple{std::nan(""), 5.0, "tolerance_m = nan"},
        std::tuple{11.0, 5.0, "tolerance_m = 11"},
        std::tuple{0.05, -1.0, "hold_s = -1 is outside [0, 3600] s"},
        std::tuple{0.05, 4000.0, "hold_s = 4000"}}) {
    RecoveryOptions o;
    o.tolerance_m = tolerance;
    o.hold_s = hold;
    EXPECT_NE(ValidateRecoveryOptions(o).find(what), std::string::npos) << ValidateRecoveryOptions(o);
    ScoreOptions s;
    s.recovery = o;
    const std::string path = TempFile("bad");
    { SyntheticRecording r(path); }
    const record::RecordDb db(path);
    EXPECT_THROW(ScoreRecording(db, s), ReportError);
    EXPECT_THROW(ScoreRecovery(db, 1, o), ReportError);
    fs::remove(path);
  }
}

}  // namespace
}  // namespace sblimp::report
