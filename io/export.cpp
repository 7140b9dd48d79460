// glTF 2.0 and OBJ writers. Output is a pure function of the scene: JSON keys in a fixed
// order, numbers in shortest round-trip form, no timestamps, no absolute paths.
#include "io/export.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/version.h"

namespace partasm::io {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

ExportFormat export_format_for(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".glb") return ExportFormat::glb;
    if (ext == ".gltf") return ExportFormat::gltf;
    if (ext == ".obj") return ExportFormat::obj;
    throw Error(ErrorKind::usage,
                path + ": unknown output format '" + ext + "' (use .glb, .gltf or .obj)");
}

namespace {

// Text for one OBJ comment line: no line breaks.
std::string obj_comment(std::string text) {
    std::replace_if(
        text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    return text;
}

/// Whether the upper 3x3 has orthogonal columns, i.e. decomposes into rotation x scale as glTF
/// requires of node matrices.
bool is_trs(const Eigen::Matrix4d& m) {
    const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
    if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) return false;
    for (int i = 0; i < 3; ++i) {
        if (a.col(i).norm() < 1e-12) return false;
        for (int j = i + 1; j < 3; ++j)
            if (std::abs(a.col(i).normalized().dot(a.col(j).normalized())) > 1e-6) return false;
    }
    return true;
}

class BinaryBuffer {
public:
    std::size_t append(const void* data, std::size_t bytes) {
        align(4);
        const std::size_t off = bytes_.size();
        bytes_.append(static_cast<const char*>(data), bytes);
        return off;
    }
    void align(std::size_t a) {
        while (bytes_.size() % a) bytes_.push_back('\0');
    }
    const std::string& bytes() const { return bytes_; }

private:
    std::string bytes_;
};

std::string mime_for(const std::string& bytes) {
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0)
        return "image/png";
    if (bytes.size() >= 3 && std::memcmp(bytes.data(), "\xff\xd8\xff", 3) == 0) return "image/jpeg";
    return "";
}

std::string percent_encode(const std::string& path) {
    std::string out;
    for (unsigned char c : path) {
        if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_' || c == '~')
            out += static_cast<char>(c);
        else
            out += fmt::format("%{:02X}", c);
    }
    return out;
}

struct GltfDocument {
    ojson json;
    BinaryBuffer bin;
};

/// Builds a glTF document step by step: materials (with their textures), then one mesh and one
/// node per part, then the root arrays. The arrays collect in the order glTF indices refer to.
class GltfWriter {
public:
    GltfWriter(const Scene& scene, const std::string& out_path, const ExportOptions& options)
        : scene_(scene),
          out_path_(out_path),
          out_dir_(fs::absolute(out_path).parent_path()),
          options_(options) {}

    void write_asset();
    void write_materials();
    void write_part(const Part& part);
    GltfDocument finish(bool glb);

private:
    int add_view(std::size_t offset, std::size_t length, int target);
    /// The texture index of a material's base colour (-1: none can be written), each distinct
    /// texture written once.
    int texture_of(const Material& m);
    ojson write_image(const Material& m, const fs::path& full);
    /// POSITION, NORMAL and TEXCOORD_0 accessors of a part's vertices; TEXCOORD_0 only when the
    /// mesh has coordinates and `textured` (a material of the part has a texture written):
    /// nothing unused is written (glTF validator UNUSED_OBJECT).
    ojson write_attributes(const MatrixX3f& pos, const MatrixX3f& nrm, const Mesh& src,
                           bool textured);
    /// Whether a material some triangle of `part` uses has a texture written.
    bool part_textured(const Part& part) const;
    /// One primitive per material range, sharing `attributes`.
    ojson write_primitives(const Part& part, const ojson& attributes);

    const Scene& scene_;
    const std::string& out_path_;
    const fs::path out_dir_;
    const ExportOptions& options_;
    GltfDocument doc_;
    ojson nodes_ = ojson::array(), meshes_ = ojson::array(), accessors_ = ojson::array(),
          views_ = ojson::array(), materials_ = ojson::array(), images_ = ojson::array(),
          textures_ = ojson::array();
    std::map<std::string, int> texture_of_path_;
    std::vector<int> material_index_;      ///< scene material -> glTF material, -1: not written
    std::vector<bool> material_textured_;  ///< scene material -> a texture was written for it
};

