// What a model file may reference: buffers, images and material libraries inside its own
// folder (or below it), or embedded data: URIs. Anything else is refused before it is opened.
#pragma once

#include <string>

namespace partasm::io {

/// Resolves `uri` (as written in `referencing_file`, percent-encoded for glTF) against the
/// referencing file's folder and returns the path to open.
///
/// Refused with Error(input) "<referencing_file>: <what> uri '<uri>' ...": absolute paths,
/// any scheme (http:, file:, ...), and relative paths that leave the folder ("../x"), also
/// through symbolic links. `what` names the reference in the message ("buffer", "image").
/// data: URIs are not paths: callers check is_data_uri() first.
std::string resolve_reference(const std::string& referencing_file, const std::string& uri,
                              const std::string& what);

/// Whether the URI is an embedded "data:" URI.
bool is_data_uri(const std::string& uri);

/// Decodes %XX escapes (glTF URIs are RFC 3986).
std::string percent_decode(const std::string& uri);

}  // namespace partasm::io
