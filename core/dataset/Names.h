// Object ids and display strings of the dataset (docs/DATASET.md, "Object ids").
//
// An object id is the path of its mesh relative to the input root it was found under, extension
// stripped, each path segment escaped so that ids are unique, reversible and safe as file names:
// every byte outside [A-Za-z0-9._-] becomes %XX (upper-case hex; '%' itself is %25, a space %20,
// a non-UTF-8 byte its own %XX), and the '.' before a suffix that names one of our own files
// (.json .h5 .png .exr .npy, any case) becomes %2E, so that a folder derived from one id can
// never have the name of a file derived from another (depth/<id>/0000.png against an object
// whose id is "<id>/0000.png"). Percent-decoding gives the original bytes back, so two different
// paths can never share an id.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace gf {

/// Escape one path segment (no '/').
std::string escapeIdSegment(std::string_view segment);
/// The id of a relative path (segments joined by '/'), with or without its extension.
std::string objectIdFromPath(const std::filesystem::path& relative, bool keepExtension);
/// Percent-decoding of an id: the relative path's bytes (without the stripped extension).
std::string unescapeId(std::string_view id);
/// True for a string the escaping can produce: non-empty segments of [A-Za-z0-9._-] and %XX.
bool isValidObjectId(std::string_view id);

/// Valid UTF-8 for JSON: valid sequences pass unchanged, every other byte becomes the four
/// characters \xNN (as Python's "backslashreplace"). For display only (names, sources, errors);
/// the id is the exact key.
std::string displayUtf8(std::string_view bytes);
/// True when `bytes` is valid UTF-8 (no overlong forms, no surrogates).
bool isValidUtf8(std::string_view bytes);

} // namespace gf
