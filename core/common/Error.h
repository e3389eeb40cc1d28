// Error types. Every error message names what was wrong, where (file, line or key) and what was
// expected; callers show the message as is.
#pragma once

#include <stdexcept>
#include <string>

namespace gf {

/// Base class of all errors the engine reports to users.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A configuration file or value is invalid (bad key, type, range, syntax).
class ConfigError : public Error {
public:
    using Error::Error;
};

/// A mesh could not be loaded or prepared. The message starts with the file name.
class MeshError : public Error {
public:
    using Error::Error;
};

/// Writing output failed (unwritable folder, disk full).
class IoError : public Error {
public:
    using Error::Error;
};

/// Thrown by TaskContext::checkCancel() when the user cancelled the work.
class Cancelled : public std::exception {
public:
    const char* what() const noexcept override { return "cancelled"; }
};

} // namespace gf
