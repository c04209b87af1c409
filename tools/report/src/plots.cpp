// WritePlots: data files and a gnuplot script that run from their own
// folder (relative names), so a run directory can be moved and replotted.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "detail/sql.h"
#include "sblimp/report/report.h"

namespace sblimp::report {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kMaxRowsPerVehicle = 4000;
// Colour-blind-friendly cycle (Okabe-Ito, then Tableau), one per vehicle.
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                    "#56B4E9", "#000000", "#8C564B", "#7F7F7F", "#BCBD22"};
constexpr std::size_t kColourCount = sizeof kColours / sizeof kColours[0];
// More vehicles than this and the key would cover the plot.
constexpr std::size_t kMaxKeyEntries = 24;

std::string DataName(std::uint16_t id) { return "path_v" + std::to_string(id) + ".dat"; }

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw ReportError("cannot write " + path.string());
}

std::string Num(double x) {
  if (std::isnan(x)) return "NaN";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

// One vehicle's samples, the whole run (take-off included), thinned evenly.
// Returns the largest position error written (NaN without any).
double WriteVehicleData(const record::RecordDb& db, std::uint16_t id, std::int64_t origin_ns,
                              const fs::path& path) {
  const auto refs = detail::LoadReferences(db, id);
  const std::int64_t n = db.CountRows("GroundTruth", id);
  const std::int64_t stride = std::max<std::int64_t>(1, (n + kMaxRowsPerVehicle - 1) / kMaxRowsPerVehicle);
  std::ostringstream o;
  o << "# vehicle " << id << ": t_s  truth x y z [m]  reference x y z [m]  |p - p_ref| [m]\n";
  std::int64_t i = 0;
  double max_error = std::nan("");
  db.ForEachGroundTruth(id, [&](const record::GroundTruthRow& g) {
    if (i++ % stride != 0) return true;
    const double nan = std::nan("");
    detail::Reference r;
    r.p_WB = {nan, nan, nan};
    double error = nan;
    if (const auto it = refs.find(g.stamp_ns); it != refs.end()) {
      r = it->second;
      error = std::sqrt((g.p_WB[0] - r.p_WB[0]) * (g.p_WB[0] - r.p_WB[0]) +
                        (g.p_WB[1] - r.p_WB[1]) * (g.p_WB[1] - r.p_WB[1]) +
                        (g.p_WB[2] - r.p_WB[2]) * (g.p_WB[2] - r.p_WB[2]));
    }
    o << Num(static_cast<double>(g.stamp_ns - origin_ns) * 1e-9) << ' ' << Num(g.p_WB[0]) << ' '
      << Num(g.p_WB[1]) << ' ' << Num(g.p_WB[2]) << ' ' << Num(r.p_WB[0]) << ' ' << Num(r.p_WB[1])
      << ' ' << Num(r.p_WB[2]) << ' ' << Num(error) << '\n';
    if (!std::isnan(error) && !(error <= max_error)) max_error = error;
    return true;
  });
  WriteText(path, o.str());
  return max_error;
}

// error_clip_m: the error plot's top when the run before settle would
// otherwise flatten the scored part (NaN: autoscale).
std::string Script(const std::vector<std::uint16_t>& ids, double settle_s, double error_clip_m) {
  std::ostringstream g;
  const bool key = ids.size() <= kMaxKeyEntries;
  g << "# sblimp-report: run `gnuplot plots.gp` in this folder.\n"
    << "set terminal pngcairo size 1000,800 font 'sans,11' noenhanced\n"
    << "set grid\n"
    << (key ? "set key outside right top title 'vehicle'\n" : "unset key\n");

  g << "\nset output 'paths_top_down.png'\n"
    << "set size ratio -1\n"
    << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n"
    << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n"
    << "set title 'Paths from above: truth (solid) against reference (dashed)'\n"
    << "plot ";
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::string c = kColours[k % kColourCount];
    g << (k ? ", \\\n     " : "") << "'" << DataName(ids[k]) << "' using 2:3 with lines lw 2 lc rgb '" << c
      << "' title '" << ids[k] << "', \\\n     '' using 5:6 with lines dt 2 lw 1.5 lc rgb '" << c
      << "' notitle";
  }
  if (key) g << ", \\\n     NaN with lines dt 2 lw 1.5 lc rgb '#555555' title 'reference'";
  g << "\n";

  g << "\nset terminal pngcairo size 1000,560 font 'sans,11' noenhanced\n"
    << "set output 'position_error.png'\n"
    << "set size noratio\nset offsets 0, 0, 0, 0\n"
    << "set xlabel 'time [s]'\nset ylabel 'position error |p - p_ref| [m]'\n"
    << "set title 'Position error over time (scored after the dotted line)"
    << (std::isnan(error_clip_m) ? "" : "; clipped at twice the scored maximum") << "'\n"
    << "set yrange [0:" << (std::isnan(error_clip_m) ? std::string("*") : Num(error_clip_m)) << "]\n"
    << "set arrow 1 from " << Num(settle_s) << ", graph 0 to " << Num(settle_s)
    << ", graph 1 nohead dt 3 lc rgb '#636363'\n"
    << "plot ";
  for (std::size_t k = 0; k < ids.size(); ++k)
    g << (k ? ", \\\n     " : "") << "'" << DataName(ids[k]) << "' using 1:8 with lines lw 1.5 lc rgb '"
      << kColours[k % kColourCount] << "' title '" << ids[k] << "'";
  g << "\n";
  return g.str();
}

