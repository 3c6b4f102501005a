// The `cohex` command line behind the tests' fork server (tests/test_zygote.h): started once
// per environment, initialised once, it forks a child per command that runs
// cohex::cli::run_command_line as a fresh `cohex` would. Tests reach it through
// cohex_test_cli, the client built with this executable's path (see testing::cohex_command).

#include "cli/commands.h"
#include "tests/test_zygote.h"

int main(int argc, char** argv) {
  return cohex::testing::zygote_main(argc, argv, cohex::cli::run_command_line);
}
