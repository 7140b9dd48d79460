// Sweet Home 3D furniture libraries. libzip (Debian's libzip-dev) reads the archive from a memory
// buffer (zip_source_buffer_create): it checks the central directory against the local headers
// (ZIP_CHECKCONS), bounds every read by the member's recorded size and verifies its CRC, and is
// maintained and packaged everywhere partasm builds. Nothing is extracted to disk; the OBJ, its
// .mtl and its textures reach assimp through io/import_memory.h.
#include "io/sh3f_library.h"

#include <spdlog/spdlog.h>
#include <zip.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <list>
#include <map>
#include <mutex>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/import_memory.h"
#include "io/properties.h"
#include "io/text.h"

namespace partasm::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCatalogMember = "PluginFurnitureCatalog.properties";
/// Sweet Home 3D's own archive (sweethome3d.jar, Debian's package sweethome3d) carries the
/// application's default catalog in the same format under this name, its models beside it.
constexpr const char* kDefaultCatalogMember =
    "com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties";
/// No single member of a furniture library comes near this; a larger recorded size is corruption.
constexpr zip_uint64_t kMaxMemberBytes = 1ull << 30;

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

bool parse_double(const std::string& text, double& out) {
    std::string t = text;
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
    std::size_t b = 0;
    while (b < t.size() && std::isspace(static_cast<unsigned char>(t[b]))) ++b;
    if (b == t.size()) return false;
    const char* first = t.data() + b;
    const char* last = t.data() + t.size();
    const auto r = std::from_chars(first, last, out);
    return r.ec == std::errc() && r.ptr == last && std::isfinite(out);
}

bool parse_bool(const std::string& text) { return lower(text) == "true"; }

/// Archive-rooted member path ("/a/b.obj" -> "a/b.obj"): Sweet Home 3D writes catalog model paths
/// from the archive's root. Refuses (returns false) what would leave the archive.
bool member_from_catalog(const std::string& path, std::string& member) {
    std::string p = path;
    if (!p.empty() && p[0] == '/') p.erase(0, 1);
    if (!is_safe_member_reference(p)) return false;
    member = p;
    return true;
}

// ---- categories
// ----------------------------------------------------------------------------------

std::vector<std::string> words_of(const std::string& name) {
    std::vector<std::string> words;
    std::string w;
    for (char c : name) {
        if (std::isalnum(static_cast<unsigned char>(c))) {
            w += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        } else if (!w.empty()) {
            words.push_back(w);
            w.clear();
        }
    }
    if (!w.empty()) words.push_back(w);
    return words;
}

bool has_phrase(const std::vector<std::string>& words, const std::string& phrase) {
    const std::vector<std::string> p = words_of(phrase);
    if (p.empty() || p.size() > words.size()) return false;
    for (std::size_t i = 0; i + p.size() <= words.size(); ++i)
        if (std::equal(p.begin(), p.end(), words.begin() + static_cast<std::ptrdiff_t>(i)))
            return true;
    return false;
}

struct CategoryRule {
    const char* category;
    const char* phrase;  ///< whole words of the entry's name, in order
};

/// The table of docs/dataset.md ("Categories"), first match wins. Sofas come before chairs
/// ("Sofa 3 seats"), lamps before tables ("Desk lamp"), storage before tables ("TV stand").
const CategoryRule kRules[] = {
    {"sofa", "sofa"},       {"sofa", "couch"},       {"lamp", "lamp"},
    {"lamp", "chandelier"}, {"storage", "cabinet"},  {"storage", "bookcase"},
    {"storage", "shelves"}, {"storage", "shelf"},    {"storage", "wardrobe"},
    {"storage", "dresser"}, {"storage", "cupboard"}, {"storage", "drawers"},
    {"storage", "chest"},   {"storage", "tv stand"}, {"storage", "tv unit"},
    {"storage", "locker"},  {"bed", "bed"},          {"bed", "crib"},
    {"chair", "chair"},     {"chair", "armchair"},   {"chair", "stool"},
    {"chair", "seat"},      {"table", "table"},      {"table", "desk"},
};

/// Names that hold a rule's word but are not that furniture.
const char* const kNotFurniture[] = {
    "table tennis", "table fan",   "pool table",   "football table", "wheelchair",
    "lamppost",     "street lamp", "lamp artwork", "chest freezer",  "outdoor lamp",
    "camping lamp", "candle",      "flashlight"};

