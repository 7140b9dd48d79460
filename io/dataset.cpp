// Dataset folders: manifest, HDF5 shards, DGL-Net arrays, splits and checksums.
#include "io/dataset.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/npy.h"
#include "io/npy_dict.h"
#include "io/sha256.h"

namespace partasm::io {

namespace fs = std::filesystem;
using nlohmann::json;

DatasetFormat parse_dataset_format(const std::string& text) {
    if (text == "hdf5") return DatasetFormat::hdf5;
    if (text == "dgl") return DatasetFormat::dgl;
    if (text == "npy") return DatasetFormat::npy;
    throw Error(ErrorKind::usage, "unknown dataset format '" + text + "' (hdf5, dgl, npy)");
}

const char* to_string(DatasetFormat format) {
    switch (format) {
        case DatasetFormat::hdf5: return "hdf5";
        case DatasetFormat::dgl: return "dgl";
        case DatasetFormat::npy: return "npy";
    }
    return "hdf5";
}

// ---- hashing ------------------------------------------------------------------------------------

std::uint64_t fnv1a_64(std::string_view bytes) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h;
}

std::string split_for_shape_id(const std::string& shape_id) {
    const std::uint64_t bucket = fnv1a_64(shape_id) % 100;
    return bucket < 70 ? "train" : bucket < 80 ? "val" : "test";
}

std::string shard_name(std::size_t shard_index, DatasetFormat format) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "shard-%05zu", shard_index);
    return format == DatasetFormat::hdf5 ? std::string(buf) + ".h5" : std::string(buf);
}

// ---- HDF5 ---------------------------------------------------------------------------------------

