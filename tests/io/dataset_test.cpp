#include "io/dataset.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>

#include <hdf5.h>

#include "io/error.h"
#include "io/npy.h"
#include "io/npy_dict.h"
#include "io/sha256.h"
#include "tests/support/test_support.h"

namespace partasm::io {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

// A record with P parts and n points whose values are a function of (seed, index).
ShapeRecord make_record(const std::string& id, std::size_t p, std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    ShapeRecord r;
    r.shape_id = id;
    r.category = "chair";
    r.split = split_for_shape_id(id);
    r.source = "in/" + id + ".glb";
    for (std::size_t i = 0; i < p; ++i) {
        r.part_names.push_back("part_" + std::to_string(i));
        r.part_labels.push_back(i % 2 ? "leg" : "");
        PointMatrix pts(static_cast<Eigen::Index>(n), 3), nrm(static_cast<Eigen::Index>(n), 3);
        for (Eigen::Index k = 0; k < pts.size(); ++k) pts.data()[k] = u(rng);
        for (Eigen::Index k = 0; k < nrm.rows(); ++k) nrm.row(k) = pts.row(k).normalized();
        r.points.push_back(pts);
        r.normals.push_back(nrm);
    }
    r.poses = PoseMatrix::Zero(static_cast<Eigen::Index>(p), 7);
    for (Eigen::Index i = 0; i < r.poses.rows(); ++i) {
        r.poses(i, 0) = u(rng);
        r.poses(i, 3) = 1.0f;
    }
    for (std::size_t i = 0; i < p; ++i) r.equivalence.push_back(static_cast<std::int32_t>(i / 2));
    r.contacts = ContactMatrix::Zero(static_cast<Eigen::Index>(p * p), 4);
    if (p > 1) r.contacts.row(r.contact_row(0, 1)) << 1.0f, 0.1f, 0.2f, 0.3f;
    r.scale = 1.5;
    r.centre = Eigen::Vector3d(0.1, 0.2, 0.3);
    return r;
}

void expect_same(const ShapeRecord& a, const ShapeRecord& b) {
    EXPECT_EQ(a.shape_id, b.shape_id);
    EXPECT_EQ(a.part_names, b.part_names);
    EXPECT_EQ(a.part_labels, b.part_labels);
    EXPECT_EQ(a.equivalence, b.equivalence);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i)
        EXPECT_MATRIX_NEAR(a.points[i], b.points[i], 0.0);
    EXPECT_MATRIX_NEAR(a.poses, b.poses, 0.0);
    EXPECT_MATRIX_NEAR(a.contacts, b.contacts, 0.0);
    EXPECT_EQ(a.scale, b.scale);
    EXPECT_MATRIX_NEAR(a.centre, b.centre, 0.0);
}

int python(const std::string& script) {
    return test::run_shell("/usr/bin/python3 -c " + test::shell_quote(script)).exit_code;
}

bool have_h5py() { return python("import h5py, numpy") == 0; }

TEST(Hdf5Shard, RoundTripsRecords) {
    TempDir tmp;
    const std::vector<ShapeRecord> recs = {make_record("a/b c", 3, 50, 1),
                                           make_record("x", 1, 50, 2)};
    const std::string path = (tmp / "shard-00000.h5").string();
    write_hdf5_shard(path, recs, 0);
    EXPECT_EQ(hdf5_shard_size(path), 2u);
    const auto back = read_hdf5_shard(path);
    ASSERT_EQ(back.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) expect_same(recs[i], back[i]);
    EXPECT_EQ(back[0].category, "chair");
    EXPECT_EQ(back[0].source, "in/a/b c.glb");
    ASSERT_EQ(back[0].normals.size(), 3u);
    EXPECT_MATRIX_NEAR(back[0].normals[2], recs[0].normals[2], 0.0);
    expect_same(read_hdf5_shape(path, 1), recs[1]);
    // No temporary file is left beside the shard.
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(tmp.path())) ++files;
    EXPECT_EQ(files, 1u);
}

TEST(Hdf5Shard, IsByteIdenticalForTheSameRecords) {
    TempDir tmp;
    const std::vector<ShapeRecord> recs = {make_record("s0", 4, 100, 3),
                                           make_record("s1", 2, 100, 4)};
    write_hdf5_shard((tmp / "a.h5").string(), recs, 7);
    write_hdf5_shard((tmp / "b.h5").string(), recs, 7);
    EXPECT_EQ(test::read_text(tmp / "a.h5"), test::read_text(tmp / "b.h5"));
    EXPECT_EQ(sha256_files({(tmp / "a.h5").string()}), sha256_files({(tmp / "b.h5").string()}));
}

