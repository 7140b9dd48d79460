// End-to-end tests of `partasm preprocess` (through the executable, as users run it).
#include "pipeline/batch/preprocess.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/dataset.h"
#include "io/npy.h"
#include "io/sha256.h"
#include "pipeline/batch/distributed.h"
#include "tests/pipeline/preprocess_fixtures.h"

namespace partasm::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::shell_quote;
using test::TempDir;

constexpr const char* kSmall = " -n 64 --progress none -q";

/// Every plain file under dir (relative path -> bytes), hidden files excluded.
std::map<std::string, std::string> tree(const fs::path& dir) {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (!e.is_regular_file() || e.path().filename().string()[0] == '.') continue;
        out[e.path().lexically_relative(dir).string()] = test::read_text(e.path());
    }
    return out;
}

void expect_same_tree(const fs::path& a, const fs::path& b) {
    const auto ta = tree(a), tb = tree(b);
    std::vector<std::string> na, nb;
    for (const auto& [k, v] : ta) na.push_back(k);
    for (const auto& [k, v] : tb) nb.push_back(k);
    ASSERT_EQ(na, nb) << a << " and " << b << " hold different files";
    for (const auto& [k, v] : ta)
        EXPECT_TRUE(v == tb.at(k)) << k << " differs between " << a << " and " << b;
}

std::vector<json> read_jsonl(const fs::path& p) {
    std::vector<json> out;
    std::istringstream in(test::read_text(p));
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) out.push_back(json::parse(line));
    return out;
}

test::RunResult preprocess(const fs::path& in, const fs::path& out, const std::string& extra = "") {
    return test::run_partasm("preprocess " + shell_quote(in.string()) + " --out-dir " +
                             shell_quote(out.string()) + kSmall + " " + extra);
}

bool have_h5py() {
    return test::run_shell("/usr/bin/python3 -c 'import h5py, numpy'").exit_code == 0;
}