namespace {

// HDF5's own error stack printing is switched off once; failures become partasm::Error with the
// file name, from the return codes.
void silence_hdf5() {
    static std::once_flag once;
    std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class H5Handle {
public:
    H5Handle() = default;
    H5Handle(hid_t id, herr_t (*close)(hid_t), ErrorKind kind, const std::string& what)
        : id_(id), close_(close) {
        if (id_ < 0) throw Error(kind, what);
    }
    ~H5Handle() { reset(); }
    H5Handle(H5Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
    H5Handle& operator=(H5Handle&& o) noexcept {
        if (this != &o) {
            reset();
            id_ = o.id_;
            close_ = o.close_;
            o.id_ = H5I_INVALID_HID;
        }
        return *this;
    }
    H5Handle(const H5Handle&) = delete;
    H5Handle& operator=(const H5Handle&) = delete;
    hid_t get() const { return id_; }
    operator hid_t() const { return id_; }
    /// Closes now and reports failure (closing a file flushes it).
    herr_t close() {
        herr_t rc = 0;
        if (id_ >= 0) rc = close_(id_);
        id_ = H5I_INVALID_HID;
        return rc;
    }

private:
    void reset() {
        if (id_ >= 0) close_(id_);
        id_ = H5I_INVALID_HID;
    }
    hid_t id_ = H5I_INVALID_HID;
    herr_t (*close_)(hid_t) = nullptr;
};

void check(herr_t rc, ErrorKind kind, const std::string& what) {
    if (rc < 0) throw Error(kind, what);
}

// What to say of a shard or manifest of another layout version.
std::string shard_version_message(const std::string& path, int version) {
    if (version >= 1 && version < kDatasetLayoutVersion)
        return fmt::format(
            "{}: shard layout {} (variable-length strings), which this partasm no longer reads; "
            "re-run partasm preprocess to write layout {}",
            path, version, kDatasetLayoutVersion);
    return fmt::format("{}: shard layout {}, this partasm reads layout {}", path, version,
                       kDatasetLayoutVersion);
}

// Fixed-length UTF-8 string type of `size` bytes (at least 1), padded with NULs. Layout 2 stores
// every string this way: variable-length strings live in HDF5's global heap, whose reader in
// libhdf5 1.10 crashes or loops on a corrupt heap (tests/fuzz/upstream/README.md).
H5Handle string_type(std::size_t size, ErrorKind kind, const std::string& ctx) {
    H5Handle t(H5Tcopy(H5T_C_S1), H5Tclose, kind, ctx + ": string type");
    check(H5Tset_size(t, std::max<std::size_t>(size, 1)), kind, ctx + ": string type");
    check(H5Tset_strpad(t, H5T_STR_NULLPAD), kind, ctx + ": string type");
    check(H5Tset_cset(t, H5T_CSET_UTF8), kind, ctx + ": string type");
    return t;
}

/// Writes a shard into an open HDF5 file; `ctx` is the target path for messages.
class ShardWriter {
public:
    ShardWriter(hid_t file, const std::string& ctx) : file_(file), ctx_(ctx) {
        // No modification times on any object: the same records give the same bytes.
        dcpl_ =
            H5Handle(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, ErrorKind::output, ctx + ": plist");
        check(H5Pset_obj_track_times(dcpl_, false), ErrorKind::output, ctx + ": plist");
        gcpl_ = H5Handle(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, ErrorKind::output, ctx + ": plist");
        check(H5Pset_obj_track_times(gcpl_, false), ErrorKind::output, ctx + ": plist");
    }

    H5Handle group(hid_t parent, const std::string& name) {
        return H5Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl_, H5P_DEFAULT), H5Gclose,
                        ErrorKind::output, ctx_ + ": cannot create group " + name);
    }

    void dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type,
                 const std::vector<hsize_t>& dims, const void* data) {
        H5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                       H5Sclose, ErrorKind::output, ctx_ + ": dataspace " + name);
        H5Handle d(
            H5Dcreate2(parent, name.c_str(), file_type, space, H5P_DEFAULT, dcpl_, H5P_DEFAULT),
            H5Dclose, ErrorKind::output, ctx_ + ": cannot create dataset " + name);
        hsize_t total = 1;
        for (hsize_t v : dims) total *= v;
        if (total > 0)
            check(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), ErrorKind::output,
                  ctx_ + ": cannot write dataset " + name);
    }

    // A (values.size(),) dataset of fixed-length strings as long as the longest value.
    void strings(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
        std::size_t width = 1;
        for (const std::string& v : values) width = std::max(width, v.size());
        std::vector<char> buf(values.size() * width, '\0');
        for (std::size_t i = 0; i < values.size(); ++i)
            std::memcpy(buf.data() + i * width, values[i].data(), values[i].size());
        H5Handle type = string_type(width, ErrorKind::output, ctx_);
        dataset(parent, name, type, type, {values.size()}, buf.data());
    }

    void attr(hid_t obj, const std::string& name, const std::string& value) {
        H5Handle type = string_type(value.size(), ErrorKind::output, ctx_);
        std::string padded = value;
        if (padded.empty()) padded.push_back('\0');
        attr(obj, name, type, type, {}, padded.data());
    }

    void attr(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type,
              const std::vector<hsize_t>& dims, const void* data) {
        H5Handle space(dims.empty()
                           ? H5Screate(H5S_SCALAR)
                           : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                       H5Sclose, ErrorKind::output, ctx_ + ": dataspace");
        H5Handle a(H5Acreate2(obj, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose, ErrorKind::output, ctx_ + ": cannot create attribute " + name);
        check(H5Awrite(a, mem_type, data), ErrorKind::output,
              ctx_ + ": cannot write attribute " + name);
    }

    void shape(hid_t parent, const std::string& name, const ShapeRecord& r) {
        H5Handle g = group(parent, name);
        const hsize_t p = r.part_count(), n = r.points_per_part();
        attr(g, "shape_id", r.shape_id);
        attr(g, "category", r.category);
        attr(g, "split", r.split);
        attr(g, "source", r.source);
        attr(g, "scale", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &r.scale);
        attr(g, "centre", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, r.centre.data());
        std::vector<float> buf(p * n * 3);
        for (std::size_t i = 0; i < p; ++i)
            std::memcpy(buf.data() + i * n * 3, r.points[i].data(), n * 3 * sizeof(float));
        dataset(g, "points", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {p, n, 3}, buf.data());
        if (!r.normals.empty()) {
            for (std::size_t i = 0; i < p; ++i)
                std::memcpy(buf.data() + i * n * 3, r.normals[i].data(), n * 3 * sizeof(float));
            dataset(g, "normals", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {p, n, 3}, buf.data());
        }
        dataset(g, "poses", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {p, 7}, r.poses.data());
        dataset(g, "equivalence", H5T_STD_I32LE, H5T_NATIVE_INT32, {p}, r.equivalence.data());
        dataset(g, "contacts", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {p, p, 4}, r.contacts.data());
        strings(g, "part_names", r.part_names);
        strings(g, "part_labels", r.part_labels);
    }

    hid_t file_;
    std::string ctx_;
    H5Handle dcpl_, gcpl_;
};

std::string slot_name(std::size_t slot) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06zu", slot);
    return buf;
}

// ---- reading ------------------------------------------------------------------------------------

