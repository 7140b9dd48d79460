// Preprocessed datasets on disk: HDF5 shards of ShapeRecords (or DGL-Net style .npy files) and
// the manifest.json that lists them. Layout: docs/dataset.md, section "preprocess".
//
// Every file is written atomically (temporary file in the same folder + rename), so a reader or
// a killed writer never leaves a truncated shard behind, and the same records give
// byte-identical files (no timestamps, fixed HDF5 format version bounds).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <array>
#include <nlohmann/json_fwd.hpp>

#include "io/shape_record.h"

namespace partasm::io {

enum class DatasetFormat {
    hdf5,  ///< shard-NNNNN.h5, one group per shape
    dgl,   ///< DGL-Net's layout: shape_data/<stem>_level3.npy, one pickled dict per shape
    npy,   ///< the same arrays pickle-free: shape_data/<stem>/<field>.npy, one file per field
};

/// Parses "hdf5" / "dgl" / "npy"; throws Error(usage) otherwise.
DatasetFormat parse_dataset_format(const std::string& text);
const char* to_string(DatasetFormat format);

/// Version of the shard layout written to every shard and the manifest. 2 (2026-12-17): every
/// HDF5 string fixed-length; 1: variable-length strings, no longer read (re-run preprocess).
inline constexpr int kDatasetLayoutVersion = 2;

/// The longest string a shard may hold (an attribute or one element of a string dataset).
inline constexpr std::size_t kMaxStringBytes = 65536;

// ---- stable hashing and checksums --------------------------------------------------------------

/// 64-bit FNV-1a of the bytes (stable across machines and runs).
std::uint64_t fnv1a_64(std::string_view bytes);

/// The split a shape id falls in when none is given: fnv1a_64(id) % 100 in [0, 70) "train",
/// [70, 80) "val", [80, 100) "test".
std::string split_for_shape_id(const std::string& shape_id);

// ---- shards -------------------------------------------------------------------------------------

/// "shard-00003.h5" (hdf5) or "shard-00003" (dgl, npy: the shard's name in the manifest).
std::string shard_name(std::size_t shard_index, DatasetFormat format);

/// Writes the records to one HDF5 shard at `path`, atomically. Records are validated first.
/// Throws Error(format) for an invalid record, Error(output) when the file cannot be written.
void write_hdf5_shard(const std::string& path, const std::vector<ShapeRecord>& records,
                      std::size_t shard_index);

/// Number of shapes in an HDF5 shard. Throws Error(input) / Error(format).
std::size_t hdf5_shard_size(const std::string& path);
/// Shape `slot` (0-based position in the shard) of an HDF5 shard.
ShapeRecord read_hdf5_shape(const std::string& path, std::size_t slot);
/// All shapes of an HDF5 shard, in slot order.
std::vector<ShapeRecord> read_hdf5_shard(const std::string& path);

/// File name stem used for a shape in the dgl and npy layouts (and in their split lists): the id
/// with every character outside [A-Za-z0-9._-] replaced by '_'.
std::string dgl_file_stem(const std::string& shape_id);

/// DGL-Net's `sym` of one record: per part, mirror symmetry in its canonical x, y, z
/// (pipeline/geometry/reflection_symmetry.h).
using PartSymmetry = std::vector<std::array<bool, 3>>;

/// Writes the records in DGL-Net's layout under `root` (each file atomically): per shape
/// shape_data/<stem>_level3.npy (a pickled dict, io/npy_dict.h: part_pcs, part_poses, part_ids,
/// geo_part_ids, sym, and partasm's part_normals, part_names, part_labels, normalization) and
/// contact_points/pairs_with_contact_points_<stem>_level3.npy. `symmetry[k]` is record k's
/// `sym` (empty: all zeros, unknown). Returns the files written, relative to root, in a fixed
/// order. Throws Error(format) / Error(output).
std::vector<std::string> write_dgl_shapes(const std::string& root,
                                          const std::vector<ShapeRecord>& records,
                                          const std::vector<PartSymmetry>& symmetry = {});
/// Reads one shape of the dgl layout back (points, poses, equivalence, contacts, names, labels,
/// normalization).
ShapeRecord read_dgl_shape(const std::string& root, const std::string& shape_id);

/// Writes the records in the pickle-free npy layout (shape_data/<stem>/<field>.npy and the same
/// contact file); as write_dgl_shapes.
std::vector<std::string> write_npy_shapes(const std::string& root,
                                          const std::vector<ShapeRecord>& records);
/// Reads one shape of the npy layout back.
ShapeRecord read_npy_shape(const std::string& root, const std::string& shape_id);

// ---- manifest -----------------------------------------------------------------------------------

struct ManifestShard {
    std::size_t index = 0;
    std::string name;                ///< shard_name(): "shard-00003.h5" or "shard-00003"
    std::vector<std::string> files;  ///< files relative to the dataset folder
    std::size_t shape_count = 0;
    std::string sha256;  ///< sha256_files(files)
};

/// Where a shape of a furniture library (io/sh3f_library.h) came from, kept with the data set
/// for attribution. Empty library: the shape is not from one.
struct ShapeAttribution {
    std::string library;   ///< the library's file name ("BlendSwap-CC-0.sh3f")
    int entry = 0;         ///< the catalog's block number N
    std::string entry_id;  ///< the catalog's id#N
    std::string name;      ///< name#N
    std::string creator;   ///< creator#N
    std::string license;   ///< the library's licence
};

/// The "attribution" object of manifest.json and of the shard sidecars, both ways; the reader
/// throws nlohmann::json::exception on a missing or mistyped field.
nlohmann::json attribution_to_json(const ShapeAttribution& a);
ShapeAttribution attribution_from_json(const nlohmann::json& j);

struct ManifestShape {
    std::string id;
    std::string category;
    std::string split;  ///< "train", "val", "test"
    std::string source;
    std::size_t shard = 0;  ///< ManifestShard::index
    std::size_t slot = 0;   ///< position in the shard
    std::size_t part_count = 0;
    ShapeAttribution attribution;  ///< written as "attribution" only when library is set
};

/// manifest.json of a dataset folder.
struct Manifest {
    int version = kDatasetLayoutVersion;
    DatasetFormat format = DatasetFormat::hdf5;
    /// The configuration the dataset was made with, as a JSON object text (written verbatim,
    /// re-indented); "{}" when none.
    std::string config_json = "{}";
    std::vector<ManifestShard> shards;  ///< by index
    std::vector<ManifestShape> shapes;  ///< in input order
    std::size_t input_count = 0;        ///< inputs seen
    std::size_t failure_count = 0;      ///< inputs skipped (failures.jsonl)