/// Catalog categories whose entries are never furniture.
const char* const kNotFurnitureCatalogs[] = {"characters", "vehicles", "doors and windows",
                                             "staircases"};

}  // namespace

std::string furniture_category(const std::string& name, const std::string& catalog_category,
                               bool door_or_window) {
    if (door_or_window) return "";
    const std::string cat = lower(catalog_category);
    for (const char* c : kNotFurnitureCatalogs)
        if (cat == c) return "";
    const std::vector<std::string> words = words_of(name);
    for (const char* x : kNotFurniture)
        if (has_phrase(words, x)) return "";
    for (const CategoryRule& r : kRules)
        if (has_phrase(words, r.phrase)) return r.category;
    // The catalog's "Lights" are lamps whatever their name ("Hanging light", "Wall spotlight").
    if (cat == "lights" && !has_phrase(words, "street") && !has_phrase(words, "park"))
        return "lamp";
    return "";
}

bool is_sh3f_path(const std::string& path) {
    const std::string ext = lower(fs::path(path).extension().string());
    return ext == ".sh3f" || ext == ".jar";
}

bool split_sh3f_address(const std::string& address, std::string& library, int& index) {
    const std::string l = lower(address);
    // The last ".sh3f#" or ".jar#": a library's path may hold '#' itself.
    std::size_t at = std::string::npos, ext = 0;
    for (const char* e : {".sh3f#", ".jar#"}) {
        const auto a = l.rfind(e);
        if (a != std::string::npos && (at == std::string::npos || a > at)) {
            at = a;
            ext = std::char_traits<char>::length(e) - 1;
        }
    }
    if (at == std::string::npos) return false;
    library = address.substr(0, at + ext);
    const std::string n = address.substr(at + ext + 1);
    int v = 0;
    const auto r = std::from_chars(n.data(), n.data() + n.size(), v);
    if (n.empty() || r.ec != std::errc() || r.ptr != n.data() + n.size() || v < 1)
        throw Error(ErrorKind::input,
                    address + ": entry index '" + n + "' is not a positive number");
    index = v;
    return true;
}

const Sh3fEntry* Sh3fCatalog::find(int index) const {
    auto it = std::lower_bound(entries.begin(), entries.end(), index,
                               [](const Sh3fEntry& e, int i) { return e.index < i; });
    return it != entries.end() && it->index == index ? &*it : nullptr;
}

Sh3fPlacement sh3f_placement(const Sh3fCatalog& catalog, const Sh3fEntry& entry) {
    const std::string where = catalog.file + "#" + std::to_string(entry.index);
    Sh3fPlacement p;
    if (!entry.model_rotation.empty()) {
        std::istringstream in(entry.model_rotation);
        std::vector<double> v;
        for (std::string tok; in >> tok;) {
            double x;
            if (!parse_double(tok, x)) {
                v.clear();
                break;
            }
            v.push_back(x);
        }
        if (v.size() != 9)
            throw Error(ErrorKind::format, where + ": malformed modelRotation '" +
                                               entry.model_rotation +
                                               "' (9 numbers, a row-major 3x3 rotation)");
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) p.rotation(r, c) = v[static_cast<std::size_t>(3 * r + c)];
        const double off = (p.rotation.transpose() * p.rotation - Eigen::Matrix3d::Identity())
                               .cwiseAbs()
                               .maxCoeff();
        if (off > 1e-3 || p.rotation.determinant() <= 0)
            throw Error(ErrorKind::format, where + ": malformed modelRotation '" +
                                               entry.model_rotation + "' (not a rotation)");
    }
    const std::pair<const char*, const std::string*> sizes[3] = {
        {"width", &entry.width}, {"height", &entry.height}, {"depth", &entry.depth}};
    for (int k = 0; k < 3; ++k) {
        double cm = 0;
        if (!parse_double(*sizes[k].second, cm) || cm <= 0)
            throw Error(ErrorKind::format, where + ": " + sizes[k].first + " '" + *sizes[k].second +
                                               "' is not a positive size (cm)");
        p.size_m[k] = cm / 100.0;
    }
    return p;
}

// ---- the archive
// ----------------------------------------------------------------------------------

struct Sh3fLibrary::Archive {
    std::string file;
    std::string bytes;  // the whole .sh3f; libzip reads from it in place
    zip_t* zip = nullptr;
    mutable std::mutex mutex;  // a zip_t is not safe to read from two threads

