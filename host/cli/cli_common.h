// Declarations shared by the subcommand files of host/cli/.
#pragma once
#include <functional>
#include <string>

namespace CLI {
class App;
class Validator;
}

namespace quasar {
struct RenderOptions;
int cmd_devices();
int cmd_render(const RenderOptions& opt);
int cmd_check_devices(const std::string& scene, int spp, bool verbose, const std::string& device);

// A subcommand that registers its own options (host/cli/cmd_*.cpp): `run` is
// called when the subcommand was selected on the command line.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
Subcommand register_compare(CLI::App& app);

// A number option's check: a finite number in [lo, hi]. CLI::Range and
// CLI::PositiveNumber let NaN through (every comparison with NaN is false),
// and "inf" parses as a number.
CLI::Validator finite_range(double lo, double hi);
Subcommand register_aov(CLI::App& app);
Subcommand register_import(CLI::App& app);  // cmd_import.cpp: Mitsuba XML to scene JSON
}  // namespace quasar
