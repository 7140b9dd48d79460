// The scene every stage works on: a Scene of named Parts.
//
// A Part owns one triangle mesh in its own local frame plus a 4x4 transform
// local -> scene (world) coordinates. Units and up axis are those of the input
// file: nothing is rescaled or rotated on import; Scene::unit_scale and
// Scene::up_axis record what the file said.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace partasm::io {

using MatrixX3f = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX2f = Eigen::Matrix<float, Eigen::Dynamic, 2, Eigen::RowMajor>;
using MatrixX3u = Eigen::Matrix<std::uint32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// An indexed triangle mesh.
struct Mesh {
    MatrixX3f positions;  ///< #V x 3, part local frame, file units
    MatrixX3f normals;    ///< #V x 3 unit normals, or 0 rows when absent
    MatrixX2f uvs;        ///< #V x 2 texture coordinates, or 0 rows when absent
    MatrixX3u triangles;  ///< #F x 3 vertex indices, counter-clockwise = front

    std::size_t vertex_count() const { return static_cast<std::size_t>(positions.rows()); }
    std::size_t triangle_count() const { return static_cast<std::size_t>(triangles.rows()); }
};

/// A PBR metallic-roughness material, as far as the formats carry one.
struct Material {
    std::string name;
    Eigen::Vector4f base_color{1.0f, 1.0f, 1.0f, 1.0f};  ///< linear RGBA
    float metallic = 0.0f;
    float roughness = 1.0f;
    bool double_sided = false;
    /// Base-colour texture: a path relative to Scene::base_dir (as the file referenced it),
    /// or empty.
    std::string base_color_texture;
    /// An embedded base-colour texture (GLB, FBX): the encoded image file (PNG or JPEG bytes),
    /// or empty. Used when base_color_texture is empty.
    std::string base_color_image;
};

/// A run of consecutive triangles drawn with one material.
struct MaterialRange {
    std::uint32_t first_triangle = 0;
    std::uint32_t triangle_count = 0;
    int material = -1;  ///< index into Scene::materials, -1: none
};

/// One rigid part of a scene.
struct Part {
    std::string name;  ///< unique within its scene
    Mesh mesh;
    /// Materials over the triangles, in triangle order, covering all of them; empty: no material.
    /// A part made of several meshes of one node keeps one range per mesh.
    std::vector<MaterialRange> materials;
    Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< local -> scene
    std::string label;   ///< semantic label ("leg"), may be empty
    std::string source;  ///< where it came from: "<file>#<node path>" or the part file

    /// The material of the first range, or -1.
    int material() const { return materials.empty() ? -1 : materials.front().material; }
    /// Gives every triangle one material (-1 clears).
    void set_material(int material);
};

enum class UpAxis { y, z, x };

const char* to_string(UpAxis axis);

/// The transform from a scene's frame (`unit_scale` metres per file unit, 0: unknown, taken as
/// metres; up axis `up`) to glTF's (metres, +Y up): the uniform scale, then the rotation that
/// turns `up` onto +Y (Z-up: (x, y, z) -> (x, z, -y); X-up: (x, y, z) -> (-y, x, z)).
Eigen::Matrix4d to_metres_y_up(double unit_scale, UpAxis up);

/// The root node partasm's glTF writer adds when to_metres_y_up is not the identity, and the
/// extras keys on it that let import take it off again (io/export.cpp, io/import.cpp).
inline constexpr const char* kUnitNodeName = "partasm_units";
inline constexpr const char* kUnitScaleKey = "partasm_unit_scale";
inline constexpr const char* kUpAxisKey = "partasm_up_axis";

/// A 3D asset made of parts (in these docs "model" means the network).
struct Scene {
    std::vector<Part> parts;
    std::vector<Material> materials;
    std::string source;    ///< the file or folder it was read from
    std::string base_dir;  ///< folder that relative texture paths are resolved against
    std::string format;    ///< "glb", "gltf", "obj", "fbx", "dir", ...
    UpAxis up_axis = UpAxis::y;
    /// Metres per file unit when the file says so (glTF: 1, FBX: UnitScaleFactor / 100), else 0.
    double unit_scale = 0.0;
    /// Attribution written to glTF asset.copyright (a furniture library's creator and licence),
    /// or empty.
    std::string copyright;
    /// Key/value pairs written to glTF asset.extras (where the model came from), in order.
    std::vector<std::pair<std::string, std::string>> metadata;

    std::size_t vertex_count() const;
    std::size_t triangle_count() const;
    /// Index of the part with this name, or -1.
    int find_part(const std::string& name) const;
};

/// Axis-aligned bounding box.
struct Bounds {
    Eigen::Vector3d min{1e300, 1e300, 1e300};
    Eigen::Vector3d max{-1e300, -1e300, -1e300};

    bool empty() const { return min.x() > max.x(); }
    Eigen::Vector3d size() const {
        return empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(max - min);
    }
    Eigen::Vector3d center() const { return 0.5 * (min + max); }
    void extend(const Eigen::Vector3d& p);
    void extend(const Bounds& b);
};

/// Bounds of the part's vertices after its transform (scene frame).
Bounds world_bounds(const Part& part);
/// Bounds of all parts in the scene frame.
Bounds world_bounds(const Scene& scene);
/// For each of scene.materials, whether some part's triangles use it (a range with triangles).
std::vector<bool> used_materials(const Scene& scene);
/// The part's vertices in the scene frame, #V x 3 double.
Eigen::MatrixX3d world_positions(const Part& part);

/// The part's surface area in the scene frame (its transform applied), in squared scene units.
double surface_area(const Part& part);

/// Appends b's triangles (and material ranges) to a; b's vertices are first mapped by
/// `b_to_a` (4x4, b local -> a local). Normals/UVs are kept only when both meshes have them.
void append_part_mesh(Part& a, const Part& b, const Eigen::Matrix4d& b_to_a);

/// Recomputes per-vertex normals as area-weighted face normals (for meshes without any).
void compute_vertex_normals(Mesh& mesh);

}  // namespace partasm::io
