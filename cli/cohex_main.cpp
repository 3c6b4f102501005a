// The `cohex` executable.

#include "cli/commands.h"

int main(int argc, char** argv) { return cohex::cli::run_command_line(argc, argv); }