class ShardReader {
public:
    explicit ShardReader(const std::string& path) : path_(path) {
        silence_hdf5();
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) throw Error(ErrorKind::input, path + ": no such shard");
        file_ = H5Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                         ErrorKind::format, path + ": not an HDF5 file");
        // The layout version first: it is a number, and an older layout's strings are the
        // variable-length kind this reader does not touch.
        if (H5Aexists(file_, "version") <= 0)
            throw Error(ErrorKind::format, path + ": not a partasm shard (no version attribute)");
        std::int32_t version = 0;
        read_attr(file_, "version", H5T_NATIVE_INT32, &version);
        if (version != kDatasetLayoutVersion)
            throw Error(ErrorKind::format, shard_version_message(path, version));
        const std::string fmt = read_string_attr(file_, "format");
        if (fmt != "partasm-shard") throw Error(ErrorKind::format, path + ": not a partasm shard");
    }

    std::size_t size() {
        std::int64_t n = 0;
        read_attr(file_, "shape_count", H5T_NATIVE_INT64, &n);
        return static_cast<std::size_t>(n);
    }

    ShapeRecord shape(std::size_t slot) {
        const std::string name = "shapes/" + slot_name(slot);
        H5Handle g(H5Gopen2(file_, name.c_str(), H5P_DEFAULT), H5Gclose, ErrorKind::format,
                   path_ + ": no shape " + name);
        ShapeRecord r;
        r.shape_id = read_string_attr(g, "shape_id");
        r.category = read_string_attr(g, "category");
        r.split = read_string_attr(g, "split");
        r.source = read_string_attr(g, "source");
        read_attr(g, "scale", H5T_NATIVE_DOUBLE, &r.scale);
        read_attr(g, "centre", H5T_NATIVE_DOUBLE, r.centre.data(), 3);
        // Every dataset's extent is checked before anything is allocated (io/shape_record.h).
        const std::vector<hsize_t> pd = dataset_dims(g, "points");
        if (pd.size() != 3 || pd[2] != 3)
            throw Error(ErrorKind::format, path_ + ": " + name + "/points is not P x n x 3");
        if (pd[0] == 0 || pd[0] > kMaxShapeParts || pd[1] == 0 || pd[1] > kMaxPointsPerPart ||
            pd[0] * pd[1] > kMaxShapePoints)
            throw Error(ErrorKind::format,
                        fmt::format("{}: {}/points is {} x {} x 3, over the limits (at most {} "
                                    "parts, {} points per part, {} points per shape)",
                                    path_, name, pd[0], pd[1], kMaxShapeParts, kMaxPointsPerPart,
                                    kMaxShapePoints));
        const std::size_t p = pd[0], n = pd[1];
        const std::vector<float> pts = read_floats(g, name, "points", pd);
        r.points.resize(p);
        for (std::size_t i = 0; i < p; ++i) {
            r.points[i].resize(static_cast<Eigen::Index>(n), 3);
            std::memcpy(r.points[i].data(), pts.data() + i * n * 3, n * 3 * sizeof(float));
        }
        if (H5Lexists(g, "normals", H5P_DEFAULT) > 0) {
            const std::vector<float> nrm = read_floats(g, name, "normals", pd);
            r.normals.resize(p);
            for (std::size_t i = 0; i < p; ++i) {
                r.normals[i].resize(static_cast<Eigen::Index>(n), 3);
                std::memcpy(r.normals[i].data(), nrm.data() + i * n * 3, n * 3 * sizeof(float));
            }
        }
        std::vector<float> poses = read_floats(g, name, "poses", {p, 7});
        r.poses = Eigen::Map<PoseMatrix>(poses.data(), static_cast<Eigen::Index>(p), 7);
        std::vector<float> contacts = read_floats(g, name, "contacts", {p, p, 4});
        r.contacts =
            Eigen::Map<ContactMatrix>(contacts.data(), static_cast<Eigen::Index>(p * p), 4);
        {
            expect_dims(g, name, "equivalence", {p});
            H5Handle d = open_dataset(g, "equivalence");
            r.equivalence.resize(p);
            check(H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.equivalence.data()),
                  ErrorKind::format, path_ + ": cannot read equivalence");
        }
        expect_dims(g, name, "part_names", {p});
        expect_dims(g, name, "part_labels", {p});
        r.part_names = read_strings(g, "part_names");
        r.part_labels = read_strings(g, "part_labels");
        try {
            validate_shape_record(r);
        } catch (const Error& e) {
            throw e.with_context(path_);
        }
        return r;
    }