// [s] How much of the time before an episode's first contact its plot shows.
constexpr double kEpisodeLead_s = 3.0;
// [plots] At most this many episode plots per report: a swarm that bumps
// all run long would otherwise bury the folder (summary.json has them all).
constexpr std::size_t kMaxEpisodePlots = 100;
// [arrows] Contacts marked per episode plot.
constexpr std::size_t kMaxContactMarks = 30;

std::string EpisodeName(std::uint16_t id, std::size_t k) {
  return "recovery_v" + std::to_string(id) + "_" + std::to_string(k);
}

// One episode's error data, from kEpisodeLead_s before its first contact
// to its window's end, thinned evenly to kMaxRowsPerVehicle rows.
void WriteEpisodeData(const std::vector<ErrorSample>& errors, const RecoveryEpisode& e,
                      const fs::path& path) {
  const double from = e.first_contact_s - kEpisodeLead_s, to = e.window_end_s;
  std::vector<const ErrorSample*> rows;
  for (const ErrorSample& x : errors)
    if (x.t_s >= from && x.t_s <= to) rows.push_back(&x);
  const std::size_t stride =
      std::max<std::size_t>(1, (rows.size() + kMaxRowsPerVehicle - 1) / kMaxRowsPerVehicle);
  std::ostringstream o;
  o << "# t_s  |p - p_ref| [m]\n";
  for (std::size_t i = 0; i < rows.size(); i += stride)
    o << Num(rows[i]->t_s) << ' ' << Num(rows[i]->error_m) << '\n';
  if (rows.empty()) o << "NaN NaN\n";  // gnuplot refuses an empty file
  WriteText(path, o.str());
}

// The gnuplot section of one episode's plot.
std::string EpisodeScript(std::uint16_t id, std::size_t k, const VehicleRecovery& r) {
  const RecoveryEpisode& e = r.episodes[k - 1];
  const std::string name = EpisodeName(id, k);
  std::ostringstream g;
  g << "\nset terminal pngcairo size 1000,560 font 'sans,11' noenhanced\n"
    << "set output '" << name << ".png'\n"
    << "unset arrow\nunset label\nset size noratio\nset offsets 0, 0, 0, 0\n"
    << "set key inside right top title ''\n"
    << "set xlabel 'time [s]'\nset ylabel 'position error |p - p_ref| [m]'\n"
    << "set title 'Vehicle " << id << ", episode " << k << ": " << e.contacts << " contact"
    << (e.contacts == 1 ? "" : "s") << " from " << Num(e.first_contact_s) << " s; "
    << (e.recovered ? "recovered at " + Num(e.recovered_at_s) + " s (after " + Num(e.recovery_s) +
                          " s, held " + Num(r.options.hold_s) + " s)"
                    : std::string("never recovered"))
    << "'\n"
    << "set xrange [" << Num(e.first_contact_s - kEpisodeLead_s) << ":"
    << Num(std::max(e.window_end_s, e.first_contact_s + 1.0)) << "]\n"
    << "set yrange [0:*]\n";
  std::size_t marks = 0;
  for (const ContactRecord& c : r.contacts) {
    if (c.episode != static_cast<int>(k) || marks++ >= kMaxContactMarks) continue;
    g << "set arrow from " << Num(c.t_s) << ", graph 0 to " << Num(c.t_s)
      << ", graph 1 nohead lw 1.5 lc rgb '#D55E00'\n";
  }
  if (e.recovered)
    g << "set arrow from " << Num(e.recovered_at_s) << ", graph 0 to " << Num(e.recovered_at_s)
      << ", graph 1 nohead dt 2 lw 1.5 lc rgb '#009E73'\n"
      << "set object 1 rect from " << Num(e.recovered_at_s) << ", graph 0 to "
      << Num(e.recovered_at_s + r.options.hold_s)
      << ", graph 1 fc rgb '#009E73' fs transparent solid 0.08 noborder behind\n";
  g << "plot '" << name << ".dat' using 1:2 with lines lw 1.5 lc rgb '#0072B2' title 'error', \\\n"
    << "     " << Num(r.options.tolerance_m) << " with lines dt 3 lw 1.5 lc rgb '#636363' title 'tolerance "
    << Num(r.options.tolerance_m) << " m', \\\n"
    << "     NaN with lines lw 1.5 lc rgb '#D55E00' title 'contact', \\\n"
    << "     NaN with lines dt 2 lw 1.5 lc rgb '#009E73' title 'recovered (hold shaded)'\n";
  if (e.recovered) g << "unset object 1\n";
  return g.str();
}

