// scripts/make-model.sh (`make model`): the one command that regenerates the bundled model, run
// end to end on a tiny data set and a tiny network, into a temporary folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

std::vector<nlohmann::json> read_jsonl(const fs::path& path) {
    std::vector<nlohmann::json> out;
    std::istringstream in(test::read_text(path));
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) out.push_back(nlohmann::json::parse(line));
    return out;
}

TEST(MakeModelScript, RunsEveryStageLegByLegAndResumesAsANoOp) {
    test::TempDir dir;
    const std::string tiny =
        R"("layers": 1, "d_model": 16, "heads": 2, "ff_dim": 32, "points": 32, "noise_dim": 2,
        "batch_size": 2, "samples": 2, "match_points": 8, "val_shapes": 4, "seed": 3, "lr": 0.001)";
    test::write_text(dir / "stage1.json", "{" + tiny + R"(, "epochs": 1})");
    test::write_text(dir / "finetune.json",
                     "{" + tiny + R"(, "epochs": 1, "augment_flip": 0.2, "augment_noise": 0.002})");
    test::write_text(
        dir / "stage2.json",
        "{" + tiny +
            R"(, "epochs": 1, "stage": "inprocess", "decoder_layers": 1, "part_drop": 0.2})");
    const fs::path build = fs::path(test::executable()).parent_path();
    // A synth set of an older generator version in the work folder is made again (with its data).
    fs::create_directories(dir / "work" / "synth");
    fs::create_directories(dir / "work" / "data");
    test::write_text(dir / "work" / "synth" / "manifest.json",
                     R"({"generator": "partasm-synth 0.9", "shapes": []})");
    test::write_text(dir / "work" / "data" / "stale", "x");
    // The synth set stands in for the real corpus (FURNITURE): any input preprocess takes.
    const std::string cmd =
        "SYNTH_COUNT=3 THREADS=1 STAGE1_EPOCHS='1 2' CONFIG=" +
        test::shell_quote((dir / "stage1.json").string()) +
        " FINETUNE_CONFIG=" + test::shell_quote((dir / "finetune.json").string()) +
        " FINETUNE=1 CORPUS_REPEAT=2 FURNITURE=" +
        test::shell_quote((dir / "work" / "synth").string()) +
        " INPROCESS_CONFIG=" + test::shell_quote((dir / "stage2.json").string()) +
        " DEST=" + test::shell_quote((dir / "dest").string()) +
        " LOGS=" + test::shell_quote((dir / "logs").string()) + " bash " +
        test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/make-model.sh") + " " +
        test::shell_quote(build.string()) + " " + test::shell_quote((dir / "work").string());
    const test::RunResult r = test::run_shell(cmd, 600);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("made by another generator version"), std::string::npos) << r.err;
    EXPECT_EQ(test::read_text(dir / "work" / "synth" / "manifest.json").find("partasm-synth 0.9"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "work" / "data" / "stale"));

    // Stage 1 ran two legs: epoch 1 under a one-epoch cosine, then a resume stretched to two
    // epochs, whose first step starts again from half the peak rate (a warm restart).
    const auto log = read_jsonl(dir / "work" / "run" / "metrics.jsonl");
    std::vector<nlohmann::json> steps;
    for (const auto& j : log)
        if (j.contains("lr")) steps.push_back(j);
    ASSERT_GE(steps.size(), 2u);
    ASSERT_EQ(steps.size() % 2, 0u) << "two epochs of equal length";
    const std::size_t per_epoch = steps.size() / 2;
    EXPECT_EQ(steps.back()["epoch"], 2);
    const double last_of_leg1 = steps[per_epoch - 1]["lr"].get<double>();
    const double first_of_leg2 = steps[per_epoch]["lr"].get<double>();
    EXPECT_GT(first_of_leg2, last_of_leg1) << "the second leg restarts the schedule";
    EXPECT_NEAR(first_of_leg2, 0.0005, 0.0001) << "cosine at half of two epochs: half the peak";
    const nlohmann::json m1 =
        nlohmann::json::parse(test::read_text(dir / "work" / "run" / "model.json"));
    EXPECT_EQ(m1["training"]["options"]["epochs"], 2);

    // The fine-tuning leg: stage 1's weights on both data sets, the corpus twice per epoch.
    const nlohmann::json mix =
        nlohmann::json::parse(test::read_text(dir / "work" / "run-mix" / "model.json"));
    ASSERT_EQ(mix["dataset"]["sources"].size(), 2u) << mix["dataset"].dump();  // synth, corpus
    EXPECT_EQ(mix["dataset"]["sources"][1]["repeat"], 2);
    EXPECT_EQ(mix["training"]["options"]["init"], (dir / "work" / "run").string());
    EXPECT_DOUBLE_EQ(mix["training"]["options"]["augment_flip"].get<double>(), 0.2);

    // Stage 2 and the copy: the in-process model, with the three logs beside it.
    for (const char* f : {"model.json", "model.safetensors"})
        EXPECT_TRUE(fs::exists(dir / "dest" / f)) << f;
    for (const char* f : {"metrics.jsonl", "metrics-finetune.jsonl", "metrics-inprocess.jsonl"})
        EXPECT_TRUE(fs::exists(dir / "logs" / f)) << f;
    const nlohmann::json m2 = nlohmann::json::parse(test::read_text(dir / "dest" / "model.json"));
    EXPECT_EQ(m2["stage"], "inprocess");
    EXPECT_EQ(m2["architecture"]["part_order"], "size");

    // Run again: every stage resumes at its end and trains nothing more.
    const test::RunResult again = test::run_shell(cmd, 600);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(read_jsonl(dir / "work" / "run" / "metrics.jsonl").size(), log.size());
    EXPECT_EQ(read_jsonl(dir / "logs" / "metrics-finetune.jsonl").size(),
              read_jsonl(dir / "work" / "run-mix" / "metrics.jsonl").size());
    const auto ip = read_jsonl(dir / "work" / "run-inprocess" / "metrics.jsonl");
    EXPECT_EQ(read_jsonl(dir / "logs" / "metrics-inprocess.jsonl").size(), ip.size());
}

}  // namespace
}  // namespace partasm