void GltfWriter::write_asset() {
    ojson& j = doc_.json;
    j["asset"] = {{"version", "2.0"}, {"generator", options_.generator + " " + version_string()}};
    if (scene_.unit_scale > 0 || scene_.up_axis != UpAxis::y)
        j["asset"]["extras"] = {{"unit_scale", scene_.unit_scale},
                                {"up_axis", to_string(scene_.up_axis)}};
    if (!scene_.copyright.empty()) j["asset"]["copyright"] = scene_.copyright;
    for (const auto& [key, value] : scene_.metadata) j["asset"]["extras"][key] = value;
    j["scene"] = 0;
}

int GltfWriter::add_view(std::size_t offset, std::size_t length, int target) {
    ojson v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (target) v["target"] = target;
    views_.push_back(v);
    return static_cast<int>(views_.size() - 1);
}

// Textures embedded (or referenced relative to the output file).
ojson GltfWriter::write_image(const Material& m, const fs::path& full) {
    ojson img;
    const bool embedded = m.base_color_texture.empty();
    if (options_.embed_textures || embedded) {
        const std::string bytes = embedded ? m.base_color_image : read_file(full.string());
        const std::string mime = mime_for(bytes);
        if (!mime.empty()) {
            img["bufferView"] =
                add_view(doc_.bin.append(bytes.data(), bytes.size()), bytes.size(), 0);
            img["mimeType"] = mime;
        }
    } else {
        img["uri"] = percent_encode(full.lexically_relative(out_dir_).generic_string());
    }
    return img;
}

int GltfWriter::texture_of(const Material& m) {
    // Key: the texture's path, or its bytes for embedded ones, so shared textures are
    // written once.
    const std::string key =
        m.base_color_texture.empty()
            ? "embedded:" + m.base_color_image
            : (fs::path(scene_.base_dir) / m.base_color_texture).lexically_normal().string();
    auto it = texture_of_path_.find(key);
    if (it != texture_of_path_.end()) return it->second;
    int tex = -1;
    std::error_code ec;
    const fs::path full = (fs::path(scene_.base_dir) / m.base_color_texture).lexically_normal();
    const bool embedded = m.base_color_texture.empty();
    if (embedded || fs::is_regular_file(full, ec)) {
        const ojson img = write_image(m, full);
        if (!img.empty()) {
            images_.push_back(img);
            textures_.push_back({{"source", images_.size() - 1}});
            tex = static_cast<int>(textures_.size() - 1);
        }
    }
    if (tex < 0)
        spdlog::warn(
            "{}: texture of material '{}' cannot be written (missing, or not PNG/JPEG), dropped",
            out_path_, m.name);
    texture_of_path_.emplace(key, tex);
    return tex;
}

void GltfWriter::write_materials() {
    // Only the materials some triangle uses (assimp adds a default one that nothing may use),
    // renumbered in their order.
    const std::vector<bool> used = used_materials(scene_);
    material_index_.assign(scene_.materials.size(), -1);
    material_textured_.assign(scene_.materials.size(), false);
    for (std::size_t i = 0; i < scene_.materials.size(); ++i) {
        if (!used[i]) continue;
        material_index_[i] = static_cast<int>(materials_.size());
        const Material& m = scene_.materials[i];
        ojson mat;
        if (!m.name.empty()) mat["name"] = m.name;
        ojson pbr;
        pbr["baseColorFactor"] = {
            std::clamp(m.base_color[0], 0.f, 1.f), std::clamp(m.base_color[1], 0.f, 1.f),
            std::clamp(m.base_color[2], 0.f, 1.f), std::clamp(m.base_color[3], 0.f, 1.f)};
        pbr["metallicFactor"] = std::clamp(m.metallic, 0.f, 1.f);
        pbr["roughnessFactor"] = std::clamp(m.roughness, 0.f, 1.f);
        if (!m.base_color_texture.empty() || !m.base_color_image.empty()) {
            const int tex = texture_of(m);
            if (tex >= 0) pbr["baseColorTexture"] = {{"index", tex}};
            material_textured_[i] = tex >= 0;
        }
        mat["pbrMetallicRoughness"] = pbr;
        if (m.double_sided) mat["doubleSided"] = true;
        materials_.push_back(mat);
    }
}

bool GltfWriter::part_textured(const Part& part) const {
    for (const MaterialRange& r : part.materials)
        if (r.triangle_count > 0 && r.material >= 0 &&
            r.material < static_cast<int>(material_textured_.size()) &&
            material_textured_[std::size_t(r.material)])
            return true;
    return false;
}