    std::size_t count_split(const std::string& split) const;
};

/// Writes manifest.json (keys sorted, 2-space indent: deterministic) atomically.
void write_manifest(const std::string& path, const Manifest& manifest);
/// Reads manifest.json. Throws Error(input) when unreadable, Error(format) when malformed.
Manifest read_manifest(const std::string& path);

/// Reads a preprocessed dataset folder through its manifest (what the trainer uses).
class DatasetReader {
public:
    /// Opens `dir`/manifest.json. Throws Error(input) / Error(format).
    explicit DatasetReader(const std::string& dir);

    const Manifest& manifest() const { return manifest_; }
    const std::string& dir() const { return dir_; }
    /// Number of shapes (manifest order).
    std::size_t size() const { return manifest_.shapes.size(); }
    /// Shape i in manifest order. Throws Error(input/format) when its shard is missing or bad.
    /// The first read from a shard checks the shard's files against the SHA-256 in the manifest
    /// (Error(format) on a mismatch), so that a corrupt file never reaches libhdf5, which is not
    /// hardened against one (it can loop forever on a corrupt global heap: docs/dataset.md).
    ShapeRecord read(std::size_t i) const;
    /// Manifest indices of the shapes in a split ("train", "val", "test"), in manifest order.
    std::vector<std::size_t> indices(const std::string& split) const;
    /// Recomputes every shard's checksum; returns the names of shards that do not match.
    std::vector<std::string> verify() const;

private:
    void check_shard(std::size_t shard) const;

    std::string dir_;
    Manifest manifest_;
    struct Checked;  ///< the shards whose checksum matched, behind a mutex (read() is const)
    std::shared_ptr<Checked> checked_;
};

}  // namespace partasm::io