std::string ShellQuoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

PlotResult WritePlots(const record::RecordDb& db, const RunScore& score, const std::string& dir) {
  PlotResult result;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw ReportError("cannot create " + dir + (ec ? ": " + ec.message() : ""));

  // Whatever happens next, no plot of an earlier report survives it.
  for (const char* name : {"paths_top_down.png", "position_error.png"}) fs::remove(fs::path(dir) / name, ec);
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename().string().rfind("recovery_v", 0) == 0) fs::remove(entry.path(), ec);

  const std::int64_t origin_ns = detail::TimeOrigin(db);
  std::vector<std::uint16_t> ids;
  double max_error = std::nan("");
  for (const VehicleScore& v : score.vehicles) {
    if (db.CountRows("GroundTruth", v.id) == 0) continue;
    const double e = WriteVehicleData(db, v.id, origin_ns, fs::path(dir) / DataName(v.id));
    if (!std::isnan(e) && !(e <= max_error)) max_error = e;
    ids.push_back(v.id);
  }
  if (ids.empty()) {
    result.message = "no ground truth to plot";
    return result;
  }
  const double scored_max = Totals(score).max_position_error_m;
  const double clip = scored_max > 0.0 && max_error > 3.0 * scored_max ? 2.0 * scored_max : std::nan("");
  std::string script = Script(ids, score.settle_s, clip);
  std::vector<std::string> pngs = {"paths_top_down.png", "position_error.png"};
  for (const VehicleScore& v : score.vehicles) {
    if (v.recovery.episodes.empty() || pngs.size() - 2 >= kMaxEpisodePlots) continue;
    const std::vector<ErrorSample> errors = PositionErrors(db, v.id);
    for (std::size_t k = 1; k <= v.recovery.episodes.size() && pngs.size() - 2 < kMaxEpisodePlots; ++k) {
      WriteEpisodeData(errors, v.recovery.episodes[k - 1], fs::path(dir) / (EpisodeName(v.id, k) + ".dat"));
      script += EpisodeScript(v.id, k, v.recovery);
      pngs.push_back(EpisodeName(v.id, k) + ".png");
    }
  }
  WriteText(fs::path(dir) / "plots.gp", script);

  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    result.message = "gnuplot is not installed (deploy/install-deps.sh installs gnuplot-nox); wrote " +
                     dir + "/plots.gp and its data";
    return result;
  }
  const std::string cmd = "cd " + ShellQuoted(dir) + " && gnuplot plots.gp 2>&1";
  const int status = std::system(cmd.c_str());
  if (status != 0) {
    result.message = "gnuplot failed on " + dir + "/plots.gp (status " + std::to_string(status) + ")";
    return result;
  }
  for (const std::string& name : pngs) {
    const fs::path png = fs::path(dir) / name;
    if (fs::exists(png)) result.files.push_back(png.string());
  }
  result.plotted = result.files.size() == pngs.size();
  if (!result.plotted) result.message = "gnuplot wrote no PNG";
  return result;
}

}  // namespace sblimp::report
