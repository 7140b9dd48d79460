// Sweet Home 3D furniture libraries (.sh3f; Debian's sweethome3d-furniture): ZIP archives of OBJ
// models with their .mtl files and textures, a LICENSE.TXT, and PluginFurnitureCatalog.properties
// with one block of keys per model (id#N, name#N, category#N, model#N, modelRotation#N,
// width#N / depth#N / height#N in cm, creator#N, ...). One entry is addressed "LIB.sh3f#N",
// N the catalog's block number; io::import_scene accepts such addresses. docs/dataset.md.
// Sweet Home 3D's own archive (sweethome3d.jar of Debian's package sweethome3d) is read the same
// way: its default catalog, com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties, has the
// same keys, its models are members beside it, and its entries are "sweethome3d.jar#N".
//
// The archive is read into memory once and never extracted (libzip over a memory buffer, every
// member's size and CRC checked by libzip as it is read). Member paths obey the reference policy
// of glTF (io/uri_policy.h): no "..", no absolute path, no scheme, nothing outside the archive.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "io/import.h"
#include "io/scene.h"

namespace partasm::io {

/// One catalog block, as written (sizes and rotation are checked when the entry is placed).
struct Sh3fEntry {
    int index = 0;                 ///< N of the catalog's key#N
    std::string id;                ///< id#N ("Blend Swap CC-0#armchair"), unique across libraries
    std::string name;              ///< name#N ("Armchair")
    std::string catalog_category;  ///< category#N: a room ("Living room", "Lights", ...)
    std::string category;          ///< ours (furniture_category()), or empty: not furniture we use
    std::string model;           ///< model#N: the model's member path, archive-rooted ("/a/b.obj")
    std::string model_rotation;  ///< modelRotation#N: 9 numbers, row-major 3x3; empty: identity
    std::string width, depth, height;  ///< width#N, depth#N, height#N as written (cm)
    std::string creator;               ///< creator#N (attribution), may be empty
    bool multi_part = false;           ///< multiPartModel#N
    bool door_or_window = false;       ///< doorOrWindow#N
};

/// The catalog of a library.
struct Sh3fCatalog {
    std::string file;      ///< the .sh3f path as given
    std::string id, name;  ///< the library's id= and name=
    std::string license;   ///< license= of the catalog (e.g. "Public domain"); LICENSE.TXT's first
                           ///< line that names a licence when the catalog has none
    std::string license_text;        ///< LICENSE.TXT, or empty
    std::vector<Sh3fEntry> entries;  ///< in index order

    /// The entry with this index, or nullptr.
    const Sh3fEntry* find(int index) const;
};

/// How an entry is placed (Sweet Home 3D's placement): the model's vertices v (file units) go
/// to  S * R * v + t  in metres, Y up, front +Z, centred in x and z with its bottom at y = 0.
struct Sh3fPlacement {
    Eigen::Matrix3d rotation =
        Eigen::Matrix3d::Identity();  ///< modelRotation (row-major as written)
    Eigen::Vector3d size_m{0, 0, 0};  ///< width (x), height (y), depth (z), metres
};

/// Parses and checks an entry's rotation and size. Throws Error(format)
/// "<file>#<N>: malformed modelRotation '...'" (not 9 finite numbers, not a rotation within
/// 1e-3) or "...: width ... is not a positive size".
Sh3fPlacement sh3f_placement(const Sh3fCatalog& catalog, const Sh3fEntry& entry);

/// Our category of a catalog entry from its name and catalog category (the table in
/// docs/dataset.md): "chair", "table", "sofa", "bed", "storage", "lamp", or "" (not used).
std::string furniture_category(const std::string& name, const std::string& catalog_category,
                               bool door_or_window = false);

/// The category a data set gives a catalog entry outside ours (furniture_category() ""), kept by
/// `preprocess --all-categories` or named on its own: doors, windows, kitchens, appliances, plants
/// (scripts/real-bench.sh calls ../shared's models outside ours the same).
inline constexpr const char* kOtherCategory = "other";

/// Whether the path names a furniture library: extension .sh3f, or .jar (Sweet Home 3D's own
/// archive with its default catalog), any case.
bool is_sh3f_path(const std::string& path);

/// Splits "LIB.sh3f#N" (or "LIB.jar#N") into the library path and N. Returns false when
/// `address` is not of that form (no ".sh3f#" nor ".jar#"); throws Error(input) "<address>: entry
/// index '<x>' is not a number" when N is not a positive integer.
bool split_sh3f_address(const std::string& address, std::string& library, int& index);

/// A library read into memory: its catalog, and its entries as scenes.
class Sh3fLibrary {
public:
    /// Reads the archive and its catalog. Throws Error(input) when the file cannot be read,
    /// Error(format) "<file>: not a ZIP archive / truncated / corrupt ..." or "<file>: no
    /// PluginFurnitureCatalog.properties" for a bad archive or catalog (an archive with
    /// com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties instead, Sweet Home 3D's own,
    /// is read by that catalog).
    explicit Sh3fLibrary(const std::string& file);
    ~Sh3fLibrary();
    Sh3fLibrary(const Sh3fLibrary&) = delete;
    Sh3fLibrary& operator=(const Sh3fLibrary&) = delete;

    const Sh3fCatalog& catalog() const { return catalog_; }

    /// The placed entry: its model imported from the archive (options.split as for any file;
    /// the OBJ's o/g groups are the parts), rotated, scaled to width/height/depth in metres,
    /// centred in x/z, bottom at y = 0 (vertices baked, part transforms identity), small parts
    /// merged (options.min_part_area_share), materials and textures kept (textures embedded).
    /// Scene::source "<file>#N", unit_scale 1, up y, copyright = creator and licence, metadata
    /// = library, entry, id, name, creator, licence.
    ///
    /// Throws, every message starting with "<file>#<N>: ": Error(input) for an index that does
    /// not exist, a model path that is refused (".." or absolute) or missing from the archive,
    /// a member that cannot be read (corrupt, CRC mismatch); Error(format) for a malformed
    /// rotation or size, or a model that cannot be parsed.
    Scene import_entry(int index, const ImportOptions& options = {}) const;

    /// The bytes of one member (archive-rooted path, leading '/' allowed). Throws Error(input).
    std::string read_member(const std::string& path) const;

private:
    struct Archive;
    std::unique_ptr<Archive> archive_;
    Sh3fCatalog catalog_;
};

/// Opens a library through a small process-wide cache (the last few libraries opened, checked
/// against the file's size and modification time), so that importing many entries of one
/// library reads it once. Thread-safe. Throws as Sh3fLibrary's constructor.
std::shared_ptr<const Sh3fLibrary> open_sh3f_library(const std::string& file);

/// Imports "LIB.sh3f#N" (split_sh3f_address) through open_sh3f_library.
Scene import_sh3f_entry(const std::string& address, const ImportOptions& options = {});

/// Merges parts whose surface area is below `min_share` of the scene's total into the part they
/// touch or lie nearest to (smallest gap between bounding boxes, then between vertices), smallest
/// first, until every part is at or above the share or one part is left. Parts are in the scene
/// frame (transform applied). Returns the number of parts merged away.
std::size_t merge_small_parts(Scene& scene, double min_share);

}  // namespace partasm::io
