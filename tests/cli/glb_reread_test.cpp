// Every kind of GLB partasm writes (convert, from GLB and through OBJ; scramble; normalize;
// assemble, one kit and a batch) reads back with the parts, names and bounds it was written with
// (issue "a newcomer's first hour", item 10). The input is the bundled sample chair
// (assets/samples/chair.glb: textured, 4 parts), read by the importer many tools share (assimp)
// and by Blender's own glTF importer (tests/cli/blender_read_glb.py).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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

std::string sample_chair() {
    return std::string(PARTASM_SOURCE_DIR) + "/assets/samples/chair.glb";
}

// Writes every kind of GLB partasm writes from the sample chair into `dir`: convert (GLB -> GLB,
// GLB -> OBJ -> GLB), scramble, normalize, assemble (one kit, a batch). Returns their paths.
std::vector<std::string> write_every_kind(const test::TempDir& dir) {
    const std::string chair = sample_chair();
    const auto q = [&](const std::string& name) { return shell_quote((dir / name).string()); };
    const auto run = [](const std::string& args) {
        const test::RunResult r = run_partasm(args);
        EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    };
    run("-q convert " + shell_quote(chair) + " " + q("c.glb"));
    run("-q convert " + shell_quote(chair) + " " + q("c.obj"));
    run("-q convert " + q("c.obj") + " " + q("c2.glb"));
    run("-q scramble " + shell_quote(chair) + " -o " + q("kit.glb") + " --seed 3 --report " +
        q("truth.json"));
    run("-q normalize " + shell_quote(chair) + " -o " + q("n.glb"));
    run("-q assemble " + q("kit.glb") + " --poses " + q("truth.json") + " -o " + q("a.glb"));
    fs::create_directories(dir / "kits");
    fs::create_directories(dir / "poses");
    fs::copy_file(dir / "kit.glb", dir / "kits" / "chair.glb");
    fs::copy_file(dir / "truth.json", dir / "poses" / "chair.json");
    run("-q assemble " + q("kits") + " --out-dir " + q("batch") + " --poses " + q("poses") +
        " --progress none");
    std::vector<std::string> out;
    for (const char* f : {"c.glb", "c2.glb", "kit.glb", "n.glb", "a.glb", "batch/chair.glb"})
        out.push_back((dir / f).string());
    return out;
}

TEST(GlbReread, EveryKindOfGlbWrittenReadsBackWithItsPartsNamesAndBounds) {
    const std::string chair = sample_chair();
    if (!fs::exists(chair)) GTEST_SKIP() << "no bundled sample";
    test::TempDir dir;
    const std::vector<PartSummary> original = summary(chair);
    ASSERT_EQ(original.size(), 4u);
    const std::vector<std::string> written = write_every_kind(dir);
    ASSERT_FALSE(HasFailure());

    // convert, GLB -> GLB and GLB -> OBJ -> GLB: the same model.
    expect_same(original, written[0], Expect::world);
    expect_same(original, written[1], Expect::world);
    // scramble: every part moved, its mesh in its own frame unchanged.
    expect_same(original, written[2], Expect::local);
    // normalize: each part in its canonical frame, names and triangles kept.
    {
        const std::vector<PartSummary> n = summary(written[3]);
        ASSERT_EQ(n.size(), original.size());
        for (std::size_t i = 0; i < n.size(); ++i) {
            EXPECT_EQ(n[i].name, original[i].name);
            EXPECT_EQ(n[i].triangles, original[i].triangles);
        }
    }
    // assemble with the known poses, one kit and a batch: the original chair again, standing on
    // the floor (placement moves the whole model only).
    expect_same(original, written[4], Expect::world_up_to_translation);
    expect_same(original, written[5], Expect::world_up_to_translation);
}

// The same files read by Blender's own glTF importer (Debian's blender, a test dependency):
// the same mesh objects, names, triangle counts and world bounds as assimp reads (glTF's +Y up is
// Blender's +Z: Blender (x, y, z) = glTF (x, -z, y)), and as many materials as `info` reports.
TEST(GlbReread, BlenderReadsTheSamePartsNamesBoundsAndMaterialsAsAssimp) {
    const std::string chair = sample_chair();
    if (!fs::exists(chair)) GTEST_SKIP() << "no bundled sample";
    if (test::run_shell("command -v blender").exit_code != 0)
        GTEST_SKIP() << "blender not installed (scripts/install-deps.sh installs it)";
    test::TempDir dir;
    const std::vector<std::string> written = write_every_kind(dir);
    ASSERT_FALSE(HasFailure());
    std::string cmd = "cd " + shell_quote(dir.path().string()) +
                      " && blender -b --factory-startup --python " +
                      shell_quote(std::string(PARTASM_SOURCE_DIR) + "/tests/cli/blender_read_glb.py") +
                      " --";
    for (const std::string& f : written) cmd += " " + shell_quote(f);
    const test::RunResult r = test::run_shell(cmd, 300);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::size_t at = r.out.find("PARTASM_JSON ");
    ASSERT_NE(at, std::string::npos) << r.out << r.err;
    const nlohmann::json files =
        nlohmann::json::parse(r.out.substr(at + 13, r.out.find('\n', at) - at - 13));
    ASSERT_EQ(files.size(), written.size());
    for (std::size_t k = 0; k < written.size(); ++k) {
        SCOPED_TRACE(written[k]);
        const nlohmann::json& f = files[k];
        EXPECT_TRUE(f["imported"].get<bool>());
        const io::Scene s = io::import_scene(written[k]);
        EXPECT_EQ(f["materials"].get<std::size_t>(), s.materials.size());
        const std::vector<PartSummary> want = summary(written[k]);
        ASSERT_EQ(f["parts"].size(), want.size());
        const double tol = 1e-5 * scene_bounds(want).size().norm();
        for (const PartSummary& p : want) {
            const auto it = std::find_if(f["parts"].begin(), f["parts"].end(), [&](const auto& b) {
                return b["name"].template get<std::string>() == p.name;
            });
            ASSERT_NE(it, f["parts"].end()) << "Blender has no object named " << p.name;
            EXPECT_EQ((*it)["triangles"].get<std::size_t>(), p.triangles) << p.name;
            const auto to_gltf = [](const nlohmann::json& v) {
                return Eigen::Vector3d(v[0].get<double>(), v[2].get<double>(), -v[1].get<double>());
            };
            io::Bounds b;  // Blender's box in glTF axes: its y range comes from Blender's -z
            const Eigen::Vector3d lo = to_gltf((*it)["min"]), hi = to_gltf((*it)["max"]);
            b.min = lo.cwiseMin(hi);
            b.max = lo.cwiseMax(hi);
            expect_bounds(p.world, b, tol, Eigen::Vector3d::Zero(), p.name);
        }
    }
}

}  // namespace
}  // namespace partasm