TEST(Preprocess, WritesShardsThatH5pyReads) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 5);
    const auto r = preprocess(tmp / "in", tmp / "ds", "--shard-size 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("5 of 5 shapes written"), std::string::npos) << r.out;
    const json m = json::parse(test::read_text(tmp / "ds" / "manifest.json"));
    EXPECT_EQ(m["format"], "partasm-dataset");
    EXPECT_EQ(m["counts"]["shapes"], 5);
    EXPECT_EQ(m["counts"]["failed"], 0);
    EXPECT_EQ(m["shards"].size(), 3u);
    EXPECT_EQ(m["config"]["points"], 64);
    EXPECT_EQ(m["shapes"][0]["id"], "chair/chair_000");
    EXPECT_EQ(m["shapes"][0]["category"], "chair");
    EXPECT_EQ(m["shapes"][0]["split"], io::split_for_shape_id("chair/chair_000"));
    EXPECT_EQ(m["shards"][0]["sha256"],
              io::sha256_files({(tmp / "ds" / "shard-00000.h5").string()}));
    EXPECT_TRUE(test::read_text(tmp / "ds" / "failures.jsonl").empty());

    io::DatasetReader reader((tmp / "ds").string());
    ASSERT_EQ(reader.size(), 5u);
    const io::ShapeRecord rec = reader.read(4);
    EXPECT_EQ(rec.shape_id, "chair/chair_004");
    EXPECT_EQ(rec.part_count(), 10u);
    EXPECT_EQ(rec.points_per_part(), 64u);
    EXPECT_EQ(rec.part_labels[1], "leg");
    EXPECT_TRUE(reader.verify().empty());

    if (!have_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
    const std::string script =
        "import h5py, json, numpy as np, sys\n"
        "d = sys.argv[1]\n"
        "m = json.load(open(d + '/manifest.json'))\n"
        "s = m['shapes'][2]\n"
        "f = h5py.File(d + '/' + m['shards'][s['shard']]['name'], 'r')\n"
        "g = f['shapes/%06d' % s['slot']]\n"
        "assert g.attrs['shape_id'].decode() == s['id'], g.attrs['shape_id']\n"
        "P = s['part_count']\n"
        "assert g['points'].shape == (P, 64, 3) and g['points'].dtype == np.float32\n"
        "assert g['normals'].shape == (P, 64, 3)\n"
        "assert g['poses'].shape == (P, 7)\n"
        "q = g['poses'][:, 3:]\n"
        "assert np.allclose(np.linalg.norm(q, axis=1), 1, atol=1e-5)\n"
        "assert g['equivalence'].shape == (P,) and g['equivalence'].dtype == np.int32\n"
        "c = g['contacts'][()]\n"
        "assert c.shape == (P, P, 4) and c[..., 0].sum() > 0 and (c[..., 0] == c[..., 0].T).all()\n"
        "assert len(g['part_names']) == P and g['part_labels'][1] == b'leg'\n"
        "assert float(g.attrs['scale']) > 0 and g.attrs['centre'].shape == (3,)\n";
    const auto py = test::run_shell("/usr/bin/python3 -c " + shell_quote(script) + " " +
                                    shell_quote((tmp / "ds").string()));
    EXPECT_EQ(py.exit_code, 0) << py.err;
}

TEST(Preprocess, RecordsCorruptInputsAndFinishesTheRest) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 3);
    test::write_text(tmp / "in" / "chair" / "garbage.glb", "definitely not a GLB file");
    {
        const std::string glb = test::read_text(tmp / "in" / "chair" / "chair_000.glb");
        test::write_text(tmp / "in" / "chair" / "truncated.glb", glb.substr(0, glb.size() / 2));
    }
    test::write_text(tmp / "in" / "chair" / "empty.obj", "");
    test::write_text(tmp / "in" / "notes.txt.md", "ignored: not a model");
    // 12 parts, over --max-parts 10.
    {
        io::Scene big = test::make_chair(5);
        for (int k = 0; k < 2; ++k) {
            io::Part extra = big.parts[1];
            extra.name = "extra_" + std::to_string(k);
            extra.transform(0, 3) += 2.0 + k;
            big.parts.push_back(extra);
        }
        io::export_scene(big, (tmp / "in" / "chair" / "big.glb").string());
    }
    const auto r = preprocess(tmp / "in", tmp / "ds", "--max-parts 10 --shard-size 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto failures = read_jsonl(tmp / "ds" / "failures.jsonl");
    std::map<std::string, std::string> stage_of;
    for (const json& f : failures) {
        stage_of[fs::path(f["file"].get<std::string>()).filename().string()] = f["stage"];
        EXPECT_FALSE(f["reason"].get<std::string>().empty());
        EXPECT_FALSE(f["kind"].get<std::string>().empty());
    }
    EXPECT_EQ(stage_of.size(), 4u) << test::read_text(tmp / "ds" / "failures.jsonl");
    EXPECT_EQ(stage_of["garbage.glb"], "import");
    EXPECT_EQ(stage_of["truncated.glb"], "import");
    EXPECT_EQ(stage_of["empty.obj"], "import");
    EXPECT_EQ(stage_of["big.glb"], "parts");
    io::DatasetReader reader((tmp / "ds").string());
    EXPECT_EQ(reader.size(), 3u);
    EXPECT_EQ(reader.manifest().failure_count, 4u);
    EXPECT_EQ(reader.manifest().input_count, 7u);
    for (std::size_t i = 0; i < reader.size(); ++i) EXPECT_EQ(reader.read(i).part_count(), 10u);

    // --strict turns the same run into a failure; nothing usable at all is a failure too.
    // Either way the run ends with exactly one error line: the count, the failures file and the
    // first failure, whose kind gives the exit code (docs/cli.md "Batches").
    const auto one_error_line = [](const std::string& err) {
        std::size_t n = 0;
        for (std::size_t at = 0; (at = err.find("partasm: error: ", at)) != std::string::npos; ++at)
            ++n;
        return n == 1;
    };
    const auto strict = preprocess(tmp / "in", tmp / "ds2", "--max-parts 10 --strict");
    EXPECT_EQ(strict.exit_code, 2) << strict.err;  // the first failure is a malformed file
    EXPECT_TRUE(one_error_line(strict.err)) << strict.err;
    EXPECT_NE(strict.err.find("4 of 7 inputs failed"), std::string::npos) << strict.err;
    EXPECT_NE(strict.err.find("failures.jsonl"), std::string::npos) << strict.err;
    EXPECT_TRUE(fs::exists(tmp / "ds2" / "manifest.json"));  // the batch still ran to its end
    TempDir bad;
    fs::create_directories(bad / "in");
    test::write_text(bad / "in" / "x.glb", "garbage");
    const auto none = preprocess(bad / "in", bad / "ds");
    EXPECT_EQ(none.exit_code, 2) << none.out << none.err;
    EXPECT_TRUE(one_error_line(none.err)) << none.err;
    EXPECT_NE(none.err.find("x.glb: truncated GLB"), std::string::npos) << none.err;
}

