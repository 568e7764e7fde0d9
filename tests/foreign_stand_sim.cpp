// foreign_stand: writes recordings of the foreign-stand family (datasets/foreign_stand/family.h) as
// recording CSVs, for the workbench's confusion table (scripts/foreign-confusion.sh).
//   foreign_stand --variation V --hidden E [--profile sine|triangle] [--load spring|constant]
//                 [--seconds S] [--seed N] --out FILE.csv
//   foreign_stand --list
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "datasets/foreign_stand/family.h"

int main(int argc, char** argv) {
  using namespace foreign_stand;
  try {
    Case k;
    std::string out;
    for (int a = 1; a < argc; ++a) {
      const std::string arg = argv[a];
      if (arg == "--list") {
        for (const Variation& v : variations())
          std::printf("variation %s: %s\n", v.name.data(), v.description.data());
        for (const Hidden& h : hidden_effects())
          std::printf("hidden %s: %s\n", h.name.data(), h.description.data());
        return 0;
      }
      if (a + 1 >= argc) throw std::invalid_argument("option " + arg + " needs a value");
      const std::string v = argv[++a];
      if (arg == "--variation")
        k.variation = std::string(find_variation(v).name);
      else if (arg == "--hidden")
        k.hidden = std::string(find_hidden(v).name);
      else if (arg == "--profile" && (v == "sine" || v == "triangle"))
        k.profile = v == "sine" ? Profile::kSine : Profile::kTriangle;
      else if (arg == "--load" && (v == "spring" || v == "constant"))
        k.load = v == "spring" ? Load::kSpring : Load::kConstant;
      else if (arg == "--seconds")
        k.seconds = std::stod(v);
      else if (arg == "--seed")
        k.seed = std::stoull(v);
      else if (arg == "--out")
        out = v;
      else
        throw std::invalid_argument("unknown option or value: " + arg + " " + v);
    }
    if (out.empty()) throw std::invalid_argument("--out FILE is required");
    write_csv(simulate(case_config(k)), out, case_metadata(k));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foreign_stand: %s\n", e.what());
    return 2;
  }
}
