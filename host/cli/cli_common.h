// Declarations shared by the subcommand files of host/cli/.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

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

// The -D/--define option of `render` and `import`: NAME=VALUE, a value for a
// Mitsuba scene's $NAME (overriding its <default>); one option per value.
constexpr const char* kDefineHelp =
    "NAME=VALUE: a value for a Mitsuba scene's $NAME (overrides its <default>; repeat for several). JSON and glTF "
    "scenes have no parameters: refused";
// Splits the -D values into `out`; false (after printing the error) for one
// without '=' or with an empty NAME.
bool parse_defines(const std::vector<std::string>& defines, std::map<std::string, std::string>* out);
}  // namespace quasar