TEST(Hdf5Shard, RejectsGarbageAndInvalidRecords) {
    TempDir tmp;
    test::write_text(tmp / "bad.h5", "this is not hdf5");
    try {
        read_hdf5_shard((tmp / "bad.h5").string());
        FAIL() << "garbage shard was read";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
    }
    ShapeRecord r = make_record("bad", 2, 10, 5);
    r.poses.resize(1, 7);
    EXPECT_THROW(write_hdf5_shard((tmp / "x.h5").string(), {r}, 0), Error);
    EXPECT_FALSE(fs::exists(tmp / "x.h5"));
}

// A shard file holding only the two file attributes a reader looks at first, written with the
// HDF5 C API as an older or crafted writer would: `version` (int32) and `format`, a string of
// variable length (layout 1) or fixed length.
void write_header_only_shard(const std::string& path, std::int32_t version, bool vlen_format) {
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const hid_t v = H5Acreate2(file, "version", H5T_STD_I32LE, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(v, H5T_NATIVE_INT32, &version);
    H5Aclose(v);
    const hid_t str = H5Tcopy(H5T_C_S1);
    const char* text = "partasm-shard";
    H5Tset_size(str, vlen_format ? H5T_VARIABLE : std::strlen(text));
    const hid_t f = H5Acreate2(file, "format", str, scalar, H5P_DEFAULT, H5P_DEFAULT);
    if (vlen_format)
        H5Awrite(f, str, &text);
    else
        H5Awrite(f, str, text);
    H5Aclose(f);
    H5Tclose(str);
    H5Sclose(scalar);
    H5Fclose(file);
}

std::string read_error(const std::string& path) {
    try {
        (void)read_hdf5_shard(path);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
        return e.what();
    }
    ADD_FAILURE() << path << " was read";
    return "";
}

TEST(Hdf5Shard, RefusesVariableLengthStringsAndOtherLayouts) {
    TempDir tmp;
    // Layout 1, as partasm wrote it before 2026-12-17: refused before any string is read.
    const std::string old = (tmp / "old.h5").string();
    write_header_only_shard(old, 1, true);
    const std::string old_msg = read_error(old);
    EXPECT_NE(old_msg.find("shard layout 1"), std::string::npos) << old_msg;
    EXPECT_NE(old_msg.find("re-run partasm preprocess"), std::string::npos) << old_msg;
    // Layout 2 claimed, but a variable-length string inside: refused by its type alone.
    const std::string crafted = (tmp / "crafted.h5").string();
    write_header_only_shard(crafted, 2, true);
    const std::string crafted_msg = read_error(crafted);
    EXPECT_NE(crafted_msg.find("variable-length string"), std::string::npos) << crafted_msg;
    // A future layout.
    const std::string future = (tmp / "future.h5").string();
    write_header_only_shard(future, 9, false);
    EXPECT_NE(read_error(future).find("shard layout 9, this partasm reads layout 2"),
              std::string::npos);
    // No version attribute at all.
    const std::string bare = (tmp / "bare.h5").string();
    H5Fclose(H5Fcreate(bare.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    EXPECT_NE(read_error(bare).find("not a partasm shard"), std::string::npos);
}

TEST(Hdf5Shard, KeepsLongEmptyAndUtf8StringsExactly) {
    TempDir tmp;
    ShapeRecord r = make_record("chaise-longue_\xc3\xa9t\xc3\xa9", 3, 10, 8);
    r.part_names = {"", std::string(300, 'x'),
                    "d\xc3\xa9"
                    "coration"};
    r.part_labels = {"", "", ""};
    r.source = "";
    const std::string path = (tmp / "s.h5").string();
    write_hdf5_shard(path, {r}, 0);
    const ShapeRecord back = read_hdf5_shape(path, 0);
    EXPECT_EQ(back.shape_id, r.shape_id);
    EXPECT_EQ(back.part_names, r.part_names);
    EXPECT_EQ(back.part_labels, r.part_labels);
    EXPECT_EQ(back.source, "");
}

TEST(Hdf5Shard, ReadsWithH5pyAlone) {
    if (!have_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
    TempDir tmp;
    const std::string path = (tmp / "shard-00000.h5").string();
    write_hdf5_shard(path, {make_record("s0", 3, 20, 6)}, 0);
    const std::string script =
        "import h5py, numpy as np\n"
        "f = h5py.File('" +
        path +
        "', 'r')\n"
        "assert f.attrs['format'] == b'partasm-shard' and int(f.attrs['version']) == 2\n"
        "assert int(f.attrs['shape_count']) == 1\n"
        "assert [s.decode() for s in f['shape_ids'][()]] == ['s0']\n"
        "g = f['shapes/000000']\n"
        "assert g.attrs['shape_id'].decode() == 's0' and g.attrs['category'] == b'chair'\n"
        "assert g['points'].shape == (3, 20, 3) and g['points'].dtype == np.float32\n"
        "assert g['normals'].shape == (3, 20, 3)\n"
        "assert g['poses'].shape == (3, 7)\n"
        "assert g['equivalence'].dtype == np.int32 and list(g['equivalence'][()]) == [0, 0, 1]\n"
        "assert g['contacts'].shape == (3, 3, 4) and g['contacts'][0, 1, 0] == 1.0\n"
        "assert [s.decode() for s in g['part_names'][()]] == ['part_0', 'part_1', 'part_2']\n"
        "assert abs(float(g.attrs['scale']) - 1.5) < 1e-12 and g.attrs['centre'].shape == (3,)\n";
    EXPECT_EQ(python(script), 0) << script;
}

TEST(Npy, NumpyLoadsWithoutPickle) {
    if (python("import numpy") != 0) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
    TempDir tmp;
    const std::vector<float> f = {1.5f, -2.0f, 3.25f, 0.0f, 5.0f, 6.0f};
    test::write_text(tmp / "f.npy", encode_npy(f.data(), f.size(), {2, 3}));
    const std::vector<std::int32_t> i = {4, 5, 6};
    test::write_text(tmp / "i.npy", encode_npy(i.data(), i.size(), {3}));
    test::write_text(tmp / "s.npy", encode_npy_strings({"leg", "", "b\xc3\xa9"}));
    const std::string d = tmp.path().string();
    const std::string script =
        "import numpy as np\n"
        "f = np.load('" +
        d +
        "/f.npy', allow_pickle=False)\n"
        "assert f.shape == (2, 3) and f.dtype == np.float32 and f[1, 2] == 6.0 and f[0, 2] == "
        "3.25\n"
        "i = np.load('" +
        d +
        "/i.npy', allow_pickle=False)\n"
        "assert i.shape == (3,) and i.dtype == np.int32 and list(i) == [4, 5, 6]\n"
        "s = np.load('" +
        d +
        "/s.npy', allow_pickle=False)\n"
        "assert list(s) == ['leg', '', 'b\\u00e9'], s\n";
    EXPECT_EQ(python(script), 0) << script;
    // ... and our reader agrees.
    const NpyArray a = read_npy((tmp / "f.npy").string());
    EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
    EXPECT_EQ(a.values<float>(), f);
    EXPECT_EQ(read_npy((tmp / "s.npy").string()).strings(),
              (std::vector<std::string>{"leg", "", "b\xc3\xa9"}));
    EXPECT_THROW(read_npy((tmp / "i.npy").string()).values<float>(), Error);
}

TEST(Npy, RejectsTruncatedFiles) {
    const std::vector<double> v = {1.0, 2.0, 3.0};
    std::string bytes = encode_npy(v.data(), v.size(), {3});
    EXPECT_EQ(bytes.size() % 16, 8u) << "header must be 64-aligned: " << bytes.size();
    bytes.pop_back();
    EXPECT_THROW(decode_npy(bytes), Error);
    EXPECT_THROW(decode_npy("garbage"), Error);
}

TEST(DglLayout, RoundTripsShapes) {
    TempDir tmp;
    const std::vector<ShapeRecord> recs = {make_record("chair/0001", 3, 30, 8)};
    const auto files = write_dgl_shapes(tmp.path().string(), recs, {{{true, false, true},
                                                                     {false, false, false},
                                                                     {true, true, true}}});
    EXPECT_EQ(files, (std::vector<std::string>{
                         "shape_data/chair_0001_level3.npy",
                         "contact_points/pairs_with_contact_points_chair_0001_level3.npy"}));
    for (const auto& f : files) EXPECT_TRUE(fs::exists(tmp / f)) << f;
    expect_same(read_dgl_shape(tmp.path().string(), "chair/0001"), recs[0]);
    EXPECT_EQ(dgl_file_stem("chair/0001"), "chair_0001");
    // The dict DGL-Net reads: ids from 1, sym as given.
    const NpyDict d = read_npy_dict((tmp / files[0]).string());
    std::vector<std::int32_t> geo = npy_dict_at(d, "geo_part_ids", "t").values<std::int32_t>();
    for (std::size_t i = 0; i < geo.size(); ++i) EXPECT_EQ(geo[i], recs[0].equivalence[i] + 1);
    EXPECT_EQ(npy_dict_at(d, "sym", "t").values<float>(),
              (std::vector<float>{1, 0, 1, 0, 0, 0, 1, 1, 1}));
    EXPECT_EQ(npy_dict_at(d, "part_pcs", "t").shape, (std::vector<std::size_t>{3, 30, 3}));
}

TEST(NpyLayout, RoundTripsShapesOneFilePerField) {
    TempDir tmp;
    const std::vector<ShapeRecord> recs = {make_record("chair/0001", 3, 30, 8)};
    const auto files = write_npy_shapes(tmp.path().string(), recs);
    EXPECT_TRUE(fs::exists(tmp / "shape_data" / "chair_0001" / "part_pcs.npy"));
    for (const auto& f : files) EXPECT_TRUE(fs::exists(tmp / f)) << f;
    expect_same(read_npy_shape(tmp.path().string(), "chair/0001"), recs[0]);
}

TEST(Manifest, RoundTripsAndReaderFindsShapes) {
    TempDir tmp;
    const std::vector<ShapeRecord> recs = {make_record("s0", 2, 10, 9),
                                           make_record("s1", 3, 10, 10)};
    write_hdf5_shard((tmp / shard_name(0, DatasetFormat::hdf5)).string(), recs, 0);
    Manifest m;
    m.config_json = R"({"points": 10})";
    m.shards.push_back({0,
                        shard_name(0, DatasetFormat::hdf5),
                        {shard_name(0, DatasetFormat::hdf5)},
                        2,
                        sha256_files({(tmp / shard_name(0, DatasetFormat::hdf5)).string()})});
    for (std::size_t k = 0; k < recs.size(); ++k)
        m.shapes.push_back(
            {recs[k].shape_id, "chair", recs[k].split, recs[k].source, 0, k, recs[k].part_count()});
    m.input_count = 3;
    m.failure_count = 1;
    write_manifest((tmp / "manifest.json").string(), m);
    DatasetReader reader(tmp.path().string());
    EXPECT_EQ(reader.size(), 2u);
    EXPECT_EQ(reader.manifest().failure_count, 1u);
    EXPECT_EQ(reader.manifest().config_json, R"({"points":10})");
    expect_same(reader.read(1), recs[1]);
    EXPECT_TRUE(reader.verify().empty());
    // A corrupted shard fails its checksum.
    {
        std::string bytes = test::read_text(tmp / "shard-00000.h5");
        bytes[bytes.size() / 2] ^= 0x55;
        test::write_text(tmp / "shard-00000.h5", bytes);
    }
    EXPECT_EQ(reader.verify(), std::vector<std::string>{"shard-00000.h5"});
    // A new reader refuses to read from it (libhdf5 never sees the corrupt bytes); the reader
    // above checked the shard before it was spoilt and keeps reading it.
    DatasetReader fresh(tmp.path().string());
    try {
        (void)fresh.read(0);
        ADD_FAILURE() << "read a shard whose checksum does not match";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("shard-00000.h5: SHA-256 does not match"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Manifest, RefusesAnHdf5DataSetOfLayout1AndNamesTheFix) {
    TempDir tmp;
    Manifest m;
    m.config_json = "{}";
    m.version = 1;
    write_manifest((tmp / "manifest.json").string(), m);
    try {
        DatasetReader reader(tmp.path().string());
        ADD_FAILURE() << "read a layout-1 HDF5 data set";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("manifest.json: shard layout 1"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("re-run partasm preprocess"), std::string::npos);
    }
    // The npy layout (written as "dgl" until 2026-12-18) did not change: its layout-1 data sets
    // still read.
    for (DatasetFormat f : {DatasetFormat::dgl, DatasetFormat::npy}) {
        m.format = f;
        write_manifest((tmp / "manifest.json").string(), m);
        EXPECT_EQ(DatasetReader(tmp.path().string()).size(), 0u);
    }
}

TEST(Split, IsStableAndRoughly70_10_20) {
    EXPECT_EQ(split_for_shape_id("chair_0001"), split_for_shape_id("chair_0001"));
    EXPECT_EQ(fnv1a_64(""), 0xcbf29ce484222325ull);
    EXPECT_EQ(fnv1a_64("a"), 0xaf63dc4c8601ec8cull);  // published FNV-1a test vector
    std::size_t train = 0, val = 0, test = 0;
    for (int i = 0; i < 10000; ++i) {
        const std::string s = split_for_shape_id("shape_" + std::to_string(i));
        train += s == "train";
        val += s == "val";
        test += s == "test";
    }
    EXPECT_NEAR(train / 10000.0, 0.7, 0.03);
    EXPECT_NEAR(val / 10000.0, 0.1, 0.03);
    EXPECT_NEAR(test / 10000.0, 0.2, 0.03);
}

TEST(Sha256, MatchesKnownVector) {
    EXPECT_EQ(sha256_hex("abc"),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

}  // namespace
}  // namespace partasm::io
