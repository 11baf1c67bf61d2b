#pragma once
// Typed errors of the model layer. Each carries a message a user can act on; the GUI shows it
// verbatim and the CLI prints it on stderr (exit status 3).

#include <cstdio>
#include <stdexcept>
#include <string>

namespace drapery {

class DraperyError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The input (a parameter, a selection, a stroke) cannot be used as given.
class InvalidInputError : public DraperyError {
public:
    using DraperyError::DraperyError;
};

// A mesh operation would produce, or was given, an unusable topology.
class TopologyError : public DraperyError {
public:
    using DraperyError::DraperyError;
};

// A file is unreadable, malformed, truncated or of a future version.
class FileFormatError : public DraperyError {
public:
    using DraperyError::DraperyError;
};

// A file could not be written (permissions, full disk); the old file is untouched.
class FileWriteError : public DraperyError {
public:
    using DraperyError::DraperyError;
};

// The cloth simulation produced NaN/Inf or ran away; the run is abandoned.
class SimulationDiverged : public DraperyError {
public:
    using DraperyError::DraperyError;
};

// Long work stopped because the user cancelled it; whatever it worked on is untouched.
class OperationCancelled : public DraperyError {
public:
    OperationCancelled() : DraperyError("cancelled") {}
};

// A number as messages print it: as short as it reads back ("0.001", "1e-09", "25"), never the
// six fixed decimals of std::to_string, which print 1e-9 as "0.000000".
inline std::string messageNumber(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.15g", v);
    return text;
}

}  // namespace drapery
