// The gaitlift command line as a library: RunCli parses argv, runs one
// command and returns the process exit code (0 ok, 1 a difference or failed
// quality gate, 2 bad usage or bad input). Messages go to the two streams.
#pragma once

#include <iosfwd>

namespace gaitlift::cli {

int RunCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace gaitlift::cli