private:
    H5Handle open_dataset(hid_t g, const std::string& name) {
        return H5Handle(H5Dopen2(g, name.c_str(), H5P_DEFAULT), H5Dclose, ErrorKind::format,
                        path_ + ": missing dataset " + name);
    }

    std::vector<hsize_t> dataset_dims(hid_t g, const std::string& name) {
        H5Handle d = open_dataset(g, name);
        H5Handle space(H5Dget_space(d), H5Sclose, ErrorKind::format, path_ + ": " + name);
        const int rank = H5Sget_simple_extent_ndims(space);
        if (rank < 0 || rank > 8)
            throw Error(ErrorKind::format, path_ + ": " + name + ": bad rank");
        std::vector<hsize_t> dims(static_cast<std::size_t>(rank), 0);
        H5Sget_simple_extent_dims(space, dims.data(), nullptr);
        return dims;
    }

    // Error(format) unless dataset `name` of shape group `shape` has exactly the extent `want`.
    void expect_dims(hid_t g, const std::string& shape, const std::string& name,
                     const std::vector<hsize_t>& want) {
        const std::vector<hsize_t> dims = dataset_dims(g, name);
        if (dims != want)
            throw Error(ErrorKind::format,
                        fmt::format("{}: {}/{} is [{}], expected [{}]", path_, shape, name,
                                    fmt::join(dims, " x "), fmt::join(want, " x ")));
    }

    // The floats of dataset `name`, whose extent must be `want` (bounded by the caller).
    std::vector<float> read_floats(hid_t g, const std::string& shape, const std::string& name,
                                   const std::vector<hsize_t>& want) {
        expect_dims(g, shape, name, want);
        hsize_t total = 1;
        for (hsize_t v : want) total *= v;
        std::vector<float> out(total);
        H5Handle d = open_dataset(g, name);
        if (total > 0)
            check(H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                  ErrorKind::format, path_ + ": cannot read " + name);
        return out;
    }

    // The byte width of a string datatype, which must be fixed-length and at most
    // kMaxStringBytes wide; Error(format) naming `what` otherwise.
    std::size_t fixed_string_width(hid_t type, const std::string& what) {
        if (H5Tget_class(type) != H5T_STRING)
            throw Error(ErrorKind::format, path_ + ": " + what + " is not a string");
        if (H5Tis_variable_str(type) != 0)
            throw Error(ErrorKind::format, path_ + ": " + what +
                                               " is a variable-length string (not shard layout " +
                                               std::to_string(kDatasetLayoutVersion) + ")");
        const std::size_t width = H5Tget_size(type);
        if (width == 0 || width > kMaxStringBytes)
            throw Error(ErrorKind::format,
                        fmt::format("{}: {} is a string of {} bytes (at most {})", path_, what,
                                    width, kMaxStringBytes));
        return width;
    }

    // `count` fixed-length strings of `width` bytes, NUL-padded, from `buf`.
    static std::vector<std::string> split_strings(const std::vector<char>& buf, std::size_t count,
                                                  std::size_t width) {
        std::vector<std::string> out;
        out.reserve(count);
        for (std::size_t i = 0; i < count; ++i) {
            const char* b = buf.data() + i * width;
            out.emplace_back(b, strnlen(b, width));
        }
        return out;
    }

    // Dataset `name`, whose extent the caller has checked, as strings.
    std::vector<std::string> read_strings(hid_t g, const std::string& name) {
        H5Handle d = open_dataset(g, name);
        H5Handle type(H5Dget_type(d), H5Tclose, ErrorKind::format, path_ + ": " + name);
        const std::size_t width = fixed_string_width(type, name);
        H5Handle space(H5Dget_space(d), H5Sclose, ErrorKind::format, path_ + ": " + name);
        const hssize_t n = H5Sget_simple_extent_npoints(space);
        if (n < 0 || static_cast<std::size_t>(n) > kMaxShapeParts)
            throw Error(ErrorKind::format, path_ + ": " + name + ": bad extent");
        if (n == 0) return {};
        std::vector<char> buf(static_cast<std::size_t>(n) * width, '\0');
        H5Handle mem = string_type(width, ErrorKind::format, path_);
        check(H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), ErrorKind::format,
              path_ + ": cannot read " + name);
        return split_strings(buf, static_cast<std::size_t>(n), width);
    }

    std::string read_string_attr(hid_t obj, const std::string& name) {
        H5Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, ErrorKind::format,
                   path_ + ": missing attribute " + name);
        H5Handle type(H5Aget_type(a), H5Tclose, ErrorKind::format, path_ + ": " + name);
        const std::size_t width = fixed_string_width(type, "attribute " + name);
        H5Handle space(H5Aget_space(a), H5Sclose, ErrorKind::format, path_ + ": " + name);
        if (H5Sget_simple_extent_npoints(space) != 1)
            throw Error(ErrorKind::format, path_ + ": attribute " + name + " is not one string");
        std::vector<char> buf(width, '\0');
        H5Handle mem = string_type(width, ErrorKind::format, path_);
        check(H5Aread(a, mem, buf.data()), ErrorKind::format,
              path_ + ": cannot read attribute " + name);
        return split_strings(buf, 1, width).front();
    }

    // Reads an attribute of exactly `count` elements into `out` (sized for them).
    void read_attr(hid_t obj, const std::string& name, hid_t mem_type, void* out,
                   hssize_t count = 1) {
        H5Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, ErrorKind::format,
                   path_ + ": missing attribute " + name);
        H5Handle space(H5Aget_space(a), H5Sclose, ErrorKind::format, path_ + ": " + name);
        if (H5Sget_simple_extent_npoints(space) != count)
            throw Error(ErrorKind::format, fmt::format("{}: attribute {} does not hold {} value{}",
                                                       path_, name, count, count == 1 ? "" : "s"));
        check(H5Aread(a, mem_type, out), ErrorKind::format,
              path_ + ": cannot read attribute " + name);
    }

    std::string path_;
    H5Handle file_;
};

}  // namespace

void write_hdf5_shard(const std::string& path, const std::vector<ShapeRecord>& records,
                      std::size_t shard_index) {
    silence_hdf5();
    for (const ShapeRecord& r : records) validate_shape_record(r);
    StagedFile staged(path);
    const std::string& tmp = staged.temp_path();
    {
        H5Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose, ErrorKind::output, path + ": plist");
        check(H5Pset_obj_track_times(fcpl, false), ErrorKind::output, path + ": plist");
        H5Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, ErrorKind::output, path + ": plist");
        // Fixed bounds: the file format does not change with the library that writes it.
        check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18), ErrorKind::output,
              path + ": plist");
        H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl, fapl), H5Fclose,
                      ErrorKind::output, path + ": cannot create " + tmp);
        {
            ShardWriter w(file, path);
            w.attr(file, "format", "partasm-shard");
            const std::int32_t version = kDatasetLayoutVersion;
            w.attr(file, "version", H5T_STD_I32LE, H5T_NATIVE_INT32, {}, &version);
            const std::int64_t index = static_cast<std::int64_t>(shard_index);
            const std::int64_t count = static_cast<std::int64_t>(records.size());
            w.attr(file, "shard_index", H5T_STD_I64LE, H5T_NATIVE_INT64, {}, &index);
            w.attr(file, "shape_count", H5T_STD_I64LE, H5T_NATIVE_INT64, {}, &count);
            std::vector<std::string> ids;
            for (const ShapeRecord& r : records) ids.push_back(r.shape_id);
            w.strings(file, "shape_ids", ids);
            H5Handle shapes = w.group(file, "shapes");
            for (std::size_t k = 0; k < records.size(); ++k)
                w.shape(shapes, slot_name(k), records[k]);
        }
        check(file.close(), ErrorKind::output, path + ": cannot close " + tmp);
    }
    staged.commit();
}

