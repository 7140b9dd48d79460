// Writing scenes: glTF 2.0 (.gltf + .bin, or .glb) and OBJ + MTL, chosen by extension.
#pragma once

#include <string>

#include "io/scene.h"

namespace partasm::io {

enum class ExportFormat { glb, gltf, obj };

/// Format from the output path's extension; throws Error(usage) for anything else.
ExportFormat export_format_for(const std::string& path);

struct ExportOptions {
    /// Generator string written to glTF asset.generator / the OBJ header.
    std::string generator = "partasm";
    /// GLB: embed base-colour textures into the binary chunk (default). Else they are referenced
    /// by a path relative to the output file.
    bool embed_textures = true;
};

/// Writes the scene; one node (glTF) or one `o` group (OBJ) per part, named after it.
///
/// glTF: each part's mesh stays in its local frame and its transform is the node's matrix; one
/// primitive per material range; Part::label and Part::source go to node extras. OBJ: the
/// transform is applied to the vertices (and normals), one `o` per part, materials in a .mtl
/// beside it. The same scene gives byte-identical files. Every file is written atomically
/// (temporary file + rename), so a failure leaves no partial output.
/// Throws Error(output) when a file cannot be written, Error(usage) for an unknown extension.
void export_scene(const Scene& scene, const std::string& path, const ExportOptions& options = {});

}  // namespace partasm::io
