#pragma once

namespace drapery {

// Runs drapery-cli with the given arguments; returns the process exit status.
int runCli(int argc, char** argv);

}  // namespace drapery