std::size_t hdf5_shard_size(const std::string& path) { return ShardReader(path).size(); }

ShapeRecord read_hdf5_shape(const std::string& path, std::size_t slot) {
    ShardReader r(path);
    if (slot >= r.size())
        throw Error(ErrorKind::format, path + ": no slot " + std::to_string(slot));
    return r.shape(slot);
}

std::vector<ShapeRecord> read_hdf5_shard(const std::string& path) {
    ShardReader r(path);
    std::vector<ShapeRecord> out;
    const std::size_t n = r.size();
    for (std::size_t k = 0; k < n; ++k) out.push_back(r.shape(k));
    return out;
}

// ---- dgl layout ---------------------------------------------------------------------------------

std::string dgl_file_stem(const std::string& shape_id) {
    std::string s = shape_id;
    for (char& c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-'))
            c = '_';
    if (s.empty() || s[0] == '.') s = "_" + s;
    return s;
}

namespace {

std::string npy_shape_dir(const std::string& id) { return "shape_data/" + dgl_file_stem(id); }
std::string dgl_shape_file(const std::string& id) {
    return "shape_data/" + dgl_file_stem(id) + "_level3.npy";
}
std::string dgl_contact_file(const std::string& id) {
    return "contact_points/pairs_with_contact_points_" + dgl_file_stem(id) + "_level3.npy";
}

}  // namespace

std::vector<std::string> write_npy_shapes(const std::string& root,
                                          const std::vector<ShapeRecord>& records) {
    std::vector<std::string> files;
    std::error_code ec;
    fs::create_directories(fs::path(root) / "contact_points", ec);
    for (const ShapeRecord& r : records) {
        validate_shape_record(r);
        const std::size_t p = r.part_count(), n = r.points_per_part();
        const std::string dir = npy_shape_dir(r.shape_id);
        fs::create_directories(fs::path(root) / dir, ec);
        if (ec)
            throw Error(ErrorKind::output, root + "/" + dir + ": cannot create: " + ec.message());
        const auto put = [&](const std::string& rel, const std::string& bytes) {
            write_file_atomic((fs::path(root) / rel).string(), bytes);
            files.push_back(rel);
        };
        std::vector<float> pts(p * n * 3);
        for (std::size_t i = 0; i < p; ++i)
            std::memcpy(pts.data() + i * n * 3, r.points[i].data(), n * 3 * sizeof(float));
        put(dir + "/part_pcs.npy", encode_npy(pts.data(), pts.size(), {p, n, 3}));
        if (!r.normals.empty()) {
            for (std::size_t i = 0; i < p; ++i)
                std::memcpy(pts.data() + i * n * 3, r.normals[i].data(), n * 3 * sizeof(float));
            put(dir + "/part_normals.npy", encode_npy(pts.data(), pts.size(), {p, n, 3}));
        }
        put(dir + "/part_poses.npy", encode_npy(r.poses.data(), p * 7, {p, 7}));
        put(dir + "/geo_part_ids.npy", encode_npy(r.equivalence.data(), p, {p}));
        put(dir + "/part_names.npy", encode_npy_strings(r.part_names));
        put(dir + "/part_labels.npy", encode_npy_strings(r.part_labels));
        const double norm[4] = {r.scale, r.centre.x(), r.centre.y(), r.centre.z()};
        put(dir + "/normalization.npy", encode_npy(norm, 4, {4}));
        put(dgl_contact_file(r.shape_id), encode_npy(r.contacts.data(), p * p * 4, {p, p, 4}));
    }
    return files;
}

ShapeRecord read_npy_shape(const std::string& root, const std::string& shape_id) {
    const fs::path base(root);
    const std::string dir = npy_shape_dir(shape_id);
    ShapeRecord r;
    r.shape_id = shape_id;
    const NpyArray pcs = read_npy((base / dir / "part_pcs.npy").string());
    if (pcs.shape.size() != 3 || pcs.shape[2] != 3)
        throw Error(ErrorKind::format, root + "/" + dir + "/part_pcs.npy: not P x n x 3");
    const std::size_t p = pcs.shape[0], n = pcs.shape[1];
    if (p > kMaxShapeParts || n > kMaxPointsPerPart || p * n > kMaxShapePoints)
        throw Error(ErrorKind::format, root + "/" + dir + "/part_pcs.npy: " + std::to_string(p) +
                                           " x " + std::to_string(n) +
                                           " x 3 is over the limits of io/shape_record.h");
    const std::vector<float> pts = pcs.values<float>();
    r.points.resize(p);
    for (std::size_t i = 0; i < p; ++i) {
        r.points[i].resize(static_cast<Eigen::Index>(n), 3);
        std::memcpy(r.points[i].data(), pts.data() + i * n * 3, n * 3 * sizeof(float));
    }
    std::vector<float> poses = read_npy((base / dir / "part_poses.npy").string()).values<float>();
    r.poses = Eigen::Map<PoseMatrix>(poses.data(), static_cast<Eigen::Index>(poses.size() / 7), 7);
    r.equivalence = read_npy((base / dir / "geo_part_ids.npy").string()).values<std::int32_t>();
    std::vector<float> c = read_npy((base / dgl_contact_file(shape_id)).string()).values<float>();
    r.contacts = Eigen::Map<ContactMatrix>(c.data(), static_cast<Eigen::Index>(c.size() / 4), 4);
    r.part_names = read_npy((base / dir / "part_names.npy").string()).strings();
    r.part_labels = read_npy((base / dir / "part_labels.npy").string()).strings();
    const std::vector<double> norm =
        read_npy((base / dir / "normalization.npy").string()).values<double>();
    if (norm.size() == 4) {
        r.scale = norm[0];
        r.centre = Eigen::Vector3d(norm[1], norm[2], norm[3]);
    }
    validate_shape_record(r);
    return r;
}

std::vector<std::string> write_dgl_shapes(const std::string& root,
                                          const std::vector<ShapeRecord>& records,
                                          const std::vector<PartSymmetry>& symmetry) {
    PARTASM_ASSERT(symmetry.empty() || symmetry.size() == records.size(),
                   "write_dgl_shapes: one symmetry list per record");
    std::vector<std::string> files;
    std::error_code ec;
    for (const char* d : {"shape_data", "contact_points"}) {
        fs::create_directories(fs::path(root) / d, ec);
        if (ec) throw Error(ErrorKind::output, root + "/" + d + ": cannot create: " + ec.message());
    }
    for (std::size_t k = 0; k < records.size(); ++k) {
        const ShapeRecord& r = records[k];
        validate_shape_record(r);
        const std::size_t p = r.part_count(), n = r.points_per_part();
        NpyDict dict;
        std::vector<float> pts(p * n * 3);
        for (std::size_t i = 0; i < p; ++i)
            std::memcpy(pts.data() + i * n * 3, r.points[i].data(), n * 3 * sizeof(float));
        dict.emplace_back("part_pcs", make_npy_array(pts.data(), pts.size(), {p, n, 3}));
        dict.emplace_back("part_poses", make_npy_array(r.poses.data(), p * 7, {p, 7}));
        // part_ids: semantic ids, 1.. by first appearance of each label in the shape, 0 for a
        // part without a label. geo_part_ids: equivalence ids from 1 (DGL-Net's match_ids
        // scans ids 1 and up and leaves 0 unmatched).
        std::vector<std::int32_t> sem(p), geo(p);
        std::vector<std::string> seen;
        for (std::size_t i = 0; i < p; ++i) {
            geo[i] = r.equivalence[i] + 1;
            if (r.part_labels[i].empty()) continue;
            auto it = std::find(seen.begin(), seen.end(), r.part_labels[i]);
            if (it == seen.end()) it = seen.insert(seen.end(), r.part_labels[i]);
            sem[i] = static_cast<std::int32_t>(it - seen.begin()) + 1;
        }
        dict.emplace_back("part_ids", make_npy_array(sem.data(), p, {p}));
        dict.emplace_back("geo_part_ids", make_npy_array(geo.data(), p, {p}));
        std::vector<float> sym(p * 3, 0.0f);
        if (!symmetry.empty()) {
            PARTASM_ASSERT(symmetry[k].size() == p, "write_dgl_shapes: one symmetry per part");
            for (std::size_t i = 0; i < p; ++i)
                for (int a = 0; a < 3; ++a) sym[i * 3 + a] = symmetry[k][i][a] ? 1.0f : 0.0f;
        }
        dict.emplace_back("sym", make_npy_array(sym.data(), sym.size(), {p, 3}));
        if (!r.normals.empty()) {
            for (std::size_t i = 0; i < p; ++i)
                std::memcpy(pts.data() + i * n * 3, r.normals[i].data(), n * 3 * sizeof(float));
            dict.emplace_back("part_normals", make_npy_array(pts.data(), pts.size(), {p, n, 3}));
        }
        dict.emplace_back("part_names", make_npy_strings(r.part_names));
        dict.emplace_back("part_labels", make_npy_strings(r.part_labels));
        const double norm[4] = {r.scale, r.centre.x(), r.centre.y(), r.centre.z()};
        dict.emplace_back("normalization", make_npy_array(norm, 4, {4}));
        const std::string file = dgl_shape_file(r.shape_id);
        write_file_atomic((fs::path(root) / file).string(), encode_npy_dict(dict));
        files.push_back(file);
        const std::string contacts = dgl_contact_file(r.shape_id);
        write_file_atomic((fs::path(root) / contacts).string(),
                          encode_npy(r.contacts.data(), p * p * 4, {p, p, 4}));
        files.push_back(contacts);
    }
    return files;
}

ShapeRecord read_dgl_shape(const std::string& root, const std::string& shape_id) {
    const fs::path base(root);
    const std::string path = (base / dgl_shape_file(shape_id)).string();
    const NpyDict dict = read_npy_dict(path);
    ShapeRecord r;
    r.shape_id = shape_id;
    const NpyArray& pcs = npy_dict_at(dict, "part_pcs", path);
    if (pcs.shape.size() != 3 || pcs.shape[2] != 3)
        throw Error(ErrorKind::format, path + ": part_pcs is not P x n x 3");
    const std::size_t p = pcs.shape[0], n = pcs.shape[1];
    if (p > kMaxShapeParts || n > kMaxPointsPerPart || p * n > kMaxShapePoints)
        throw Error(ErrorKind::format, path + ": part_pcs " + std::to_string(p) + " x " +
                                           std::to_string(n) +
                                           " x 3 is over the limits of io/shape_record.h");
    const auto clouds = [&](const NpyArray& a, const char* name) {
        if (a.shape != std::vector<std::size_t>{p, n, 3})
            throw Error(ErrorKind::format, path + ": " + name + " is not P x n x 3");
        const std::vector<float> v = a.values<float>();
        std::vector<PointMatrix> out(p);
        for (std::size_t i = 0; i < p; ++i) {
            out[i].resize(static_cast<Eigen::Index>(n), 3);
            std::memcpy(out[i].data(), v.data() + i * n * 3, n * 3 * sizeof(float));
        }
        return out;
    };
    r.points = clouds(pcs, "part_pcs");
    if (const NpyArray* nrm = npy_dict_find(dict, "part_normals")) r.normals = clouds(*nrm, "part_normals");
    std::vector<float> poses = npy_dict_at(dict, "part_poses", path).values<float>();
    r.poses = Eigen::Map<PoseMatrix>(poses.data(), static_cast<Eigen::Index>(poses.size() / 7), 7);
    for (std::int32_t g : npy_dict_at(dict, "geo_part_ids", path).values<std::int32_t>()) {
        if (g < 1) throw Error(ErrorKind::format, path + ": geo_part_ids below 1");
        r.equivalence.push_back(g - 1);
    }
    std::vector<float> c = read_npy((base / dgl_contact_file(shape_id)).string()).values<float>();
    r.contacts = Eigen::Map<ContactMatrix>(c.data(), static_cast<Eigen::Index>(c.size() / 4), 4);
    r.part_names = npy_dict_at(dict, "part_names", path).strings();
    r.part_labels = npy_dict_at(dict, "part_labels", path).strings();
    const std::vector<double> norm = npy_dict_at(dict, "normalization", path).values<double>();
    if (norm.size() == 4) {
        r.scale = norm[0];
        r.centre = Eigen::Vector3d(norm[1], norm[2], norm[3]);
    }
    validate_shape_record(r);
    return r;
}

// ---- manifest -----------------------------------------------------------------------------------

std::size_t Manifest::count_split(const std::string& split) const {
    std::size_t n = 0;
    for (const ManifestShape& s : shapes) n += s.split == split;
    return n;
}

json attribution_to_json(const ShapeAttribution& a) {
    return {{"library", a.library}, {"entry", a.entry},     {"entry_id", a.entry_id},
            {"name", a.name},       {"creator", a.creator}, {"license", a.license}};
}

ShapeAttribution attribution_from_json(const json& j) {
    return {j.at("library").get<std::string>(),  j.at("entry").get<int>(),
            j.at("entry_id").get<std::string>(), j.at("name").get<std::string>(),
            j.at("creator").get<std::string>(),  j.at("license").get<std::string>()};
}

void write_manifest(const std::string& path, const Manifest& m) {
    json j;
    j["format"] = "partasm-dataset";
    j["version"] = m.version;
    j["shard_format"] = to_string(m.format);
    try {
        j["config"] = json::parse(m.config_json);
    } catch (const json::exception& e) {
        throw Error(ErrorKind::output, path + ": configuration is not JSON: " + e.what());
    }
    json shards = json::array();
    for (const ManifestShard& s : m.shards)
        shards.push_back({{"index", s.index},
                          {"name", s.name},
                          {"files", s.files},
                          {"shape_count", s.shape_count},
                          {"sha256", s.sha256}});
    j["shards"] = shards;
    json shapes = json::array();
    for (const ManifestShape& s : m.shapes) {
        json x = {{"id", s.id},
                  {"category", s.category},
                  {"split", s.split},
                  {"source", s.source},
                  {"shard", s.shard},
                  {"slot", s.slot},
                  {"part_count", s.part_count}};
        const ShapeAttribution& a = s.attribution;
        if (!a.library.empty()) x["attribution"] = attribution_to_json(a);
        shapes.push_back(x);
    }
    j["shapes"] = shapes;
    j["counts"] = {{"inputs", m.input_count},     {"shapes", m.shapes.size()},
                   {"failed", m.failure_count},   {"train", m.count_split("train")},
                   {"val", m.count_split("val")}, {"test", m.count_split("test")},
                   {"shards", m.shards.size()}};
    write_file_atomic(path, j.dump(2) + "\n");
}

Manifest read_manifest(const std::string& path) {
    const std::string text = read_file(path);
    Manifest m;
    try {
        const json j = json::parse(text);
        if (j.value("format", "") != "partasm-dataset")
            throw Error(ErrorKind::format, path + ": not a partasm dataset manifest");
        m.version = j.at("version").get<int>();
        m.format = parse_dataset_format(j.at("shard_format").get<std::string>());
        // Layout 1 differs from 2 only in the HDF5 shards' strings: a dgl data set of either
        // version reads alike.
        if (m.version != kDatasetLayoutVersion &&
            !(m.version == 1 && m.format != DatasetFormat::hdf5))
            throw Error(ErrorKind::format, shard_version_message(path, m.version));
        m.config_json = j.at("config").dump();
        for (const json& s : j.at("shards"))
            m.shards.push_back({s.at("index").get<std::size_t>(), s.at("name").get<std::string>(),
                                s.at("files").get<std::vector<std::string>>(),
                                s.at("shape_count").get<std::size_t>(),
                                s.at("sha256").get<std::string>()});
        for (const json& s : j.at("shapes")) {
            m.shapes.push_back({s.at("id").get<std::string>(),
                                s.at("category").get<std::string>(),
                                s.at("split").get<std::string>(),
                                s.at("source").get<std::string>(),
                                s.at("shard").get<std::size_t>(),
                                s.at("slot").get<std::size_t>(),
                                s.at("part_count").get<std::size_t>(),
                                {}});
            if (const auto a = s.find("attribution"); a != s.end())
                m.shapes.back().attribution = attribution_from_json(*a);
        }
        m.input_count = j.at("counts").at("inputs").get<std::size_t>();
        m.failure_count = j.at("counts").at("failed").get<std::size_t>();
    } catch (const json::exception& e) {
        throw Error(ErrorKind::format, path + ": " + e.what());
    } catch (const Error& e) {
        if (e.kind() == ErrorKind::usage) throw Error(ErrorKind::format, path + ": " + e.what());
        throw;
    }
    return m;
}

struct DatasetReader::Checked {
    std::mutex mutex;
    std::set<std::size_t> shards;
};

DatasetReader::DatasetReader(const std::string& dir)
    : dir_(dir),
      manifest_(read_manifest((fs::path(dir) / "manifest.json").string())),
      checked_(std::make_shared<Checked>()) {}

void DatasetReader::check_shard(std::size_t shard) const {
    std::lock_guard<std::mutex> lock(checked_->mutex);
    if (checked_->shards.count(shard)) return;
    for (const ManifestShard& s : manifest_.shards) {
        if (s.index != shard || s.sha256.empty()) continue;
        std::vector<std::string> paths;
        for (const std::string& f : s.files) paths.push_back((fs::path(dir_) / f).string());
        if (sha256_files(paths) != s.sha256)
            throw Error(ErrorKind::format,
                        (fs::path(dir_) / s.name).string() +
                            ": SHA-256 does not match manifest.json (corrupt or replaced)");
    }
    checked_->shards.insert(shard);
}

ShapeRecord DatasetReader::read(std::size_t i) const {
    PARTASM_ASSERT(i < manifest_.shapes.size(), "DatasetReader::read: index out of range");
    const ManifestShape& s = manifest_.shapes[i];
    check_shard(s.shard);
    ShapeRecord r;
    if (manifest_.format == DatasetFormat::hdf5) {
        r = read_hdf5_shape((fs::path(dir_) / shard_name(s.shard, DatasetFormat::hdf5)).string(),
                            s.slot);
    } else {
        // Data sets written as "dgl" before 2026-12-18 hold the npy layout: read what is there.
        const bool dict = manifest_.format == DatasetFormat::dgl &&
                          (fs::exists(fs::path(dir_) / dgl_shape_file(s.id)) ||
                           !fs::exists(fs::path(dir_) / npy_shape_dir(s.id)));
        r = dict ? read_dgl_shape(dir_, s.id) : read_npy_shape(dir_, s.id);
        r.category = s.category;
        r.split = s.split;
        r.source = s.source;
    }
    if (r.shape_id != s.id)
        throw Error(ErrorKind::format, dir_ + ": shard " + std::to_string(s.shard) + " slot " +
                                           std::to_string(s.slot) + " holds '" + r.shape_id +
                                           "', the manifest says '" + s.id + "'");
    return r;
}

std::vector<std::size_t> DatasetReader::indices(const std::string& split) const {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < manifest_.shapes.size(); ++i)
        if (manifest_.shapes[i].split == split) out.push_back(i);
    return out;
}

std::vector<std::string> DatasetReader::verify() const {
    std::vector<std::string> bad;
    for (const ManifestShard& s : manifest_.shards) {
        std::vector<std::string> paths;
        for (const std::string& f : s.files) paths.push_back((fs::path(dir_) / f).string());
        try {
            if (sha256_files(paths) != s.sha256) bad.push_back(s.name);
        } catch (const Error&) {
            bad.push_back(s.name);
        }
    }
    return bad;
}

}  // namespace partasm::io
