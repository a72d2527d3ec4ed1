#include <iostream>

#include "gaitlift/cli/commands.h"

int main(int argc, char** argv) { return gaitlift::cli::RunCli(argc, argv, std::cout, std::cerr); }
