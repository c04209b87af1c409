// The swarm file's expectations checked against a scored recording: each
// key measured, pass and fail; a check that cannot be measured fails;
// a failure is a reason of the verdict; launch.json carries them; the
// JUnit XML parses (python3's xml.etree) and says the same.

#include "sblimp/report/expectations.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>

#include "sblimp/record/record_db.h"
#include "sblimp/report/report.h"
#include "synthetic_recording.h"

namespace sblimp::report {
namespace {

namespace fs = std::filesystem;
using sblimp::testing::SyntheticRecording;

std::string TempDir(const char* name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("sblimp_expect_" + std::string(name) + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Three vehicles, 30 s: 1 hits a pillar at 10 s and is back at 12 s to
// stay; 2 hits the ground at 20 s and is still off at the end; 3 never
// touches anything. Every one tracks within 0.01 m otherwise.
void MakeRun(const std::string& path) {
  SyntheticRecording r(path);
  r.Fly(1, 30.0, [](double t) { return t >= 10.0 - 1e-9 && t < 12.0 - 1e-9 ? 0.4 : 0.01; });
  r.Contact(1, 10.0, sblimp_BODY_KIND_OBSTACLE, 4);
  r.Contact(1, 10.3, sblimp_BODY_KIND_OBSTACLE, 4);
  r.Fly(2, 30.0, [](double t) { return t >= 20.0 - 1e-9 ? 0.5 : 0.01; });
  r.Contact(2, 20.0, sblimp_BODY_KIND_GROUND, 0);
  r.Fly(3, 30.0, [](double) { return 0.01; });
}

struct Scored {
  std::string dir;
  RunScore score;
};

Scored Judge(const char* name, const std::vector<VehicleExpectations>& expect) {
  Scored s;
  s.dir = TempDir(name);
  const std::string path = s.dir + "/recording.sqlite";
  MakeRun(path);
  const record::RecordDb db(path);
  s.score = ScoreRecording(db, ScoreOptions{});
  SimSummary sim;  // the world finished its run: only the expectations judge
  sim.mode = "lockstep";
  sim.sim_time_s = 30.0;
  s.score.sim = sim;
  LaunchRecord launch;
  launch.swarm = "bumpers";
  launch.expectations = expect;
  s.score.launch = launch;
  JudgeRun(db, &s.score);
  return s;
}

const ExpectationResult& Find(const RunScore& s, std::uint16_t vehicle, const std::string& key) {
  for (const ExpectationResult& r : s.expectations)
    if (r.vehicle == vehicle && r.key == key) return r;
  static const ExpectationResult kNone;
  ADD_FAILURE() << "no result for vehicle " << vehicle << " " << key;
  return kNone;
}

VehicleExpectations Passing() {
  VehicleExpectations e;
  e.vehicle = 1;
  e.recovered_within_s = 30;
  e.max_excursion_m = 0.6;
  e.contacts_min = 1;
  e.contacts_max = 2;
  e.mean_error_m = 0.05;
  return e;
}

TEST(Expectations, MetExpectationsPassAndTheVerdictStaysClean) {
  const Scored s = Judge("pass", {Passing()});
  ASSERT_EQ(s.score.expectations.size(), 5u);
  for (const ExpectationResult& r : s.score.expectations) EXPECT_TRUE(r.passed) << r.Line() << " " << r.why;
  EXPECT_EQ(Find(s.score, 1, "recovered_within_s").measured, "2.00 s");  // from the first of the burst
  EXPECT_EQ(Find(s.score, 1, "max_excursion_m").measured, "0.4000 m");
  EXPECT_EQ(Find(s.score, 1, "contacts_min").measured, "2");
  EXPECT_TRUE(s.score.verdict.clean) << s.score.verdict.Line();
  const std::string table = SummaryTable(s.score);
  EXPECT_NE(table.find("expectations (swarm file): 5 of 5 met"), std::string::npos) << table;
  EXPECT_NE(table.find("  vehicle 1      recovered_within_s  <= 30 s        measured 2.00 s            pass"),
            std::string::npos)
      << table;
  fs::remove_all(s.dir);
}

TEST(Expectations, AFailedExpectationIsAReasonOfTheVerdict) {
  VehicleExpectations two;
  two.vehicle = 2;
  two.recovered_within_s = 30;
  two.max_excursion_m = 0.3;
  two.contacts_max = 0;
  VehicleExpectations one = Passing();
  one.recovered_within_s = 1.5;  // it took 2 s
  one.mean_error_m = 0.001;
  const Scored s = Judge("fail", {one, two});
  EXPECT_FALSE(s.score.verdict.clean);
  const std::string line = s.score.verdict.Line();
  for (const char* reason :
       {"expectation failed: vehicle 1 recovered_within_s 1.5 s: recovered after 2.00 s, more than 1.5 s",
        "expectation failed: vehicle 1 mean_error_m 0.001 m: mean position error",
        "expectation failed: vehicle 2 recovered_within_s 30 s: never recovered: episode 1 of 1 (first "
        "contact at 20.00 s): never back within 0.05 m before the run ended at 30.00 s",
        "expectation failed: vehicle 2 max_excursion_m 0.3 m: 0.5000 m off its reference at 20.00 s",
        "expectation failed: vehicle 2 contacts_max 0: 1 ContactEvent row, more than 0"})
    EXPECT_NE(line.find(reason), std::string::npos) << reason << "\n" << line;
  EXPECT_EQ(s.score.verdict.reasons.size(), 5u) << line;
  EXPECT_EQ(Find(s.score, 2, "recovered_within_s").measured, "never recovered");
  const std::string table = SummaryTable(s.score);
  EXPECT_NE(table.find("expectations (swarm file): 3 of 8 met"), std::string::npos) << table;
  EXPECT_NE(table.find("FAIL"), std::string::npos) << table;
  const std::string json = SummaryJson(s.score);
  EXPECT_NE(json.find("{\"vehicle\": 2, \"key\": \"recovered_within_s\", \"expected\": \"30 s\", "
                      "\"measured\": \"never recovered\", \"passed\": false"),
            std::string::npos)
      << json;
  fs::remove_all(s.dir);
}

TEST(Expectations, WhatCannotBeMeasuredFailsAndSaysWhy) {
  VehicleExpectations quiet;  // vehicle 3 had no contact
  quiet.vehicle = 3;
  quiet.recovered_within_s = 30;
  quiet.max_excursion_m = 1;
  quiet.contacts_min = 0;  // met: none were asked for
  VehicleExpectations absent;
  absent.vehicle = 9;  // not in the recording
  absent.contacts_max = 10;
  absent.mean_error_m = 1;
  const Scored s = Judge("unmeasured", {quiet, absent});
  EXPECT_FALSE(Find(s.score, 3, "recovered_within_s").passed);
  EXPECT_EQ(Find(s.score, 3, "recovered_within_s").why,
            "it had no contact to recover from (0 ContactEvent rows)");
  EXPECT_FALSE(Find(s.score, 3, "max_excursion_m").passed);
  EXPECT_TRUE(Find(s.score, 3, "contacts_min").passed);
  EXPECT_EQ(Find(s.score, 9, "contacts_max").why, "vehicle 9 is not in the recording");
  EXPECT_EQ(Find(s.score, 9, "contacts_max").measured, "-");
  EXPECT_EQ(Find(s.score, 9, "mean_error_m").why, "vehicle 9 is not in the recording");
  EXPECT_EQ(s.score.verdict.reasons.size(), 4u) << s.score.verdict.Line();

  // A recording without the ContactEvent table: contact checks fail.
  RunScore score = s.score;
  for (VehicleScore& v : score.vehicles) v.recovery.has_contact_table = false;
  VehicleExpectations counted;
  counted.vehicle = 3;
  counted.contacts_max = 5;
  const auto results = CheckExpectations(score, {counted});
  ASSERT_EQ(results.size(), 1u);
  EXPECT_FALSE(results[0].passed);
  EXPECT_EQ(results[0].why, "the recording has no ContactEvent table");

  // Nothing after settle to average: mean_error_m cannot pass.
  for (VehicleScore& v : score.vehicles) v.samples = 0;
  VehicleExpectations tracked;
  tracked.vehicle = 1;
  tracked.mean_error_m = 1;
  EXPECT_FALSE(CheckExpectations(score, {tracked}).at(0).passed);
  fs::remove_all(s.dir);
}

TEST(Expectations, LaunchJsonCarriesThemAndTheSwarmName) {
  LaunchRecord launch;
  launch.swarm = "bumpers";
  VehicleExpectations e = Passing();
  e.tolerance_m = 0.1;
  e.hold_s = 2;
  VehicleExpectations bare;
  bare.vehicle = 4;
  bare.contacts_max = 3;
  launch.expectations = {e, bare};
  const std::string dir = TempDir("launch_json");
  { std::ofstream(dir + "/launch.json") << LaunchJson(launch); }
  const LaunchRecord back = ReadLaunchRecord(dir + "/launch.json");
  EXPECT_EQ(back.swarm, "bumpers");
  ASSERT_EQ(back.expectations.size(), 2u);
  const VehicleExpectations& a = back.expectations[0];
  EXPECT_EQ(a.vehicle, 1);
  EXPECT_EQ(a.recovered_within_s, 30.0);
  EXPECT_EQ(a.max_excursion_m, 0.6);
  EXPECT_EQ(a.contacts_min, 1);
  EXPECT_EQ(a.contacts_max, 2);
  EXPECT_EQ(a.mean_error_m, 0.05);
  EXPECT_EQ(a.tolerance_m, 0.1);
  EXPECT_EQ(a.hold_s, 2.0);
  const VehicleExpectations& b = back.expectations[1];
  EXPECT_EQ(b.vehicle, 4);
  EXPECT_FALSE(b.recovered_within_s.has_value());
  EXPECT_FALSE(b.tolerance_m.has_value());
  EXPECT_EQ(b.contacts_max, 3);
  fs::remove_all(dir);
}

TEST(Xml, EscapesWhatXmlCannotCarryAsIs) {
  EXPECT_EQ(XmlEscaped("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(XmlEscaped("line\nnext\ttab\x01"), "line&#10;next&#9;tab?");
  EXPECT_EQ(XmlEscaped("0.05 m"), "0.05 m");
}

// python3's xml.etree, as CI reads it: one line per testcase.
std::string ParsedJUnit(const std::string& xml_path) {
  const std::string out = xml_path + ".parsed";
  const std::string cmd = "python3 '" SBLIMP_JUNIT_CHECK "' '" + xml_path + "' > '" + out + "' 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadAll(out);
  return ReadAll(out);
}

bool HavePython() { return std::system("python3 -c 'import xml.etree.ElementTree' > /dev/null 2>&1") == 0; }

TEST(JUnit, APassingRunHasAPassingVerdictAndOneTestcasePerExpectation) {
  if (!HavePython()) GTEST_SKIP() << "python3 is not installed";
  Scored s = Judge("junit_pass", {Passing()});
  SimSummary sim;
  sim.mode = "lockstep";
  sim.world = "pillars & <frames>";  // escaped in a property
  sim.wall_time_s = 12.5;
  sim.sim_time_s = 30;
  s.score.sim = sim;
  const std::string xml = s.dir + "/junit.xml";
  { std::ofstream(xml) << JUnitXml(s.score, "bumpers"); }
  const std::string parsed = ParsedJUnit(xml);
  EXPECT_EQ(parsed,
            "suite sblimp.bumpers tests=6 failures=0\n"
            "sblimp.bumpers verdict PASS\n"
            "sblimp.bumpers.vehicle1 recovered_within_s PASS\n"
            "sblimp.bumpers.vehicle1 max_excursion_m PASS\n"
            "sblimp.bumpers.vehicle1 contacts_min PASS\n"
            "sblimp.bumpers.vehicle1 contacts_max PASS\n"
            "sblimp.bumpers.vehicle1 mean_error_m PASS\n");
  const std::string text = ReadAll(xml);
  EXPECT_NE(text.find("time=\"12.500\""), std::string::npos) << text;
  EXPECT_NE(text.find("value=\"pillars &amp; &lt;frames&gt;\""), std::string::npos) << text;
  fs::remove_all(s.dir);
}

TEST(JUnit, AFailingRunFailsItsVerdictAndTheExpectationsThatFailed) {
  if (!HavePython()) GTEST_SKIP() << "python3 is not installed";
  VehicleExpectations two;
  two.vehicle = 2;
  two.recovered_within_s = 30;
  two.contacts_min = 1;
  const Scored s = Judge("junit_fail", {two});
  const std::string xml = s.dir + "/junit.xml";
  { std::ofstream(xml) << JUnitXml(s.score, "bumpers"); }
  const std::string parsed = ParsedJUnit(xml);
  EXPECT_NE(parsed.find("suite sblimp.bumpers tests=3 failures=2\n"), std::string::npos) << parsed;
  EXPECT_NE(parsed.find("sblimp.bumpers verdict FAIL: verdict: FAILED: expectation failed: vehicle 2 "
                        "recovered_within_s 30 s: never recovered"),
            std::string::npos)
      << parsed;
  EXPECT_NE(parsed.find("sblimp.bumpers.vehicle2 recovered_within_s FAIL: measured never recovered, "
                        "expected <= 30 s: never recovered: episode 1 of 1 (first contact at 20.00 s)"),
            std::string::npos)
      << parsed;
  EXPECT_NE(parsed.find("sblimp.bumpers.vehicle2 contacts_min PASS\n"), std::string::npos) << parsed;
  fs::remove_all(s.dir);
}

// sblimp-report on a run folder whose launch.json has expectations: the
// lines printed, exit 3 (failed), summary.json, the JUnit file and an
// episode plot; the swarm file's tolerance used, the command line's winning.
int RunReport(const std::string& args, const std::string& log) {
  const std::string cmd = std::string(SBLIMP_REPORT_PATH) + " " + args + " > '" + log + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ReportCli, ChecksTheExpectationsOfLaunchJsonAndWritesJUnit) {
  const std::string dir = TempDir("cli");
  MakeRun(dir + "/recording.sqlite");
  LaunchRecord launch;
  launch.swarm = "bumpers";
  VehicleExpectations two;
  two.vehicle = 2;
  two.recovered_within_s = 30;
  two.tolerance_m = 0.6;  // 0.5 m off counts as back: recovered at once
  two.hold_s = 2;
  VehicleExpectations one = Passing();
  launch.expectations = {one, two};
  { std::ofstream(dir + "/launch.json") << LaunchJson(launch); }
  { std::ofstream(dir + "/sim_summary.json") << "{\"mode\": \"lockstep\", \"sim_time_s\": 30, \"vehicles\": []}"; }
  const std::string log = dir + "/report.log";
  EXPECT_EQ(RunReport("'" + dir + "' --junit '" + dir + "/junit.xml'", log), 0) << ReadAll(log);
  std::string out = ReadAll(log);
  EXPECT_NE(out.find("expectations (swarm file): 6 of 6 met"), std::string::npos) << out;
  EXPECT_NE(out.find("\nverdict: clean"), std::string::npos) << out;
  EXPECT_NE(ReadAll(dir + "/junit.xml").find("name=\"sblimp.bumpers\""), std::string::npos);
  EXPECT_NE(ReadAll(dir + "/summary.json").find("\"tolerance_m\": 0.6, \"hold_s\": 2"), std::string::npos);

  // The command line's tolerance wins over the swarm file's: 2 fails.
  EXPECT_EQ(RunReport("'" + dir + "' --recovery-tolerance 0.05 --junit '" + dir + "/junit.xml'", log), 3)
      << ReadAll(log);
  out = ReadAll(log);
  EXPECT_NE(out.find("vehicle 2      recovered_within_s  <= 30 s        measured never recovered   FAIL"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("verdict: FAILED: expectation failed: vehicle 2 recovered_within_s 30 s: never recovered"),
            std::string::npos)
      << out;
  const std::string junit = ReadAll(dir + "/junit.xml");
  EXPECT_NE(junit.find("<failure message=\"measured never recovered"), std::string::npos) << junit;
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(dir + "/plots/recovery_v1_1.png"), 1000u);
    EXPECT_GT(fs::file_size(dir + "/plots/recovery_v2_1.png"), 1000u);
  }
  EXPECT_TRUE(fs::exists(dir + "/plots/recovery_v1_1.dat"));
  EXPECT_EQ(RunReport("'" + dir + "' --recovery-tolerance 0", log), 2);
  EXPECT_NE(ReadAll(log).find("tolerance_m = 0 is outside"), std::string::npos) << ReadAll(log);
  EXPECT_EQ(RunReport("'" + dir + "' --recovery-hold -2", log), 2);
  if (std::getenv("SBLIMP_REPORT_KEEP") == nullptr) fs::remove_all(dir);
}

}  // namespace
}  // namespace sblimp::report