TEST(Preprocess, IsByteIdenticalAcrossRunsAndThreadCounts) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 4, 6);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "a", "--shard-size 3 --threads 1").exit_code, 0);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "b", "--shard-size 3 --threads 2").exit_code, 0);
    expect_same_tree(tmp / "a", tmp / "b");
}

TEST(Preprocess, KillNineThenResumeEqualsAnUninterruptedRun) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 8, 6);
    const std::string args = "preprocess " + shell_quote((tmp / "in").string()) + " --out-dir " +
                             shell_quote((tmp / "killed").string()) +
                             " --shard-size 1 -n 128 --progress none";
    const auto full = test::run_partasm("preprocess " + shell_quote((tmp / "in").string()) +
                                        " --out-dir " + shell_quote((tmp / "full").string()) +
                                        " --shard-size 1 -n 128 --progress none -q");
    ASSERT_EQ(full.exit_code, 0) << full.err;
    // Start, wait for the second finished shard, kill -9 (no chance to clean up).
    const std::string script =
        shell_quote(test::executable()) + " " + args + " -q & pid=$!; i=0; " + "while [ ! -e " +
        shell_quote((tmp / "killed" / "shard-00001.json").string()) +
        " ] && [ $i -lt 3000 ]; do sleep 0.005; i=$((i+1)); done; kill -9 $pid; wait $pid; "
        "echo status=$?";
    const auto killed = test::run_shell(script);
    EXPECT_NE(killed.out.find("status=137"), std::string::npos)
        << "the run should have been killed mid-way: " << killed.out << killed.err;
    EXPECT_FALSE(fs::exists(tmp / "killed" / "manifest.json")) << "killed before the end";
    // Whatever is on disk is complete: every shard that exists is a readable HDF5 shard.
    for (const auto& e : fs::directory_iterator(tmp / "killed"))
        if (e.path().extension() == ".h5")
            EXPECT_NO_THROW(io::read_hdf5_shard(e.path().string())) << e.path();
    const auto resumed = test::run_partasm(args + " --resume");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("finished already"), std::string::npos) << resumed.err;
    expect_same_tree(tmp / "full", tmp / "killed");
}

TEST(Preprocess, ResumeRedoesShardsWhoseInputsChanged) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 4, 3);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "ds", "--shard-size 1").exit_code, 0);
    // Same configuration, other files: one sorts first (shifting every shard), two are gone.
    fs::remove(tmp / "in" / "chair" / "chair_001.glb");
    fs::remove(tmp / "in" / "chair" / "chair_002.glb");
    io::export_scene(test::make_chair(9, 3), (tmp / "in" / "chair" / "aaa.glb").string());
    const auto r = preprocess(tmp / "in", tmp / "ds", "--shard-size 1 --resume");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(preprocess(tmp / "in", tmp / "fresh", "--shard-size 1").exit_code, 0);
    expect_same_tree(tmp / "fresh", tmp / "ds");
}

TEST(Preprocess, ResumeRefusesAnotherConfiguration) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 2, 3);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "ds").exit_code, 0);
    const auto r =
        test::run_partasm("preprocess " + shell_quote((tmp / "in").string()) + " --out-dir " +
                          shell_quote((tmp / "ds").string()) + " -n 32 --resume -q");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("different configuration"), std::string::npos) << r.err;
}

TEST(Preprocess, ShardJobsThenMergeEqualOneRun) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 5, 4);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "one", "--shard-size 2").exit_code, 0);
    const auto j0 = preprocess(tmp / "in", tmp / "jobs", "--shard-size 2 --shard 0/2");
    ASSERT_EQ(j0.exit_code, 0) << j0.err;
    EXPECT_FALSE(fs::exists(tmp / "jobs" / "manifest.json"))
        << "manifest before all shards are done";
    ASSERT_EQ(preprocess(tmp / "in", tmp / "jobs", "--shard-size 2 --shard 1/2").exit_code, 0);
    expect_same_tree(tmp / "one", tmp / "jobs");
}

