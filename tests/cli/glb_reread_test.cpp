// Every kind of GLB partasm writes (convert, from GLB and through OBJ; scramble; normalize;
// assemble, one kit and a batch) reads back with the parts, names and bounds it was written with
// (issue "a newcomer's first hour", item 10). The input is the bundled sample chair
// (assets/samples/chair.glb: textured, 4 parts), read by the same importer a user's tools share
// (assimp).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io/import.h"
#include "io/scene.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using test::run_partasm;
using test::shell_quote;

struct PartSummary {
    std::string name;
    std::size_t triangles = 0;
    io::Bounds world, local;
};

std::vector<PartSummary> summary(const std::string& path) {
    const io::Scene s = io::import_scene(path);
    std::vector<PartSummary> out;
    for (const io::Part& p : s.parts) {
        PartSummary ps{p.name, p.mesh.triangle_count(), io::world_bounds(p), {}};
        for (Eigen::Index v = 0; v < p.mesh.positions.rows(); ++v) {
            const Eigen::Vector3d x = p.mesh.positions.row(v).cast<double>().transpose();
            ps.local.min = ps.local.min.cwiseMin(x);
            ps.local.max = ps.local.max.cwiseMax(x);
        }
        out.push_back(ps);
    }
    return out;
}

// Bounds equal within `tol` of the model's size; `shift` is subtracted from b first.
void expect_bounds(const io::Bounds& a, const io::Bounds& b, double tol,
                   const Eigen::Vector3d& shift, const std::string& what) {
    EXPECT_LE((a.min - (b.min - shift)).cwiseAbs().maxCoeff(), tol) << what << " min";
    EXPECT_LE((a.max - (b.max - shift)).cwiseAbs().maxCoeff(), tol) << what << " max";
}

io::Bounds scene_bounds(const std::vector<PartSummary>& parts) {
    io::Bounds b;
    for (const PartSummary& p : parts) {
        b.min = b.min.cwiseMin(p.world.min);
        b.max = b.max.cwiseMax(p.world.max);
    }
    return b;
}

enum class Expect { world, world_up_to_translation, local };

void expect_same(const std::vector<PartSummary>& want, const std::string& path, Expect e) {
    SCOPED_TRACE(path);
    const std::vector<PartSummary> got = summary(path);
    ASSERT_EQ(got.size(), want.size());
    const double tol = 1e-5 * scene_bounds(want).size().norm();
    const Eigen::Vector3d shift =
        e == Expect::world_up_to_translation
            ? Eigen::Vector3d(scene_bounds(got).min - scene_bounds(want).min)
            : Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < want.size(); ++i) {
        EXPECT_EQ(got[i].name, want[i].name);
        EXPECT_EQ(got[i].triangles, want[i].triangles) << want[i].name;
        if (e == Expect::local)
            expect_bounds(want[i].local, got[i].local, tol, Eigen::Vector3d::Zero(), want[i].name);
        else
            expect_bounds(want[i].world, got[i].world, tol, shift, want[i].name);
    }
}

TEST(GlbReread, EveryKindOfGlbWrittenReadsBackWithItsPartsNamesAndBounds) {
    const std::string chair = std::string(PARTASM_SOURCE_DIR) + "/assets/samples/chair.glb";
    if (!fs::exists(chair)) GTEST_SKIP() << "no bundled sample";
    test::TempDir dir;
    const auto q = [&](const std::string& name) { return shell_quote((dir / name).string()); };
    const std::vector<PartSummary> original = summary(chair);
    ASSERT_EQ(original.size(), 4u);

    // convert, GLB -> GLB and GLB -> OBJ -> GLB: the same model.
    ASSERT_EQ(run_partasm("-q convert " + shell_quote(chair) + " " + q("c.glb")).exit_code, 0);
    expect_same(original, (dir / "c.glb").string(), Expect::world);
    ASSERT_EQ(run_partasm("-q convert " + shell_quote(chair) + " " + q("c.obj")).exit_code, 0);
    ASSERT_EQ(run_partasm("-q convert " + q("c.obj") + " " + q("c2.glb")).exit_code, 0);
    expect_same(original, (dir / "c2.glb").string(), Expect::world);

    // scramble: every part moved, its mesh in its own frame unchanged.
    ASSERT_EQ(run_partasm("-q scramble " + shell_quote(chair) + " -o " + q("kit.glb") +
                          " --seed 3 --report " + q("truth.json"))
                  .exit_code,
              0);
    expect_same(original, (dir / "kit.glb").string(), Expect::local);

    // normalize: each part in its canonical frame, names and triangles kept.
    ASSERT_EQ(run_partasm("-q normalize " + shell_quote(chair) + " -o " + q("n.glb")).exit_code, 0);
    {
        const std::vector<PartSummary> n = summary((dir / "n.glb").string());
        ASSERT_EQ(n.size(), original.size());
        for (std::size_t i = 0; i < n.size(); ++i) {
            EXPECT_EQ(n[i].name, original[i].name);
            EXPECT_EQ(n[i].triangles, original[i].triangles);
        }
    }

    // assemble with the known poses, one kit and a batch: the original chair again, standing on
    // the floor (placement moves the whole model only).
    ASSERT_EQ(run_partasm("-q assemble " + q("kit.glb") + " --poses " + q("truth.json") + " -o " +
                          q("a.glb"))
                  .exit_code,
              0);
    expect_same(original, (dir / "a.glb").string(), Expect::world_up_to_translation);
    fs::create_directories(dir / "kits");
    fs::create_directories(dir / "poses");
    fs::copy_file(dir / "kit.glb", dir / "kits" / "chair.glb");
    fs::copy_file(dir / "truth.json", dir / "poses" / "chair.json");
    ASSERT_EQ(run_partasm("-q assemble " + q("kits") + " --out-dir " + q("batch") + " --poses " +
                          q("poses") + " --progress none")
                  .exit_code,
              0);
    expect_same(original, (dir / "batch" / "chair.glb").string(), Expect::world_up_to_translation);
}

}  // namespace
}  // namespace partasm
