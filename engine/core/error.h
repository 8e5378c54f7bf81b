// Error types thrown by library code. Tools catch them at main() and turn
// them into messages and exit codes; library code never exits the process.
#pragma once

#include <stdexcept>
#include <string>

namespace rime {

// A position in a text input, printed as file:line:col.
struct FileLoc {
    std::string file;
    int line = 0;    // 1-based; 0 = unknown
    int column = 0;  // 1-based; 0 = unknown
    std::string toString() const;
};

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Bad user input: scene files, command-line values.
class InputError : public Error {
public:
    using Error::Error;
};

// A device was requested that this build or machine cannot provide.
class DeviceError : public Error {
public:
    using Error::Error;
};

// Reading or writing a file failed.
class IoError : public Error {
public:
    using Error::Error;
};

// A long operation was stopped by its interrupter (Ctrl-C).
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

// A CUDA runtime call failed; message names the call, file and line.
class CudaError : public Error {
public:
    using Error::Error;
};

}  // namespace rime
