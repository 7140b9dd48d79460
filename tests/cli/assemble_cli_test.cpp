// partasm assemble (single and batch) and partasm diff on models and reports.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>

#include "io/assembly_report.h"
#include "io/export.h"
#include "io/import.h"
#include "pipeline/report/scene_diff.h"
#include "pipeline/geometry/scramble.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using test::run_partasm;
using test::shell_quote;

// A scrambled chair kit and its truth as a partasm.assembly/1 report.
void write_kit(const fs::path& dir, const std::string& stem, std::uint64_t seed) {
    const io::Scene chair = test::make_chair_scene();
    const auto s = pipeline::scramble_scene(chair, seed);
    io::export_scene(s.kit, (dir / (stem + ".glb")).string());
    io::AssemblyReport truth;
    truth.model = "truth";
    for (std::size_t i = 0; i < chair.parts.size(); ++i)
        truth.parts.push_back({chair.parts[i].name, s.kit_to_assembled[i], 0});
    io::write_assembly_report(truth, (dir / (stem + ".truth.json")).string());
}

std::string q(const fs::path& p) { return shell_quote(p.string()); }

TEST(AssembleCli, KnownPosesGiveTheOriginalChairThumbnailAndReport) {
    test::TempDir dir;
    write_kit(dir.path(), "kit", 5);
    io::export_scene(test::make_chair_scene(), (dir / "chair.glb").string());
    const auto r =
        run_partasm("assemble " + q(dir / "kit.glb") + " -o " + q(dir / "out.glb") + " --poses " +
                    q(dir / "kit.truth.json") + " --thumbnail " + q(dir / "out.png") +
                    " --thumbnail-size 64 --report " + q(dir / "out.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "out.png"));
    const auto rep = nlohmann::json::parse(test::read_text(dir / "out.json"));
    EXPECT_EQ(rep["schema"], "partasm.assembly/1");
    EXPECT_EQ(rep["model"], "poses:kit.truth.json");
    EXPECT_EQ(rep["parts"].size(), 6u);
    EXPECT_TRUE(rep["timings_ms"].contains("sampling"));
    // The chair fixture stands on the floor already, so floor placement gives it back exactly.
    const auto d =
        run_partasm("diff " + q(dir / "chair.glb") + " " + q(dir / "out.glb") + " --tol 1e-5");
    EXPECT_EQ(d.exit_code, 0) << d.out << d.err;
    EXPECT_NE(d.out.find("result: within"), std::string::npos) << d.out;
    // --json: one kit's report on standard output, as --report -.
    const auto j = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "j.glb") +
                               " --poses " + q(dir / "kit.truth.json") + " --json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    EXPECT_EQ(nlohmann::json::parse(j.out)["parts"].size(), 6u);
    EXPECT_EQ(
        run_partasm("assemble " + q(dir / "kit.glb") + " -o " + q(dir / "k.glb") + " --poses " +
                    q(dir / "kit.truth.json") + " --json --report " + q(dir / "k.json"))
            .exit_code,
        1);
}

TEST(AssembleCli, RefinesTheNetworksPosesByDefaultAndKnownPosesOnlyWhenAsked) {
    const fs::path network = fs::path(PARTASM_SOURCE_DIR) / "assets" / "models" / "network";
    if (!fs::exists(network / "model.json")) GTEST_SKIP() << "no bundled network";
    test::TempDir dir;
    write_kit(dir.path(), "kit", 5);
    const auto report = [&](const std::string& args) {
        const auto r = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " +
                                   q(dir / "out.glb") + " --json " + args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return nlohmann::json::parse(r.out);
    };
    // A network: the default steps ran (docs/assembly.md "Refinement"), timed.
    const std::string net = "--model " + q(network);
    const auto model = report(net);
    ASSERT_TRUE(model.contains("refine")) << model.dump();
    EXPECT_EQ(model["refine"]["steps"], "snap,symmetry");
    EXPECT_TRUE(model["refine"].contains("aligned"));
    EXPECT_TRUE(model["timings_ms"].contains("refine"));
    EXPECT_FALSE(model.contains("template"));  // only a library copies a template
    EXPECT_FALSE(report(net + " --no-refine").contains("refine"));
    EXPECT_EQ(report(net + " --refine")["refine"]["steps"], "snap,contact,symmetry,align,floor");
    // The bundled default, a template library: its poses as they are, unless asked.
    const auto library = report("");
    EXPECT_FALSE(library.contains("refine"));
    EXPECT_TRUE(library["template"]["id"].is_string()) << library.dump();
    EXPECT_EQ(report("--refine-steps snap")["refine"]["steps"], "snap");
    // Known poses are used as they are, unless a refinement is asked for.
    const std::string poses = "--poses " + q(dir / "kit.truth.json");
    EXPECT_FALSE(report(poses).contains("refine"));
    EXPECT_FALSE(report(poses).contains("template"));
    EXPECT_EQ(report(poses + " --refine-steps align")["refine"]["steps"], "align");
}

TEST(AssembleCli, CandidatesDirHoldsEveryCandidateAndTheKeptOneIsTheOutput) {
    test::TempDir dir;
    write_kit(dir.path(), "kit", 5);
    // The bundled library: candidate k is the k-th nearest template's assembly, unrefined, as
    // the kept one is, so the kept candidate's file is the output itself.
    const auto r = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "out.glb") +
                               " --samples 3 --candidates-dir " + q(dir / "cand") + " --report " +
                               q(dir / "out.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto rep = nlohmann::json::parse(test::read_text(dir / "out.json"));
    ASSERT_EQ(rep["selection"]["candidates"].size(), 3u) << rep.dump();
    const int chosen = rep["selection"]["chosen"];
    // Each candidate names the template it copied, cheapest first; the kept one's is the
    // report's "template".
    std::set<std::string> ids;
    for (int k = 0; k < 3; ++k) {
        const auto& t = rep["selection"]["candidates"][std::size_t(k)]["template"];
        ASSERT_TRUE(t.is_object()) << rep.dump();
        ids.insert(t["id"].get<std::string>());
        if (k > 0)
            EXPECT_GE(t["cost"].get<double>(),
                      rep["selection"]["candidates"][std::size_t(k - 1)]["template"]["cost"]
                          .get<double>());
        if (k == chosen) EXPECT_EQ(t, rep["template"]);
    }
    EXPECT_EQ(ids.size(), 3u);
    for (int k = 0; k < 3; ++k) {
        const fs::path f = dir / "cand" / ("candidate-" + std::to_string(k) + ".glb");
        ASSERT_TRUE(fs::exists(f)) << f;
        EXPECT_EQ(io::import_scene(f.string()).parts.size(), 6u) << f;
        const auto d = run_partasm("diff " + q(dir / "out.glb") + " " + q(f) + " --tol 1e-6");
        EXPECT_EQ(d.exit_code == 0, k == chosen) << k << ": " << d.out << d.err;
    }
    EXPECT_EQ(std::distance(fs::directory_iterator(dir / "cand"), fs::directory_iterator()), 3);
    // Names sort: zero-padded to the digits of samples - 1; the output's format.
    ASSERT_EQ(run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "out.obj") +
                          " --samples 11 --candidates-dir " + q(dir / "c11"))
                  .exit_code,
              0);
    EXPECT_TRUE(fs::exists(dir / "c11" / "candidate-00.obj"));
    EXPECT_TRUE(fs::exists(dir / "c11" / "candidate-10.obj"));
    EXPECT_FALSE(fs::exists(dir / "c11" / "candidate-0.obj"));
    // One kit only: a usage error in batch mode, nothing written.
    const auto b = run_partasm("-q assemble " + q(dir / "kit.glb") + " --out-dir " +
                               q(dir / "batch") + " --candidates-dir " + q(dir / "cb"));
    EXPECT_EQ(b.exit_code, 1) << b.err;
    EXPECT_NE(b.err.find("--candidates-dir"), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(dir / "cb"));
}