    ~Archive() {
        if (zip) zip_discard(zip);
    }

    void open() {
        zip_error_t err;
        zip_error_init(&err);
        zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err);
        if (!src) {
            const std::string why = zip_error_strerror(&err);
            zip_error_fini(&err);
            throw Error(ErrorKind::format, file + ": cannot read the archive: " + why);
        }
        zip = zip_open_from_source(src, ZIP_RDONLY | ZIP_CHECKCONS, &err);
        if (!zip) {
            zip_source_free(src);
            const std::string why = zip_error_strerror(&err);
            zip_error_fini(&err);
            throw Error(ErrorKind::format,
                        file + ": not a valid ZIP archive (truncated or corrupt): " + why);
        }
        zip_error_fini(&err);
    }

    bool has(const std::string& member) const {
        std::lock_guard<std::mutex> lock(mutex);
        return zip_name_locate(zip, member.c_str(), 0) >= 0;
    }

    /// `member` is archive-relative, already checked by is_safe_member_reference.
    std::string read(const std::string& member, const std::string& where) const {
        std::lock_guard<std::mutex> lock(mutex);
        const zip_int64_t index = zip_name_locate(zip, member.c_str(), 0);
        if (index < 0)
            throw Error(ErrorKind::input, where + ": '" + member + "' is not in the archive");
        zip_stat_t st;
        zip_stat_init(&st);
        if (zip_stat_index(zip, static_cast<zip_uint64_t>(index), 0, &st) != 0 ||
            !(st.valid & ZIP_STAT_SIZE))
            throw Error(ErrorKind::input, where + ": '" + member + "': unreadable archive entry");
        if (st.size > kMaxMemberBytes)
            throw Error(ErrorKind::input,
                        where + ": '" + member + "' is " + std::to_string(st.size) +
                            " bytes, over the limit of " + std::to_string(kMaxMemberBytes));
        zip_file_t* f = zip_fopen_index(zip, static_cast<zip_uint64_t>(index), 0);
        if (!f)
            throw Error(ErrorKind::input,
                        where + ": '" + member + "' cannot be opened: " + zip_strerror(zip));
        std::string out(static_cast<std::size_t>(st.size), '\0');
        std::size_t have = 0;
        std::string why;
        while (have < out.size()) {
            const zip_int64_t n = zip_fread(f, out.data() + have, out.size() - have);
            if (n < 0) {
                why = zip_file_strerror(f);
                break;
            }
            if (n == 0) {
                why = "ends after " + std::to_string(have) + " of " + std::to_string(out.size()) +
                      " bytes";
                break;
            }
            have += static_cast<std::size_t>(n);
        }
        // Reading to the end lets libzip compare the CRC; one more read reports a mismatch.
        if (why.empty()) {
            char extra;
            if (zip_fread(f, &extra, 1) < 0) why = zip_file_strerror(f);
        }
        zip_fclose(f);
        if (!why.empty())
            throw Error(ErrorKind::input,
                        where + ": '" + member + "' is corrupt in the archive: " + why);
        return out;
    }
};

