// bagnold: the command-line front end of the engine.
#include <CLI/CLI.hpp>

#include "bagnold/version.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Bagnold: discrete-element simulation of rapid granular flows"};
  app.set_version_flag("--version", std::string("bagnold ") + bagnold::kVersion);
  app.require_subcommand(1);
  bagnold::cli::register_run(app);
  bagnold::cli::register_theory(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message; its own codes (105 a missing file, 106 a directory, 109 a bad
    // value, ...) all mean bad input here. --help and --version keep their 0.
    const int code = app.exit(e);
    return code == 0 ? bagnold::cli::kOk : bagnold::cli::kBadInput;
  }
  return bagnold::cli::kOk;
}