TEST(AssembleCli, UsageAndModelErrors) {
    test::TempDir dir;
    write_kit(dir.path(), "kit", 5);
    // No -o.
    auto r =
        run_partasm("assemble " + q(dir / "kit.glb") + " --poses " + q(dir / "kit.truth.json"));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    // Unknown output format: nothing is read or written.
    r = run_partasm("assemble " + q(dir / "kit.glb") + " -o " + q(dir / "out.xyz") + " --poses " +
                    q(dir / "kit.truth.json"));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    // --fixed cannot be served by known poses.
    r = run_partasm("assemble " + q(dir / "kit.glb") + " -o " + q(dir / "out.glb") + " --poses " +
                    q(dir / "kit.truth.json") + " --fixed seat");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("in-process decoder"), std::string::npos) << r.err;
    // An unknown --select rule: a usage error naming the option, nothing written.
    r = run_partasm("assemble " + q(dir / "kit.glb") + " -o " + q(dir / "out.glb") + " --poses " +
                    q(dir / "kit.truth.json") + " --samples 2 --select best");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("--select"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
    // No bundled model: a clear model error (exit 3) naming where it looked.
    r = test::run_shell("PARTASM_DEFAULT_MODEL=" + q(dir / "nowhere") + " " +
                        shell_quote(test::executable()) + " assemble " + q(dir / "kit.glb") +
                        " -o " + q(dir / "out.glb"));
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("default model"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
}

TEST(AssembleCli, BatchRecordsFailuresResumesAndShards) {
    test::TempDir dir;
    const fs::path kits = dir / "kits", poses = dir / "poses", out = dir / "out";
    fs::create_directories(kits);
    fs::create_directories(poses);
    for (int k = 0; k < 3; ++k) {
        write_kit(kits, "c" + std::to_string(k), 10 + k);
        fs::rename(kits / ("c" + std::to_string(k) + ".truth.json"),
                   poses / ("c" + std::to_string(k) + ".json"));
    }
    test::write_text(kits / "broken.glb", "not a glb");
    fs::copy_file(poses / "c0.json", poses / "broken.json");
    const std::string base = "assemble " + q(kits) + " --out-dir " + q(out) + " --poses " +
                             q(poses) + " --shard-size 2 --progress none";
    // One kit fails: the batch goes on and, as preprocess, exits 0 when some kits were
    // assembled; --strict (below) makes any failure the batch's one error.
    auto r = run_partasm(base + " --thumbnails --thumbnail-size 32");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("3 of 4 kits assembled, 1 failed"), std::string::npos) << r.out;
    for (int k = 0; k < 3; ++k) {
        const std::string id = "c" + std::to_string(k);
        EXPECT_TRUE(fs::exists(out / (id + ".glb"))) << id;
        EXPECT_TRUE(fs::exists(out / (id + ".json"))) << id;
        EXPECT_TRUE(fs::exists(out / (id + ".png"))) << id;
    }
    EXPECT_FALSE(fs::exists(out / "broken.glb"));
    const std::string failures = test::read_text(out / "failures.jsonl");
    const auto f = nlohmann::json::parse(failures.substr(0, failures.find('\n')));
    EXPECT_EQ(f["id"], "broken");
    EXPECT_EQ(f["stage"], "import");
    {
        const auto strict = run_partasm("assemble " + q(kits) + " --out-dir " + q(dir / "strict") +
                                        " --poses " + q(poses) + " --progress none --strict");
        EXPECT_EQ(strict.exit_code, 2) << strict.err;  // broken.glb is malformed: its kind
        EXPECT_EQ(strict.err.find("partasm: error: "), strict.err.rfind("partasm: error: "))
            << strict.err;
        EXPECT_NE(strict.err.find("1 of 4 inputs failed"), std::string::npos) << strict.err;
        EXPECT_NE(strict.err.find("broken.glb: truncated GLB"), std::string::npos) << strict.err;
        EXPECT_TRUE(fs::exists(dir / "strict" / "c2.glb"));  // the rest still assembled
    }
    // Resume: every shard is finished, nothing is redone.
    r = run_partasm(base + " --resume");
    EXPECT_NE(r.out.find("(2 skipped)"), std::string::npos) << r.out;
    r = run_partasm(base + " --resume --json");
    {
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["kits"], 4);
        EXPECT_EQ(j["shards_skipped"], 2);
        EXPECT_EQ(j["processed_now"], 0);
    }
    // A shard selection runs only its shards.
    const fs::path out2 = dir / "out2";
    r = run_partasm("assemble " + q(kits) + " --out-dir " + q(out2) + " --poses " + q(poses) +
                    " --shard-size 2 --progress none --shard 1/2");
    EXPECT_EQ(r.exit_code, 0) << r.err;  // shard 1 = c2 (ids sorted: broken, c0 | c1, c2)
    EXPECT_TRUE(fs::exists(out2 / "c1.glb"));
    EXPECT_TRUE(fs::exists(out2 / "c2.glb"));
    EXPECT_FALSE(fs::exists(out2 / "c0.glb"));
}