Sh3fLibrary::Sh3fLibrary(const std::string& file) : archive_(std::make_unique<Archive>()) {
    archive_->file = file;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(ErrorKind::input, file + ": no such file");
    archive_->bytes = read_file(file);
    if (archive_->bytes.empty()) throw Error(ErrorKind::input, file + ": empty file");
    archive_->open();

    catalog_.file = file;
    const char* member = archive_->has(kCatalogMember)          ? kCatalogMember
                         : archive_->has(kDefaultCatalogMember) ? kDefaultCatalogMember
                                                                : nullptr;
    if (!member)
        throw Error(ErrorKind::format,
                    file + ": not a furniture library: no " + std::string(kCatalogMember));
    const std::map<std::string, std::string> props =
        with_context(file, [&] { return parse_properties(archive_->read(member, file), member); });
    if (archive_->has("LICENSE.TXT")) catalog_.license_text = archive_->read("LICENSE.TXT", file);

    std::map<int, Sh3fEntry> entries;
    for (const auto& [key, value] : props) {
        const auto hash = key.rfind('#');
        if (hash == std::string::npos) {
            // Catalog text is printed and written as it is read: names from input files rule
            // (io/text.h).
            if (key == "id") catalog_.id = sanitize_name(value);
            if (key == "name") catalog_.name = sanitize_name(value);
            if (key == "license") catalog_.license = sanitize_name(value);
            continue;
        }
        int n = 0;
        const char* first = key.data() + hash + 1;
        const char* last = key.data() + key.size();
        const auto r = std::from_chars(first, last, n);
        if (r.ec != std::errc() || r.ptr != last || n < 1)
            continue;  // "id" of the form "a#b": not a block key
        const std::string field = key.substr(0, hash);
        Sh3fEntry& e = entries[n];
        e.index = n;
        if (field == "id")
            e.id = sanitize_name(value);
        else if (field == "name")
            e.name = sanitize_name(value);
        else if (field == "category")
            e.catalog_category = sanitize_name(value);
        else if (field == "model")
            e.model = value;
        else if (field == "modelRotation")
            e.model_rotation = value;
        else if (field == "width")
            e.width = value;
        else if (field == "depth")
            e.depth = value;
        else if (field == "height")
            e.height = value;
        else if (field == "creator")
            e.creator = sanitize_name(value);
        else if (field == "multiPartModel")
            e.multi_part = parse_bool(value);
        else if (field == "doorOrWindow")
            e.door_or_window = parse_bool(value);
    }
    if (catalog_.license.empty()) {
        // Third-party libraries may name their licence in LICENSE.TXT only.
        std::istringstream in(catalog_.license_text);
        for (std::string line; std::getline(in, line);) {
            const std::string l = lower(line);
            if (l.find("license") == std::string::npos ||
                l.find("creative commons") == std::string::npos)
                continue;
            while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
                line.pop_back();
            std::size_t b = 0;
            while (b < line.size() && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
            catalog_.license = sanitize_name(line.substr(b));
            break;
        }
    }
    for (auto& [n, e] : entries) {
        if (e.id.empty() && e.model.empty() && e.name.empty()) continue;  // a stray key, no block
        e.category = furniture_category(e.name, e.catalog_category, e.door_or_window);
        catalog_.entries.push_back(std::move(e));
    }
    if (catalog_.entries.empty())
        throw Error(ErrorKind::format, file + ": the catalog lists no models");
}

Sh3fLibrary::~Sh3fLibrary() = default;

std::string Sh3fLibrary::read_member(const std::string& path) const {
    std::string member;
    if (!member_from_catalog(path, member))
        throw Error(ErrorKind::input, catalog_.file + ": member path '" + path +
                                          "' leaves the archive (absolute path, scheme or '..')");
    return archive_->read(member, catalog_.file);
}

namespace {

double box_gap(const Bounds& a, const Bounds& b) {
    Eigen::Vector3d d;
    for (int k = 0; k < 3; ++k) d[k] = std::max({0.0, a.min[k] - b.max[k], b.min[k] - a.max[k]});
    return d.norm();
}

/// Smallest distance between vertices of two meshes, each thinned to at most ~256 vertices (it
/// only ranks parts whose bounding boxes already meet).
double vertex_gap(const Mesh& a, const Mesh& b) {
    const Eigen::Index sa = std::max<Eigen::Index>(1, a.positions.rows() / 256);
    const Eigen::Index sb = std::max<Eigen::Index>(1, b.positions.rows() / 256);
    double best = 1e300;
    for (Eigen::Index i = 0; i < a.positions.rows(); i += sa)
        for (Eigen::Index j = 0; j < b.positions.rows(); j += sb)
            best = std::min(
                best, static_cast<double>((a.positions.row(i) - b.positions.row(j)).squaredNorm()));
    return std::sqrt(best);
}

}  // namespace

std::size_t merge_small_parts(Scene& scene, double min_share) {
    if (min_share <= 0) return 0;
    std::size_t merged = 0;
    // Areas and boxes in the scene frame; the vertex gap works on the local meshes, which is
    // exact for the baked parts of a library entry (identity transforms) and a ranking otherwise.
    std::vector<double> area;
    std::vector<Bounds> box;
    for (const Part& p : scene.parts) {
        area.push_back(surface_area(p));
        box.push_back(world_bounds(p));
    }
    while (scene.parts.size() > 1) {
        double total = 0;
        for (double a : area) total += a;
        std::size_t small = scene.parts.size();
        for (std::size_t i = 0; i < scene.parts.size(); ++i)
            if (area[i] < min_share * total &&
                (small == scene.parts.size() || area[i] < area[small]))
                small = i;
        if (small == scene.parts.size()) break;
        const Bounds& sb = box[small];
        // The part it touches (bounding boxes meet; closest vertices), else the nearest box.
        std::size_t target = scene.parts.size();
        double best_box = 1e300, best_vertex = 1e300;
        for (std::size_t j = 0; j < scene.parts.size(); ++j) {
            if (j == small) continue;
            const double g = box_gap(sb, box[j]);
            if (g > 0 && g >= best_box) continue;
            if (g == 0) {
                const double v = vertex_gap(scene.parts[small].mesh, scene.parts[j].mesh);
                if (best_box > 0 || v < best_vertex) {
                    best_box = 0;
                    best_vertex = v;
                    target = j;
                }
            } else {
                best_box = g;
                target = j;
            }
        }
        Part& t = scene.parts[target];
        const Eigen::Matrix4d small_to_target =
            t.transform.inverse() * scene.parts[small].transform;
        append_part_mesh(t, scene.parts[small], small_to_target);
        area[target] += area[small];
        box[target].extend(box[small]);
        scene.parts.erase(scene.parts.begin() + static_cast<std::ptrdiff_t>(small));
        area.erase(area.begin() + static_cast<std::ptrdiff_t>(small));
        box.erase(box.begin() + static_cast<std::ptrdiff_t>(small));
        ++merged;
    }
    return merged;
}

namespace {

/// Bakes  M * part.transform  into each part's vertices (normals by the inverse transpose, winding
/// kept front-facing), leaving identity transforms.
void bake(Scene& scene, const Eigen::Matrix4d& m) {
    for (Part& p : scene.parts) {
        const Eigen::Matrix4d full = m * p.transform;
        const Eigen::Matrix3d lin = full.block<3, 3>(0, 0);
        const Eigen::Vector3d t = full.block<3, 1>(0, 3);
        for (Eigen::Index v = 0; v < p.mesh.positions.rows(); ++v) {
            const Eigen::Vector3d x = p.mesh.positions.row(v).cast<double>().transpose();
            p.mesh.positions.row(v) = (lin * x + t).cast<float>().transpose();
        }
        if (p.mesh.normals.rows() == p.mesh.positions.rows()) {
            const Eigen::Matrix3d nm = lin.inverse().transpose();
            for (Eigen::Index v = 0; v < p.mesh.normals.rows(); ++v) {
                Eigen::Vector3d n = nm * p.mesh.normals.row(v).cast<double>().transpose();
                const double len = n.norm();
                if (len > 0) n /= len;
                p.mesh.normals.row(v) = n.cast<float>().transpose();
            }
        }
        if (lin.determinant() < 0) p.mesh.triangles.col(1).swap(p.mesh.triangles.col(2));
        p.transform = Eigen::Matrix4d::Identity();
    }
}

}  // namespace

Scene Sh3fLibrary::import_entry(int index, const ImportOptions& options) const {
    const std::string where = catalog_.file + "#" + std::to_string(index);
    const Sh3fEntry* e = catalog_.find(index);
    if (!e) {
        throw Error(ErrorKind::input, where + ": no entry " + std::to_string(index) +
                                          " (the catalog has " +
                                          std::to_string(catalog_.entries.size()) + " entries, " +
                                          std::to_string(catalog_.entries.front().index) + " to " +
                                          std::to_string(catalog_.entries.back().index) + ")");
    }
    if (e->model.empty())
        throw Error(ErrorKind::format,
                    where + ": the catalog names no model#" + std::to_string(index));
    const Sh3fPlacement placement = sh3f_placement(catalog_, *e);
    std::string member;
    if (!member_from_catalog(e->model, member))
        throw Error(ErrorKind::input, where + ": model path '" + e->model +
                                          "' leaves the archive (absolute path, scheme or '..')");
    if (!archive_->has(member))
        throw Error(ErrorKind::input, where + ": model '" + e->model + "' is not in the archive");

    MemoryModel model;
    model.label = where;
    model.path = member;
    model.bytes = archive_->read(member, where);
    model.read = [this, where](const std::string& path) {
        if (!is_safe_member_reference(path))
            throw Error(ErrorKind::input, where + ": reference '" + path + "' leaves the archive");
        return archive_->read(path, where);
    };
    Scene scene = import_scene_from_memory(model, options);

    // Sweet Home 3D: rotate, then scale the rotated bounding box to width x height x depth, then
    // put its bottom centre at the origin.
    Eigen::Matrix4d rot = Eigen::Matrix4d::Identity();
    rot.block<3, 3>(0, 0) = placement.rotation;
    Bounds b;
    for (const Part& p : scene.parts) {
        const Eigen::MatrixX3d w = world_positions(p);
        for (Eigen::Index v = 0; v < w.rows(); ++v)
            b.extend(placement.rotation * w.row(v).transpose());
    }
    const Eigen::Vector3d extent = b.size();
    Eigen::Matrix4d scale = Eigen::Matrix4d::Identity();
    for (int k = 0; k < 3; ++k)
        // A model flat along one axis (a rug) keeps its thickness along it.
        scale(k, k) = extent[k] > 1e-12 ? placement.size_m[k] / extent[k] : 1.0;
    Eigen::Matrix4d move = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d c = b.center();
    move.block<3, 1>(0, 3) =
        Eigen::Vector3d(-c.x() * scale(0, 0), -b.min.y() * scale(1, 1), -c.z() * scale(2, 2));
    bake(scene, move * scale * rot);
    for (Part& p : scene.parts) p.source = where + "#" + p.name;
    const std::size_t before = scene.parts.size();
    const std::size_t merged = merge_small_parts(scene, options.min_part_area_share);
    if (merged)
        spdlog::debug(
            "{}: {} of {} parts below {:.2g} % of the surface merged into their neighbours", where,
            merged, before, 100.0 * options.min_part_area_share);

    scene.source = where;
    scene.base_dir.clear();
    scene.unit_scale = 1.0;
    scene.up_axis = UpAxis::y;
    const std::string license = catalog_.license.empty()
                                    ? std::string("see LICENSE.TXT of ") + catalog_.file
                                    : catalog_.license;
    scene.copyright =
        (e->creator.empty() ? std::string() : e->creator + "; ") + catalog_.name + ", " + license;
    scene.metadata = {{"library", catalog_.name},
                      {"library_file", fs::path(catalog_.file).filename().string()},
                      {"entry", std::to_string(index)},
                      {"id", e->id},
                      {"name", e->name},
                      {"creator", e->creator},
                      {"license", license}};
    return scene;
}

// ---- the cache
// ------------------------------------------------------------------------------------

std::shared_ptr<const Sh3fLibrary> open_sh3f_library(const std::string& file) {
    struct Cached {
        std::string key;
        std::shared_ptr<const Sh3fLibrary> library;
    };
    static std::mutex mutex;
    static std::list<Cached> cache;   // most recent first
    constexpr std::size_t kKeep = 5;  // the five libraries of sweethome3d-furniture

    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    if (ec) throw Error(ErrorKind::input, file + ": no such file");
    const auto time = fs::last_write_time(file, ec).time_since_epoch().count();
    const std::string key = fs::absolute(file).lexically_normal().string() + "|" +
                            std::to_string(size) + "|" + std::to_string(time);
    {
        std::lock_guard<std::mutex> lock(mutex);
        for (auto it = cache.begin(); it != cache.end(); ++it) {
            if (it->key != key) continue;
            cache.splice(cache.begin(), cache, it);
            return cache.front().library;
        }
    }
    // Opened outside the lock: another thread may open the same file meanwhile; both are valid.
    auto library = std::make_shared<const Sh3fLibrary>(file);
    std::lock_guard<std::mutex> lock(mutex);
    cache.push_front({key, library});
    if (cache.size() > kKeep) cache.pop_back();
    return library;
}

Scene import_sh3f_entry(const std::string& address, const ImportOptions& options) {
    std::string file;
    int index = 0;
    if (!split_sh3f_address(address, file, index))
        throw Error(ErrorKind::usage, address + ": not a furniture-library address (LIB.sh3f#N)");
    const std::shared_ptr<const Sh3fLibrary> library = with_context(address, [&] {
        try {
            return open_sh3f_library(file);
        } catch (const Error& e) {
            // "LIB.sh3f#N: LIB.sh3f: ..." says the file twice; the message keeps one.
            const std::string m = e.what();
            if (m.rfind(file + ": ", 0) == 0) throw Error(e.kind(), m.substr(file.size() + 2));
            throw;
        }
    });
    return library->import_entry(index, options);
}

}  // namespace partasm::io
