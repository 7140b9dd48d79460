// Hostile inputs that the tests write themselves (no binary blobs in the tree): the scene files
// and model folders issue 19 found crashing, hanging or mis-reporting partasm, kept as a
// regression suite (tests/cli/hostile_input_test.cpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace partasm::test {

/// A glTF whose first node carries a one-triangle mesh and whose nodes then nest `depth` levels
/// deep (node k's only child is node k + 1), with its buffer in tri.bin beside it.
std::filesystem::path write_nested_gltf(const std::filesystem::path& dir, int depth);

/// A hostile file and what every command must do with it.
struct HostileFile {
    std::string name;  ///< what it is, for messages
    std::filesystem::path path;
    bool readable;  ///< true: commands succeed (maybe with a warning); false: exit 2
};

/// Writes the hostile scene files into `dir`: a 5000-level node hierarchy, random non-UTF-8
/// bytes as .gltf, part names with invalid UTF-8 and terminal escapes, glTF indices past the
/// vertex count, a zero-area part, non-finite coordinates, a GLB cut in half, a field of the
/// wrong JSON type, a buffer outside the folder.
std::vector<HostileFile> write_hostile_scenes(const std::filesystem::path& dir);

/// Copies of the model folder `model` (model.json + model.safetensors) spoilt one way each, in
/// sub-folders of `dir`: every one must be refused with exit 2 and one error line.
std::vector<HostileFile> write_hostile_models(const std::filesystem::path& model,
                                              const std::filesystem::path& dir);

}  // namespace partasm::test