TEST(DiffCli, ModelsAndReportsExitByTolerance) {
    test::TempDir dir;
    io::Scene a = test::make_chair_scene();
    io::export_scene(a, (dir / "a.glb").string());
    a.parts[2].transform(0, 3) += 1e-3;
    io::export_scene(a, (dir / "b.glb").string());
    auto r = run_partasm("diff " + q(dir / "a.glb") + " " + q(dir / "a.glb"));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    r = run_partasm("diff " + q(dir / "a.glb") + " " + q(dir / "b.glb"));
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.out.find("part 'leg_2'"), std::string::npos) << r.out;
    r = run_partasm("diff " + q(dir / "a.glb") + " " + q(dir / "b.glb") + " --tol 0.01 --json");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["within_tolerance"], true);
    EXPECT_EQ(j["parts"].size(), 6u);
    EXPECT_EQ(j["parts"][0]["hash_a"].get<std::string>().size(), 16u);

    io::AssemblyReport ra;
    ra.parts = {{"p", Eigen::Matrix4d::Identity(), 0}};
    io::AssemblyReport rb = ra;
    rb.parts[0].matrix(2, 3) = 0.5;
    io::write_assembly_report(ra, (dir / "a.json").string());
    io::write_assembly_report(rb, (dir / "b.json").string());
    EXPECT_EQ(run_partasm("diff " + q(dir / "a.json") + " " + q(dir / "a.json")).exit_code, 0);
    EXPECT_EQ(run_partasm("diff " + q(dir / "a.json") + " " + q(dir / "b.json")).exit_code, 1);
    test::write_text(dir / "c.json", "{}");
    EXPECT_EQ(run_partasm("diff " + q(dir / "a.json") + " " + q(dir / "c.json")).exit_code, 2);
}

}  // namespace
}  // namespace partasm