ojson GltfWriter::write_attributes(const MatrixX3f& pos, const MatrixX3f& nrm, const Mesh& src,
                                   bool textured) {
    const auto nv = src.positions.rows();
    ojson attributes;
    {
        const Eigen::RowVector3f mn = pos.colwise().minCoeff(), mx = pos.colwise().maxCoeff();
        const std::size_t off = doc_.bin.append(pos.data(), sizeof(float) * 3 * nv);
        accessors_.push_back({{"bufferView", add_view(off, sizeof(float) * 3 * nv, 34962)},
                              {"componentType", 5126},
                              {"count", nv},
                              {"type", "VEC3"},
                              {"min", {mn[0], mn[1], mn[2]}},
                              {"max", {mx[0], mx[1], mx[2]}}});
        attributes["POSITION"] = accessors_.size() - 1;
    }
    {
        const std::size_t off = doc_.bin.append(nrm.data(), sizeof(float) * 3 * nv);
        accessors_.push_back({{"bufferView", add_view(off, sizeof(float) * 3 * nv, 34962)},
                              {"componentType", 5126},
                              {"count", nv},
                              {"type", "VEC3"}});
        attributes["NORMAL"] = accessors_.size() - 1;
    }
    if (textured && src.uvs.rows() == nv && nv > 0) {
        const std::size_t off = doc_.bin.append(src.uvs.data(), sizeof(float) * 2 * nv);
        accessors_.push_back({{"bufferView", add_view(off, sizeof(float) * 2 * nv, 34962)},
                              {"componentType", 5126},
                              {"count", nv},
                              {"type", "VEC2"}});
        attributes["TEXCOORD_0"] = accessors_.size() - 1;
    }
    return attributes;
}

ojson GltfWriter::write_primitives(const Part& part, const ojson& attributes) {
    const Mesh& src = part.mesh;
    const auto nv = src.positions.rows();
    std::vector<MaterialRange> ranges = part.materials;
    if (ranges.empty()) ranges.push_back({0, static_cast<std::uint32_t>(src.triangle_count()), -1});
    ojson primitives = ojson::array();
    const bool wide = nv > 65535;
    for (const MaterialRange& r : ranges) {
        if (r.triangle_count == 0) continue;
        const std::size_t count = 3ull * r.triangle_count;
        std::size_t off;
        std::uint32_t lo = ~0u, hi = 0;
        if (wide) {
            std::vector<std::uint32_t> idx(count);
            for (std::size_t t = 0; t < r.triangle_count; ++t)
                for (int k = 0; k < 3; ++k) idx[3 * t + k] = src.triangles(r.first_triangle + t, k);
            off = doc_.bin.append(idx.data(), idx.size() * 4);
            for (auto i : idx) lo = std::min(lo, i), hi = std::max(hi, i);
        } else {
            std::vector<std::uint16_t> idx(count);
            for (std::size_t t = 0; t < r.triangle_count; ++t)
                for (int k = 0; k < 3; ++k)
                    idx[3 * t + k] =
                        static_cast<std::uint16_t>(src.triangles(r.first_triangle + t, k));
            off = doc_.bin.append(idx.data(), idx.size() * 2);
            for (auto i : idx)
                lo = std::min<std::uint32_t>(lo, i), hi = std::max<std::uint32_t>(hi, i);
        }
        (void)lo;
        (void)hi;
        accessors_.push_back({{"bufferView", add_view(off, count * (wide ? 4 : 2), 34963)},
                              {"componentType", wide ? 5125 : 5123},
                              {"count", count},
                              {"type", "SCALAR"}});
        ojson prim = {{"attributes", attributes}, {"indices", accessors_.size() - 1}, {"mode", 4}};
        if (r.material >= 0 && r.material < static_cast<int>(material_index_.size()) &&
            material_index_[std::size_t(r.material)] >= 0)
            prim["material"] = material_index_[std::size_t(r.material)];
        primitives.push_back(prim);
    }
    return primitives;
}

/// A part's vertex positions and unit normals with `bake` (a non-TRS linear part) applied.
struct BakedVertices {
    MatrixX3f pos, nrm;
};

