// CLI tests of `partasm sample`, `normalize` and `scramble` on a chair-like OBJ written here.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/import.h"
#include "io/point_cloud_ply.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

using test::run_partasm;
using test::shell_quote;

struct BoxPart {
    std::string name;
    Eigen::Vector3d lo, hi;
};

// Seat 0.5 x 0.5 x 0.05 at height 0.45, four legs under its corners, a back on its rear edge.
const std::vector<BoxPart> kChair = {
    {"seat", {0, 0, 0.45}, {0.5, 0.5, 0.5}},     {"leg0", {0, 0, 0}, {0.05, 0.05, 0.45}},
    {"leg1", {0.45, 0, 0}, {0.5, 0.05, 0.45}},   {"leg2", {0, 0.45, 0}, {0.05, 0.5, 0.45}},
    {"leg3", {0.45, 0.45, 0}, {0.5, 0.5, 0.45}}, {"back", {0, 0.45, 0.5}, {0.5, 0.5, 1.0}},
};

std::string chair_obj(bool with_flat_part = false) {
    std::ostringstream out;
    int base = 1;
    const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const BoxPart& p : kChair) {
        out << "o " << p.name << "\n";
        for (int i = 0; i < 8; ++i)
            out << "v " << (i & 1 ? p.hi.x() : p.lo.x()) << " " << (i & 2 ? p.hi.y() : p.lo.y())
                << " " << (i & 4 ? p.hi.z() : p.lo.z()) << "\n";
        for (const auto& q : quads)
            out << "f " << base + q[0] << " " << base + q[1] << " " << base + q[2] << "\nf "
                << base + q[0] << " " << base + q[2] << " " << base + q[3] << "\n";
        base += 8;
    }
    if (with_flat_part)
        out << "o flat_part\nv 0 0 0\nv 1 1 1\nv 2 2 2\nf " << base << " " << base + 1 << " "
            << base + 2 << "\n";
    return out.str();
}

class GeometryCommands : public ::testing::Test {
protected:
    void SetUp() override {
        input_ = (dir_ / "chair.obj").string();
        test::write_text(input_, chair_obj());
    }
    test::TempDir dir_;
    std::string input_;
};

TEST_F(GeometryCommands, SampleWritesNPointsPerPartWithIdsAndNormals) {
    const std::string out = (dir_ / "points.ply").string();
    const auto r =
        run_partasm("sample " + shell_quote(input_) + " -n 200 --seed 5 -o " + shell_quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::PointCloud cloud = io::read_point_cloud_ply(out);
    ASSERT_EQ(cloud.points.rows(), 6 * 200);
    ASSERT_EQ(cloud.normals.rows(), 6 * 200);
    ASSERT_EQ(cloud.part_id.size(), 6u * 200u);
    std::map<int, int> per_part;
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        const int id = cloud.part_id[std::size_t(i)];
        ASSERT_GE(id, 0);
        ASSERT_LT(id, 6);
        ++per_part[id];
        EXPECT_NEAR(cloud.normals.row(i).norm(), 1.0, 1e-5);
        // Scene frame: inside the part's box (the import keeps the OBJ order and names).
        const BoxPart& b = kChair[std::size_t(id)];
        for (int k = 0; k < 3; ++k) {
            EXPECT_GE(cloud.points(i, k), b.lo[k] - 1e-5);
            EXPECT_LE(cloud.points(i, k), b.hi[k] + 1e-5);
        }
    }
    for (int id = 0; id < 6; ++id) EXPECT_EQ(per_part[id], 200) << "part " << id;
}

TEST_F(GeometryCommands, SampleGivesTheSameFileForAnyThreadCount) {
    const std::string a = (dir_ / "a.ply").string(), b = (dir_ / "b.ply").string();
    ASSERT_EQ(run_partasm("--threads 1 sample " + shell_quote(input_) + " -n 100 --mode all -o " +
                          shell_quote(a))
                  .exit_code,
              0);
    ASSERT_EQ(run_partasm("--threads 2 sample " + shell_quote(input_) + " -n 100 --mode all -o " +
                          shell_quote(b))
                  .exit_code,
              0);
    EXPECT_EQ(test::read_text(a), test::read_text(b));
}