TEST(Preprocess, ReadsPartNetLayout) {
    TempDir tmp;
    test::write_partnet_shape(tmp / "partnet" / "40123");
    const auto r = preprocess(tmp / "partnet", tmp / "ds");
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    io::DatasetReader reader((tmp / "ds").string());
    ASSERT_EQ(reader.size(), 1u);
    const io::ShapeRecord rec = reader.read(0);
    EXPECT_EQ(rec.shape_id, "40123");
    EXPECT_EQ(rec.category, "chair");
    EXPECT_EQ(rec.part_labels, (std::vector<std::string>{"seat", "leg", "leg", "back"}));
    EXPECT_EQ(rec.part_names, (std::vector<std::string>{"seat_1", "leg_3", "leg_4", "back_5"}));
    EXPECT_EQ(rec.equivalence[1], rec.equivalence[2]) << "the two legs are equivalent";
    // The seat is made of two OBJs of 0.5 x 0.05 x 0.25: its canonical box is 0.5 x 0.5 x 0.05
    // (one half alone would be 0.5 x 0.25 x 0.05).
    Eigen::Vector3f ext = rec.points[0].colwise().maxCoeff() - rec.points[0].colwise().minCoeff();
    std::sort(ext.data(), ext.data() + 3, std::greater<float>());
    EXPECT_NEAR(ext[0] * rec.scale, 0.5, 0.02) << ext.transpose();
    EXPECT_NEAR(ext[1] * rec.scale, 0.5, 0.02) << ext.transpose();
    EXPECT_NEAR(ext[2] * rec.scale, 0.05, 0.02) << ext.transpose();
    EXPECT_EQ(rec.contacts(rec.contact_row(0, 1), 0), 1.0f) << "seat touches a leg";
}

TEST(Preprocess, ReadsPartasmSynthOutputWithItsGroundTruth) {
    TempDir tmp;
    const auto synth = test::run_partasm("synth --category chair --count 3 --seed 3 -q --out-dir " +
                                         shell_quote((tmp / "synth").string()));
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
    const auto r = preprocess(tmp / "synth" / "manifest.json", tmp / "ds");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json sm = json::parse(test::read_text(tmp / "synth" / "manifest.json"));
    io::DatasetReader reader((tmp / "ds").string());
    ASSERT_EQ(reader.size(), sm["shapes"].size());
    for (std::size_t k = 0; k < reader.size(); ++k) {
        const json& s = sm["shapes"][k];
        const io::ShapeRecord rec = reader.read(k);
        EXPECT_EQ(rec.shape_id, s["id"]);
        EXPECT_EQ(rec.category, "chair");
        EXPECT_EQ(rec.part_names, s["parts"].get<std::vector<std::string>>());
        EXPECT_EQ(rec.part_labels, s["labels"].get<std::vector<std::string>>());
        // Exact copies are equivalent; every contact of the generator is found.
        const auto groups = s["copy_group"].get<std::vector<int>>();
        for (std::size_t i = 0; i < groups.size(); ++i)
            for (std::size_t j = 0; j < groups.size(); ++j)
                if (groups[i] == groups[j])
                    EXPECT_EQ(rec.equivalence[i], rec.equivalence[j]) << s["id"] << i << j;
        std::map<std::string, std::size_t> index;
        for (std::size_t i = 0; i < rec.part_names.size(); ++i) index[rec.part_names[i]] = i;
        for (const json& c : s["contacts"]) {
            const std::size_t a = index.at(c[0].get<std::string>()),
                              b = index.at(c[1].get<std::string>());
            EXPECT_EQ(rec.contacts(rec.contact_row(a, b), 0), 1.0f) << s["id"] << ": " << c.dump();
            EXPECT_EQ(rec.contacts(rec.contact_row(b, a), 0), 1.0f) << s["id"] << ": " << c.dump();
        }
    }
}

