// A main for the config fuzz targets without libFuzzer: feeds the target
// every file of the corpus given on the command line (the shipped swarms
// and worlds, and tests/config/fuzz/corpus/*: hand-made broken ones), then
// seeded mutations of each (bytes flipped, lines dropped or doubled,
// hostile tokens inserted, cut short, spliced with another seed). Runs as
// a unit test under every compiler (and under ASan in `make test-asan`).
//   config_swarm_fuzz_replay NAME MUTATIONS_PER_SEED FILE_OR_DIR...

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "config_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

void Feed(const std::string& text, long* runs) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  ++*runs;
}

void AddSeed(const fs::path& p, std::vector<std::string>* seeds, std::vector<std::string>* names) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream text;
  text << f.rdbuf();
  seeds->push_back(text.str());
  names->push_back(p.parent_path().filename().string() + "/" + p.filename().string());
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line + "\n");
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l;
  return out;
}

const char* const kTokens[] = {
    "-1", "-0.001", "1e308", "-1e308", ".nan", ".inf", "-.inf", "0x10",   "{",   "}",    "[",
    "]",  ": ",     ", ",    "\n",     "- ",   "&a ",  "*a",    "!!str ", "~",   "'",    "\"",
    "#",  "9999",   "<<: ",  "? ",     "|\n",  "\t",   "\xff",  "\0",     "1.5", "id: 1"};

std::string Mutate(const std::string& base, const std::vector<std::string>& seeds,
                   std::mt19937* rng) {
  std::string s = base;
  auto pick = [&](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>((*rng)() % n); };
  switch ((*rng)() % 7) {
    case 0:  // flip a bit
      if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1u << ((*rng)() % 8));
      break;
    case 1: {  // drop a line
      auto lines = Lines(s);
      if (!lines.empty()) lines.erase(lines.begin() + static_cast<long>(pick(lines.size())));
      s = Join(lines);
      break;
    }
    case 2: {  // double a line (a key given twice)
      auto lines = Lines(s);
      if (!lines.empty()) {
        const std::size_t i = pick(lines.size());
        lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
      }
      s = Join(lines);
      break;
    }
    case 3: {  // a hostile token somewhere
      const std::string t = kTokens[pick(sizeof kTokens / sizeof kTokens[0])];
      s.insert(pick(s.size() + 1), t.empty() ? std::string(1, '\0') : t);
      break;
    }
    case 4: {  // a number made negative or huge
      const std::size_t at = s.find_first_of("0123456789", pick(s.size()));
      if (at != std::string::npos) s.insert(at, (*rng)() % 2 ? "-" : "99999");
      break;
    }
    case 5:  // cut short
      s.resize(pick(s.size() + 1));
      break;
    default: {  // the head of one seed, the tail of another
      const std::string& other = seeds[pick(seeds.size())];
      s = s.substr(0, pick(s.size() + 1)) + other.substr(pick(other.size() + 1));
      break;
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s NAME MUTATIONS_PER_SEED FILE_OR_DIR...\n", argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  const long mutations = std::strtol(argv[2], nullptr, 10);
  std::vector<std::string> seeds, names;
  for (int i = 3; i < argc; ++i) {
    const fs::path p = argv[i];
    if (fs::is_directory(p)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
      std::sort(files.begin(), files.end());  // the same order everywhere
      for (const auto& f : files) AddSeed(f, &seeds, &names);
    } else {
      AddSeed(p, &seeds, &names);
    }
  }
  if (seeds.empty()) {
    std::fprintf(stderr, "%s replay: no seeds\n", name.c_str());
    return 2;
  }
  // Each seed's outcome, one line: what a reader of the test log checks.
  long runs = 0;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const long before = sblimp::fuzz::counts().accepted;
    Feed(seeds[i], &runs);
    const bool loaded = sblimp::fuzz::counts().accepted > before;
    std::string why = loaded ? "" : sblimp::fuzz::counts().last_refusal;
    why = why.substr(0, why.find('\n'));
    std::printf("  %-44s %s%s\n", names[i].c_str(), loaded ? "accepted" : "refused: ", why.c_str());
  }
  const long seeds_accepted = sblimp::fuzz::counts().accepted;
  std::mt19937 rng(20261219);
  for (const std::string& s : seeds)
    for (long k = 0; k < mutations; ++k) Feed(Mutate(s, seeds, &rng), &runs);
  const auto& c = sblimp::fuzz::counts();
  std::printf(
      "%s replay: %zu seeds (%ld loaded), %ld inputs: %ld accepted, %ld refused, "
      "0 crashed, 0 hung\n",
      name.c_str(), seeds.size(), seeds_accepted, runs, c.accepted, c.refused);
  return 0;
}
