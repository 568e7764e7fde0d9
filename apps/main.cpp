// emadiag: model-based diagnosis of ballscrew electro-mechanical actuators (README.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "apps/cli_support.h"
#include "apps/commands.h"
#include "lib/error.h"
#include "lib/io/part_files.h"

namespace {
std::string version_line() {
  return "emadiag " + std::string(emadiag::cli::version());
}
}  // namespace

int main(int argc, char** argv) {
  emadiag::remove_part_files_on_signals();
  emadiag::cli::set_command_line(argc, argv);
  CLI::App app{"emadiag: model-based diagnosis of ballscrew electro-mechanical actuators"};
  app.set_version_flag("--version", version_line());
  app.require_subcommand(1);
  emadiag::cli::add_effort(app);
  emadiag::cli::add_import(app);
  emadiag::cli::add_inspect(app);
  emadiag::cli::add_model(app);
  emadiag::cli::add_scenarios(app);
  emadiag::cli::add_simulate(app);
  emadiag::cli::add_residuals(app);
  emadiag::cli::add_identify(app);
  emadiag::cli::add_study(app);
  emadiag::cli::add_workbench(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    // Help of a subcommand arrives as CallForHelp thrown from it; anything else is a usage error.
    if (e.get_exit_code() == 0) {
      app.exit(e);
      return 0;
    }
    std::fprintf(stderr, "emadiag: %s\nRun with --help for the options.\n", e.what());
    return 2;
  } catch (const emadiag::UsageError& e) {
    std::fprintf(stderr, "emadiag: %s\nRun with --help for the options.\n", e.what());
    return 2;
  } catch (const emadiag::InputError& e) {
    std::fprintf(stderr, "emadiag: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "emadiag: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