TEST(Preprocess, ReadsSynthManifestsAndListFiles) {
    TempDir tmp;
    fs::create_directories(tmp / "synth");
    io::export_scene(test::make_chair(0, 3), (tmp / "synth" / "a.glb").string());
    io::export_scene(test::make_chair(1, 3), (tmp / "synth" / "b.glb").string());
    test::write_text(tmp / "synth" / "manifest.json",
                     R"({"generator": "partasm synth", "seed": 1, "shapes": [
        {"id": "stool_1", "file": "b.glb", "category": "stool", "variant": 0, "parts": []},
        {"id": "table_0", "file": "a.glb", "category": "table", "variant": 1, "parts": [], "split": "val"}]})");
    test::write_text(tmp / "list.txt", "# comment\nsynth/a.glb\tbench\ttest\n");
    const auto r = test::run_partasm("preprocess " + shell_quote((tmp / "synth").string()) + " " +
                                     shell_quote((tmp / "list.txt").string()) + " --out-dir " +
                                     shell_quote((tmp / "ds").string()) + kSmall);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::Manifest m = io::read_manifest((tmp / "ds" / "manifest.json").string());
    ASSERT_EQ(m.shapes.size(), 3u);
    EXPECT_EQ(m.shapes[0].id, "stool_1");
    EXPECT_EQ(m.shapes[0].category, "stool");
    EXPECT_EQ(m.shapes[1].split, "val");
    EXPECT_EQ(m.shapes[2].id, "a");
    EXPECT_EQ(m.shapes[2].category, "bench");
    EXPECT_EQ(m.shapes[2].split, "test");
}

TEST(Preprocess, DglFormatIsWhatDglNetsLoaderReads) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 2, 4);
    // The category as the input folder gives it ("chair"): the split lists are named as
    // DGL-Net's loader opens them, capitalised, every split written even when empty.
    const auto r = preprocess(tmp / "in", tmp / "ds", "--format dgl");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* split : {"train", "val", "test"})
        EXPECT_TRUE(fs::exists(tmp / "ds" / (std::string("Chair.") + split + ".npy"))) << split;
    EXPECT_FALSE(fs::exists(tmp / "ds" / "chair.train.npy"));
    EXPECT_TRUE(fs::exists(tmp / "ds" / "shape_data" / "chair_chair_001_level3.npy"));
    EXPECT_FALSE(fs::exists(tmp / "ds" / "shape_data" / "chair_chair_001"));
    io::DatasetReader reader((tmp / "ds").string());
    ASSERT_EQ(reader.size(), 2u);
    EXPECT_EQ(reader.read(1).part_count(), 4u);
    EXPECT_TRUE(reader.verify().empty());
    if (test::run_shell("/usr/bin/python3 -c 'import numpy'").exit_code != 0)
        GTEST_SKIP() << "no numpy";
    // As DGL-Net's PartNetPartDataset loads a shape (data_dynamic.py): the list without pickle,
    // '%s' % id into the file names, the dict with allow_pickle=True and .item().
    const std::string script =
        "import numpy as np, sys, os\n"
        "d = sys.argv[1]\n"
        "ids = []\n"
        "for s in ('train', 'val', 'test'):\n"
        "    ids += list(np.load(os.path.join(d, 'Chair.%s.npy' % s)))\n"
        "assert sorted(ids) == ['chair_chair_000', 'chair_chair_001'], ids\n"
        "for shape_id in ids:\n"
        "    cur = np.load(os.path.join(d, 'shape_data/%s_level' % shape_id + '3' + '.npy'),\n"
        "                  allow_pickle=True).item()\n"
        "    assert cur['part_pcs'].shape == (4, 64, 3) and cur['part_pcs'].dtype == np.float32\n"
        "    assert cur['part_poses'].shape == (4, 7)\n"
        "    assert cur['geo_part_ids'].shape == (4,) and cur['geo_part_ids'].min() >= 1\n"
        "    assert cur['part_ids'].shape == (4,)\n"
        "    assert cur['sym'].shape == (4, 3) and set(cur['sym'].ravel()) <= {0.0, 1.0}\n"
        "    out = np.zeros((20, 64, 3), dtype=np.float32)\n"
        "    out[:4] = cur['part_pcs']\n"
        "    cur['part_pcs'][0, 0, 0] = 1.0  # writable, as the loader's arrays are\n"
        "    c = np.load(os.path.join(d, 'contact_points/pairs_with_contact_points_%s_level'\n"
        "                % shape_id + '3' + '.npy'), allow_pickle=True)\n"
        "    assert c.shape == (4, 4, 4)\n";
    const auto py = test::run_shell("/usr/bin/python3 -c " + shell_quote(script) + " " +
                                    shell_quote((tmp / "ds").string()));
    EXPECT_EQ(py.exit_code, 0) << py.err;
}

