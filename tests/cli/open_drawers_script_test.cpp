// scripts/open-drawers.py: pulls the drawers of synth storage units forward (the picture of
// generator 1.6's drawer boxes in docs/dataset.md), moving nothing else.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "io/import.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

std::string script() {
    return test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/open-drawers.py");
}

TEST(OpenDrawersScript, MovesTheDrawersAndTheirHandlesForwardAndNothingElse) {
    test::TempDir dir;
    const std::string exe = test::shell_quote(PARTASM_EXECUTABLE);
    const std::string synth = (dir / "synth").string();
    ASSERT_EQ(
        test::run_shell(exe + " -q synth --category storage --count 60 --seed 2026 --out-dir " +
                            test::shell_quote(synth),
                        120)
            .exit_code,
        0);
    const nlohmann::json manifest =
        nlohmann::json::parse(std::ifstream(dir / "synth" / "manifest.json"));
    const nlohmann::json* shape = nullptr;
    for (const auto& s : manifest["shapes"])
        if (s["features"]["drawer_build"] == "panels" && s["features"]["handle"] != "none") {
            shape = &s;
            break;
        }
    ASSERT_NE(shape, nullptr) << "no unit with drawers of panels and handles among 60";
    const std::string id = (*shape)["id"];
    const test::RunResult r =
        test::run_shell("python3 " + script() + " " + test::shell_quote(synth) + " " +
                            test::shell_quote((dir / "open").string()) + " " + id,
                        60);
    ASSERT_EQ(r.exit_code, 0) << r.err;

    // The parts that must move: the drawer parts and the handles touching a drawer front.
    std::map<std::string, std::string> label;
    for (std::size_t k = 0; k < (*shape)["parts"].size(); ++k)
        label[(*shape)["parts"][k]] = (*shape)["labels"][k];
    std::set<std::string> moving;
    for (const auto& [part, l] : label)
        if (l.rfind("drawer_", 0) == 0) moving.insert(part);
    for (const auto& c : (*shape)["contacts"]) {
        const std::string a = c[0], b = c[1];
        if (label[a] == "drawer_front" && label[b] == "handle") moving.insert(b);
        if (label[b] == "drawer_front" && label[a] == "handle") moving.insert(a);
    }
    const std::string file = (*shape)["file"];
    const io::Scene before = io::import_scene((dir / "synth" / file).string());
    const io::Scene after = io::import_scene((dir / "open" / file).string());
    ASSERT_EQ(before.parts.size(), after.parts.size());
    double pull = -1.0;
    int moved = 0, handles = 0;
    for (std::size_t k = 0; k < before.parts.size(); ++k) {
        const io::Part& p = before.parts[k];
        ASSERT_EQ(p.name, after.parts[k].name);
        const Eigen::Matrix4d d = after.parts[k].transform - p.transform;
        if (!moving.count(p.name)) {
            EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-6) << p.name << " moved";
            continue;
        }
        ++moved;
        handles += label[p.name] == "handle";
        // Forward along +Z only, every drawer part by the same distance.
        EXPECT_LT(d.topLeftCorner(3, 3).cwiseAbs().maxCoeff(), 1e-6) << p.name;
        EXPECT_LT(std::abs(d(0, 3)) + std::abs(d(1, 3)), 1e-6) << p.name;
        EXPECT_GT(d(2, 3), 0.05) << p.name;
        if (pull < 0) pull = d(2, 3);
        EXPECT_NEAR(d(2, 3), pull, 1e-6) << p.name;
    }
    EXPECT_EQ(moved, static_cast<int>(moving.size()));
    EXPECT_GE(handles, 1);

    // An id the manifest does not hold: an error naming it, nothing written.
    const test::RunResult bad =
        test::run_shell("python3 " + script() + " " + test::shell_quote(synth) + " " +
                            test::shell_quote((dir / "bad").string()) + " storage_999999",
                        60);
    EXPECT_NE(bad.exit_code, 0);
    EXPECT_NE(bad.err.find("storage_999999"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "bad" / "storage_999999.glb"));
}

}  // namespace
}  // namespace partasm