TEST_F(GeometryCommands, AZeroAreaPartIsLeftOutTheSameWayByEveryCommand) {
    // One policy at import (docs/cli.md): a part without surface is left out with a warning
    // naming it; the rest of the file is used by every command.
    const std::string bad = (dir_ / "bad.obj").string();
    test::write_text(bad, chair_obj(true));
    const std::string q = shell_quote(bad);
    const std::vector<std::string> commands = {
        "info " + q + " --json",
        "convert " + q + " " + shell_quote((dir_ / "x.glb").string()),
        "sample " + q + " -n 50 -o " + shell_quote((dir_ / "x.ply").string()),
        "normalize " + q + " -o " + shell_quote((dir_ / "n.glb").string()),
        "preprocess " + q + " --out-dir " + shell_quote((dir_ / "ds").string()) +
            " -n 32 --progress none --strict"};
    for (const std::string& c : commands) {
        const auto r = run_partasm(c);
        EXPECT_EQ(r.exit_code, 0) << c << "\n" << r.err;
        EXPECT_NE(r.err.find("part without surface area left out: 'flat_part'"), std::string::npos)
            << c << "\n" << r.err;
    }
    const auto info = nlohmann::json::parse(run_partasm("-q info " + q + " --json").out);
    EXPECT_EQ(info["parts"].size(), 6u) << info.dump();
    EXPECT_EQ(io::import_scene((dir_ / "x.glb").string()).parts.size(), 6u);
    // Nothing but degenerate parts: the file has nothing to use, an input error (exit 2).
    const std::string flat = (dir_ / "flat.obj").string();
    test::write_text(flat, "o flat_part\nv 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n");
    const auto r = run_partasm("sample " + shell_quote(flat) + " -o " +
                               shell_quote((dir_ / "y.ply").string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("no part has a surface"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "y.ply"));
}

TEST_F(GeometryCommands, SampleRefusesAnUnknownMode) {
    const auto r = run_partasm("sample " + shell_quote(input_) + " --mode inner -o " +
                               shell_quote((dir_ / "x.ply").string()));
    EXPECT_EQ(r.exit_code, 1) << r.err;
}

TEST_F(GeometryCommands, NormalizeReportsFramesClassesAndContacts) {
    const std::string out = (dir_ / "canonical.glb").string(),
                      report = (dir_ / "frames.json").string();
    const auto r = run_partasm("normalize " + shell_quote(input_) + " -o " + shell_quote(out) +
                               " --report " + shell_quote(report));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(test::read_text(report));
    EXPECT_NEAR(j["scale"].get<double>(), 0.5, 1e-6);
    ASSERT_EQ(j["parts"].size(), 6u);
    std::vector<int> classes;
    for (const auto& p : j["parts"]) classes.push_back(p["equivalence_class"].get<int>());
    EXPECT_EQ(classes, (std::vector<int>{0, 1, 1, 1, 1, 0}));
    EXPECT_EQ(j["contacts"].size(), 10u);  // seat with 4 legs and the back, both ways
    // The exported parts keep the assembly, in normalized units, with canonical meshes.
    const io::Scene original = io::import_scene(input_);
    const io::Scene normalized = io::import_scene(out);
    ASSERT_EQ(normalized.parts.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) {
        const int k = normalized.find_part(original.parts[i].name);
        ASSERT_GE(k, 0) << original.parts[i].name;
        const io::Bounds a = io::world_bounds(original.parts[i]),
                         b = io::world_bounds(normalized.parts[std::size_t(k)]);
        EXPECT_LT((a.min / 0.5 - b.min).norm(), 1e-5);
        EXPECT_LT((a.max / 0.5 - b.max).norm(), 1e-5);
        // Mesh centred at its area centroid (a box's centre).
        const Eigen::Vector3f mean =
            normalized.parts[std::size_t(k)].mesh.positions.colwise().mean();
        EXPECT_LT(mean.norm(), 1e-5);
    }
}

TEST_F(GeometryCommands, ScrambleTruthRestoresTheAssembly) {
    const std::string kit = (dir_ / "kit.glb").string(), truth = (dir_ / "truth.json").string();
    const auto r = run_partasm("scramble " + shell_quote(input_) + " --seed 9 -o " +
                               shell_quote(kit) + " --report " + shell_quote(truth));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(test::read_text(truth));
    const io::Scene original = io::import_scene(input_);
    const io::Scene scrambled = io::import_scene(kit);
    ASSERT_EQ(j["parts"].size(), original.parts.size());
    for (const auto& p : j["parts"]) {
        Eigen::Matrix4d m;
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                m(a, b) = p["kit_to_assembled"][std::size_t(a)][std::size_t(b)].get<double>();
        const int ko = original.find_part(p["name"].get<std::string>());
        const int ks = scrambled.find_part(p["name"].get<std::string>());
        ASSERT_GE(ko, 0);
        ASSERT_GE(ks, 0);
        const Eigen::MatrixX3d kit_world = io::world_positions(scrambled.parts[std::size_t(ks)]);
        const Eigen::MatrixX3d assembled = io::world_positions(original.parts[std::size_t(ko)]);
        ASSERT_EQ(kit_world.rows(), assembled.rows());
        double worst = 0, moved = 0;
        for (Eigen::Index v = 0; v < kit_world.rows(); ++v) {
            const Eigen::Vector3d back = (m * kit_world.row(v).transpose().homogeneous()).head<3>();
            worst = std::max(worst, (back - assembled.row(v).transpose()).norm());
            moved = std::max(moved, (kit_world.row(v) - assembled.row(v)).norm());
        }
        EXPECT_LT(worst, 1e-5) << p["name"];
        EXPECT_GT(moved, 1e-3) << p["name"] << " was not moved";
    }
}

}  // namespace
}  // namespace partasm