BakedVertices bake_vertices(const Mesh& src, const Eigen::Matrix4d& bake) {
    BakedVertices out;
    const auto nv = src.positions.rows();
    MatrixX3f& pos = out.pos;
    pos = src.positions;
    if (!bake.isIdentity())
        pos = (src.positions.cast<double>() * bake.topLeftCorner<3, 3>().transpose()).cast<float>();
    MatrixX3f& nrm = out.nrm;
    if (src.normals.rows() == nv) {
        nrm = src.normals;
        if (!bake.isIdentity())
            nrm = (src.normals.cast<double>() * bake.topLeftCorner<3, 3>().inverse()).cast<float>();
    } else {
        Mesh tmp;
        tmp.positions = pos;
        tmp.triangles = src.triangles;
        compute_vertex_normals(tmp);
        nrm = tmp.normals;
    }
    for (Eigen::Index v = 0; v < nv; ++v) {
        const float len = nrm.row(v).norm();
        if (len > 1e-20f && std::isfinite(len))
            nrm.row(v) /= len;
        else
            nrm.row(v) << 0.f, 1.f, 0.f;
    }
    return out;
}

void GltfWriter::write_part(const Part& part) {
    // Node transform: glTF wants TRS-decomposable matrices; anything else (shear) is baked
    // into the vertices and the node keeps the translation.
    Eigen::Matrix4d node_m = part.transform;
    Eigen::Matrix4d bake = Eigen::Matrix4d::Identity();
    if (!is_trs(node_m)) {
        bake.topLeftCorner<3, 3>() = node_m.topLeftCorner<3, 3>();
        node_m.topLeftCorner<3, 3>().setIdentity();
        node_m.row(3) << 0, 0, 0, 1;
    }
    const BakedVertices v = bake_vertices(part.mesh, bake);
    const ojson attributes = write_attributes(v.pos, v.nrm, part.mesh, part_textured(part));
    meshes_.push_back({{"name", part.name}, {"primitives", write_primitives(part, attributes)}});

    ojson node = {{"name", part.name}, {"mesh", meshes_.size() - 1}};
    if (!node_m.isIdentity()) {
        ojson mat = ojson::array();
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) mat.push_back(node_m(r, c));
        node["matrix"] = mat;
    }
    if (!part.label.empty()) node["extras"] = {{"label", part.label}};
    nodes_.push_back(node);
}

GltfDocument GltfWriter::finish(bool glb) {
    ojson& j = doc_.json;
    ojson scene_nodes = ojson::array();
    for (std::size_t i = 0; i < nodes_.size(); ++i) scene_nodes.push_back(i);
    // glTF's unit is the metre and its up axis +Y: a scene in other units or Z-up gets one root
    // node that scales and turns it, so that every viewer sees it the right size and way up.
    // The node says what it is (extras), and import takes it off again: parts read back in the
    // file units and frame they were written in (io/import.cpp, docs/architecture.md "Export").
    const Eigen::Matrix4d units = to_metres_y_up(scene_.unit_scale, scene_.up_axis);
    if (!units.isIdentity()) {
        ojson mat = ojson::array();
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) mat.push_back(units(r, c));
        nodes_.push_back({{"name", kUnitNodeName},
                          {"matrix", mat},
                          {"children", scene_nodes},
                          {"extras",
                           {{kUnitScaleKey, scene_.unit_scale > 0 ? scene_.unit_scale : 1.0},
                            {kUpAxisKey, to_string(scene_.up_axis)}}}});
        scene_nodes = ojson::array({nodes_.size() - 1});
    }
    j["scenes"] = ojson::array({{{"nodes", scene_nodes}}});
    j["nodes"] = nodes_;
    j["meshes"] = meshes_;
    if (!materials_.empty()) j["materials"] = materials_;
    if (!textures_.empty()) {
        j["textures"] = textures_;
        j["images"] = images_;
    }
    j["accessors"] = accessors_;
    j["bufferViews"] = views_;
    doc_.bin.align(4);
    ojson buffer = {{"byteLength", doc_.bin.bytes().size()}};
    if (!glb) buffer["uri"] = percent_encode(fs::path(out_path_).stem().string() + ".bin");
    j["buffers"] = ojson::array({buffer});
    return std::move(doc_);
}

GltfDocument build_gltf(const Scene& scene, const std::string& out_path,
                        const ExportOptions& options, bool glb) {
    GltfWriter w(scene, out_path, options);
    w.write_asset();
    w.write_materials();
    for (const Part& part : scene.parts) w.write_part(part);
    return w.finish(glb);
}

void append_u32(std::string& s, std::uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }

void write_glb(const Scene& scene, const std::string& path, const ExportOptions& options) {
    GltfDocument doc = build_gltf(scene, path, options, true);
    std::string json = doc.json.dump();
    while (json.size() % 4) json.push_back(' ');
    const std::string& bin = doc.bin.bytes();
    std::string out;
    out.reserve(28 + json.size() + bin.size());
    out.append("glTF", 4);
    append_u32(out, 2);
    append_u32(out, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
    append_u32(out, static_cast<std::uint32_t>(json.size()));
    append_u32(out, 0x4E4F534Au);
    out += json;
    append_u32(out, static_cast<std::uint32_t>(bin.size()));
    append_u32(out, 0x004E4942u);
    out += bin;
    write_file_atomic(path, out);
}

void write_gltf(const Scene& scene, const std::string& path, const ExportOptions& options) {
    GltfDocument doc = build_gltf(scene, path, options, false);
    const fs::path bin_path =
        fs::path(path).parent_path() / (fs::path(path).stem().string() + ".bin");
    write_file_atomic(bin_path.string(), doc.bin.bytes());
    write_file_atomic(path, doc.json.dump(1, '\t') + "\n");
}

std::string obj_name(const std::string& s) {
    std::string out = s;
    for (char& c : out)
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') c = '_';
    return out.empty() ? "unnamed" : out;
}

void write_obj(const Scene& scene, const std::string& path, const ExportOptions& options) {
    const fs::path out_dir = fs::absolute(path).parent_path();
    const std::string mtl_name = fs::path(path).stem().string() + ".mtl";
    // Only what is used is written: materials some part's triangles refer to, and texture
    // coordinates only for parts whose material has a texture map (issue 20, item 10).
    const std::vector<bool> mat_used = used_materials(scene);
    const auto mat_textured = [&](int i) {
        if (i < 0 || i >= static_cast<int>(scene.materials.size())) return false;
        const Material& m = scene.materials[std::size_t(i)];
        return !m.base_color_texture.empty() ||
               (!m.base_color_image.empty() && !mime_for(m.base_color_image).empty());
    };
    std::vector<std::string> mat_names(scene.materials.size());
    std::set<std::string> used;
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        if (!mat_used[i]) continue;
        std::string n = obj_name(scene.materials[i].name.empty() ? "material_" + std::to_string(i)
                                                                 : scene.materials[i].name);
        const std::string base = n;
        for (int k = 1; used.count(n); ++k) n = base + "_" + std::to_string(k);
        used.insert(n);
        mat_names[i] = n;
    }
    const bool any_material = std::find(mat_used.begin(), mat_used.end(), true) != mat_used.end();

    fmt::memory_buffer obj;
    fmt::format_to(std::back_inserter(obj), "# {} {}\n", options.generator, version_string());
    // OBJ has no unit: say it (the vertices stay in file units, as read).
    fmt::format_to(std::back_inserter(obj), "# units: {}, up axis {}\n",
                   scene.unit_scale > 0 ? fmt::format("1 unit = {:g} m", scene.unit_scale)
                                        : std::string("not known"),
                   to_string(scene.up_axis));
    if (!scene.copyright.empty())
        fmt::format_to(std::back_inserter(obj), "# copyright: {}\n", obj_comment(scene.copyright));
    if (any_material) fmt::format_to(std::back_inserter(obj), "mtllib {}\n", mtl_name);
    std::size_t v_base = 1, vt_base = 1, vn_base = 1;
    for (const Part& part : scene.parts) {
        const Mesh& m = part.mesh;
        const auto nv = m.positions.rows();
        const Eigen::Matrix3d r = part.transform.topLeftCorner<3, 3>();
        const Eigen::Vector3d t = part.transform.topRightCorner<3, 1>();
        const Eigen::Matrix3d nr = r.inverse().transpose();
        fmt::format_to(std::back_inserter(obj), "o {}\n", obj_name(part.name));
        for (Eigen::Index v = 0; v < nv; ++v) {
            const Eigen::Vector3d p = r * m.positions.row(v).transpose().cast<double>() + t;
            fmt::format_to(std::back_inserter(obj), "v {} {} {}\n", static_cast<float>(p.x()),
                           static_cast<float>(p.y()), static_cast<float>(p.z()));
        }
        bool textured = false;
        for (const MaterialRange& rg : part.materials) textured = textured || mat_textured(rg.material);
        const bool has_uv = textured && m.uvs.rows() == nv && nv > 0;
        const bool has_n = m.normals.rows() == nv && nv > 0;
        if (has_uv)
            for (Eigen::Index v = 0; v < nv; ++v)
                fmt::format_to(std::back_inserter(obj), "vt {} {}\n", m.uvs(v, 0), m.uvs(v, 1));
        if (has_n)
            for (Eigen::Index v = 0; v < nv; ++v) {
                Eigen::Vector3d n = nr * m.normals.row(v).transpose().cast<double>();
                if (n.norm() > 0) n.normalize();
                fmt::format_to(std::back_inserter(obj), "vn {} {} {}\n", static_cast<float>(n.x()),
                               static_cast<float>(n.y()), static_cast<float>(n.z()));
            }
        std::vector<MaterialRange> ranges = part.materials;
        if (ranges.empty())
            ranges.push_back({0, static_cast<std::uint32_t>(m.triangle_count()), -1});
        for (const MaterialRange& rg : ranges) {
            if (rg.material >= 0 && rg.material < static_cast<int>(mat_names.size()) &&
                !mat_names[std::size_t(rg.material)].empty())
                fmt::format_to(std::back_inserter(obj), "usemtl {}\n", mat_names[rg.material]);
            for (std::uint32_t f = rg.first_triangle; f < rg.first_triangle + rg.triangle_count;
                 ++f) {
                obj.push_back('f');
                for (int k = 0; k < 3; ++k) {
                    const std::size_t i = m.triangles(f, k);
                    if (has_uv && has_n)
                        fmt::format_to(std::back_inserter(obj), " {}/{}/{}", v_base + i,
                                       vt_base + i, vn_base + i);
                    else if (has_n)
                        fmt::format_to(std::back_inserter(obj), " {}//{}", v_base + i, vn_base + i);
                    else if (has_uv)
                        fmt::format_to(std::back_inserter(obj), " {}/{}", v_base + i, vt_base + i);
                    else
                        fmt::format_to(std::back_inserter(obj), " {}", v_base + i);
                }
                obj.push_back('\n');
            }
        }
        v_base += nv;
        if (has_uv) vt_base += nv;
        if (has_n) vn_base += nv;
    }

    if (any_material) {
        fmt::memory_buffer mtl;
        fmt::format_to(std::back_inserter(mtl), "# {} {}\n", options.generator, version_string());
        for (std::size_t i = 0; i < scene.materials.size(); ++i) {
            if (!mat_used[i]) continue;
            const Material& m = scene.materials[i];
            fmt::format_to(std::back_inserter(mtl), "newmtl {}\nKd {} {} {}\nd {}\nPr {}\nPm {}\n",
                           mat_names[i], m.base_color[0], m.base_color[1], m.base_color[2],
                           m.base_color[3], m.roughness, m.metallic);
            if (!m.base_color_texture.empty()) {
                const fs::path full =
                    (fs::path(scene.base_dir) / m.base_color_texture).lexically_normal();
                fmt::format_to(std::back_inserter(mtl), "map_Kd {}\n",
                               full.lexically_relative(out_dir).generic_string());
            } else if (!m.base_color_image.empty()) {
                // OBJ cannot embed: the image goes beside the .mtl.
                const std::string mime = mime_for(m.base_color_image);
                if (!mime.empty()) {
                    const std::string name = fs::path(path).stem().string() + "_" + mat_names[i] +
                                             (mime == "image/png" ? ".png" : ".jpg");
                    write_file_atomic((fs::path(path).parent_path() / name).string(),
                                      m.base_color_image);
                    fmt::format_to(std::back_inserter(mtl), "map_Kd {}\n", name);
                }
            }
        }
        write_file_atomic((fs::path(path).parent_path() / mtl_name).string(),
                          std::string_view(mtl.data(), mtl.size()));
    }
    write_file_atomic(path, std::string_view(obj.data(), obj.size()));
}

}  // namespace

void export_scene(const Scene& scene, const std::string& path, const ExportOptions& options) {
    const ExportFormat format = export_format_for(path);
    if (scene.parts.empty()) throw Error(ErrorKind::output, path + ": scene has no parts to write");
    switch (format) {
        case ExportFormat::glb: write_glb(scene, path, options); break;
        case ExportFormat::gltf: write_gltf(scene, path, options); break;
        case ExportFormat::obj: write_obj(scene, path, options); break;
    }
}

}  // namespace partasm::io
