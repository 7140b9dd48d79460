// Golden files of `partasm assemble` (docs/golden-tests.md): per case a kit and its known poses
// as inputs, and the expected assembled GLB, report and thumbnail, all under
// tests/golden/assembly/<case>/. The test runs the real executable, as a user's CI would, and
// compares semantically: models with `partasm diff` (names, transforms, geometry hashes,
// tolerance 1e-5), reports ignoring timings, thumbnails by PSNR.
//
// PARTASM_UPDATE_GOLDEN=1 rewrites inputs and expected outputs (review the diff before committing).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "io/assembly_report.h"
#include "io/export.h"
#include "io/image.h"
#include "pipeline/render/image_diff.h"
#include "pipeline/geometry/scramble.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using test::shell_quote;

constexpr double kMinThumbnailPsnr = 30.0;

bool updating() {
    const char* v = std::getenv("PARTASM_UPDATE_GOLDEN");
    return v && std::string(v) == "1";
}

fs::path case_dir(const std::string& name) {
    return fs::path(PARTASM_GOLDEN_DIR) / "assembly" / name;
}

// Inputs of a case: the scene scrambled into a kit, with the true poses as a report.
void write_inputs(const io::Scene& scene, std::uint64_t seed, const fs::path& dir) {
    fs::create_directories(dir);
    const auto s = pipeline::scramble_scene(scene, seed);
    io::export_scene(s.kit, (dir / "kit.glb").string());
    io::AssemblyReport truth;
    truth.model = "truth";
    for (std::size_t i = 0; i < scene.parts.size(); ++i)
        truth.parts.push_back({scene.parts[i].name, s.kit_to_assembled[i], 0});
    io::write_assembly_report(truth, (dir / "poses.json").string());
}

std::string assemble_args(const fs::path& in, const fs::path& out) {
    return "assemble " + shell_quote((in / "kit.glb").string()) + " --poses " +
           shell_quote((in / "poses.json").string()) + " --seed 0 -o " +
           shell_quote((out / "expected.glb").string()) + " --report " +
           shell_quote((out / "expected.json").string()) + " --thumbnail " +
           shell_quote((out / "expected.png").string()) + " --thumbnail-size 128";
}

void run_case(const std::string& name, const io::Scene& scene, std::uint64_t seed) {
    const fs::path dir = case_dir(name);
    if (updating()) {
        write_inputs(scene, seed, dir);
        const auto r = test::run_partasm(assemble_args(dir, dir));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        std::printf("updated %s\n", dir.string().c_str());
        return;
    }
    ASSERT_TRUE(fs::exists(dir / "expected.glb"))
        << dir << " has no golden files: run with PARTASM_UPDATE_GOLDEN=1 (docs/golden-tests.md)";
    test::TempDir tmp;
    const auto r = test::run_partasm(assemble_args(dir, tmp.path()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto model =
        test::run_partasm("diff " + shell_quote((dir / "expected.glb").string()) + " " +
                          shell_quote((tmp / "expected.glb").string()) + " --tol 1e-5");
    EXPECT_EQ(model.exit_code, 0) << model.out << model.err;
    const auto report =
        test::run_partasm("diff " + shell_quote((dir / "expected.json").string()) + " " +
                          shell_quote((tmp / "expected.json").string()) + " --tol 1e-5");
    EXPECT_EQ(report.exit_code, 0) << report.out << report.err;
    EXPECT_EQ(io::read_assembly_report((dir / "expected.json").string()).model,
              io::read_assembly_report((tmp / "expected.json").string()).model);
    // Thumbnails depend on the GL driver: compared by PSNR, not bytes.
    const auto d = pipeline::diff_images(io::read_png((dir / "expected.png").string()),
                                         io::read_png((tmp / "expected.png").string()));
    EXPECT_TRUE(d.same_size);
    EXPECT_GE(d.psnr, kMinThumbnailPsnr);
}

TEST(AssemblyGolden, Chair) { run_case("chair", test::make_chair_scene(), 11); }

TEST(AssemblyGolden, RotatedChairInCentimetres) {
    // Units are kept: the same chair in centimetres, turned on its side in the input.
    io::Scene s = test::make_chair_scene();
    for (io::Part& p : s.parts) {
        for (Eigen::Index v = 0; v < p.mesh.positions.rows(); ++v)
            p.mesh.positions.row(v) *= 100.0f;
        p.transform.topRightCorner<3, 1>() *= 100.0;
        p.transform = test::make_transform({1, 0, 0}, 1.2, {5, 0, 0}) * p.transform;
    }
    run_case("chair_cm", s, 12);
}

}  // namespace
}  // namespace partasm