TEST(Preprocess, NpyFormatIsPlainNpyAndReadsLikeTheOthers) {
    TempDir tmp;
    test::write_chairs(tmp / "in", 2, 4);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "npy", "--format npy").exit_code, 0);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "h5", "").exit_code, 0);
    io::DatasetReader reader((tmp / "npy").string()), h5((tmp / "h5").string());
    ASSERT_EQ(reader.size(), 2u);
    EXPECT_TRUE(reader.verify().empty());
    for (std::size_t i = 0; i < 2; ++i) {
        const io::ShapeRecord a = reader.read(i), b = h5.read(i);
        EXPECT_EQ(a.part_names, b.part_names);
        EXPECT_TRUE(a.points[0] == b.points[0]);
        EXPECT_TRUE(a.poses == b.poses);
    }
    for (const char* split : {"train", "val", "test"})
        EXPECT_TRUE(fs::exists(tmp / "npy" / (std::string("Chair.") + split + ".npy"))) << split;
    if (test::run_shell("/usr/bin/python3 -c 'import numpy'").exit_code != 0)
        GTEST_SKIP() << "no numpy";
    const std::string script =
        "import numpy as np, sys, os\n"
        "d = sys.argv[1]\n"
        "ids = []\n"
        "for s in ('train', 'val', 'test'):\n"
        "    ids += list(np.load(os.path.join(d, 'Chair.%s.npy' % s), allow_pickle=False))\n"
        "assert sorted(ids) == ['chair_chair_000', 'chair_chair_001'], ids\n"
        "sd = os.path.join(d, 'shape_data', 'chair_chair_001')\n"
        "pcs = np.load(sd + '/part_pcs.npy', allow_pickle=False)\n"
        "assert pcs.shape == (4, 64, 3) and pcs.dtype == np.float32\n"
        "assert np.load(sd + '/part_poses.npy', allow_pickle=False).shape == (4, 7)\n"
        "assert np.load(sd + '/geo_part_ids.npy', allow_pickle=False).shape == (4,)\n"
        "c = np.load(os.path.join(d, 'contact_points', "
        "'pairs_with_contact_points_chair_chair_001_level3.npy'), allow_pickle=False)\n"
        "assert c.shape == (4, 4, 4)\n";
    const auto py = test::run_shell("/usr/bin/python3 -c " + shell_quote(script) + " " +
                                    shell_quote((tmp / "npy").string()));
    EXPECT_EQ(py.exit_code, 0) << py.err;
}

TEST(Preprocess, TwoMpiRanksEqualOneProcess) {
    if (!mpi_available()) GTEST_SKIP() << "built without MPI";
    if (test::run_shell("command -v mpirun").exit_code != 0) GTEST_SKIP() << "mpirun not installed";
    TempDir tmp;
    test::write_chairs(tmp / "in", 5, 4);
    ASSERT_EQ(preprocess(tmp / "in", tmp / "one", "--shard-size 2").exit_code, 0);
    // Open MPI's own allocations outlive MPI_Finalize: no leak check for the ranks (ASan builds).
    const auto r = test::run_shell(
        "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
        "mpirun --allow-run-as-root --oversubscribe -np 2 " +
        shell_quote(test::executable()) + " preprocess " + shell_quote((tmp / "in").string()) +
        " --out-dir " + shell_quote((tmp / "mpi").string()) + kSmall + " --shard-size 2");
    if (r.exit_code != 0 && r.err.find("shard") == std::string::npos &&
        (r.err.find("mpirun") != std::string::npos || r.err.find("PMIx") != std::string::npos ||
         r.err.find("ORTE") != std::string::npos))
        GTEST_SKIP() << "mpirun cannot start here: " << r.err;
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    expect_same_tree(tmp / "one", tmp / "mpi");
}

}  // namespace
}  // namespace partasm::pipeline
