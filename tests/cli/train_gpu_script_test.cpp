// scripts/train-gpu.sh (make model-gpu) end to end on the CPU with a tiny configuration, as the
// command's header says to try it: the whole recipe (synth, preprocess, stage 1, fine-tuning on a
// corpus, the decoder), what it leaves in OUT, a time budget that stops it with exit 75, and a
// resume on a fresh work folder (another machine) from OUT's run folders alone.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

const char* const kTiny = R"({"layers": 1, "d_model": 16, "heads": 2, "ff_dim": 16, "points": 32,
  "noise_dim": 4, "epochs": 1, "batch_size": 4, "samples": 1, "match_points": 8,
  "shape_loss_points": 8, "val_shapes": 2, "seed": 1)";

class TrainGpuScript : public ::testing::Test {
protected:
    void SetUp() override {
        bin_ = fs::path(PARTASM_EXECUTABLE).parent_path().string();
        test::write_text(dir_ / "stage1.json", std::string(kTiny) + "}");
        test::write_text(dir_ / "finetune.json", std::string(kTiny) + R"(, "lr": 0.0002})");
        test::write_text(dir_ / "inprocess.json",
                         std::string(kTiny) + R"(, "stage": "inprocess", "decoder_layers": 1})");
        // A stand-in for the real corpus (a CI machine has no sweethome3d-furniture): any
        // preprocessed data set with a train split will do.
        const test::RunResult r =
            test::make_synth_dataset(dir_ / "csynth", dir_ / "corpus", "table", 3, 5);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    test::RunResult script(const fs::path& work, const fs::path& out, const std::string& env) {
        const auto q = [](const fs::path& p) { return test::shell_quote(p.string()); };
        return test::run_shell(
            "DEVICE=cpu THREADS=1 SYNTH_COUNT=1 PARTASM_BIN=" + q(bin_) + " WORK=" + q(work) +
                " CORPUS=" + q(dir_ / "corpus") + " CONFIG=" + q(dir_ / "stage1.json") +
                " FINETUNE_CONFIG=" + q(dir_ / "finetune.json") +
                " INPROCESS_CONFIG=" + q(dir_ / "inprocess.json") + " " + env + " bash " +
                q(fs::path(PARTASM_SOURCE_DIR) / "scripts" / "train-gpu.sh") + " " + q(out),
            600);
    }
    test::TempDir dir_;
    std::string bin_;
};

TEST_F(TrainGpuScript, TrainsTheRecipeAndBringsBackOnlyWeightsLogsAndRuns) {
    const test::RunResult r = script(dir_ / "work", dir_ / "out", "");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::set<std::string> files;
    for (const auto& e : fs::directory_iterator(dir_ / "out"))
        files.insert(e.path().filename().string());
    EXPECT_EQ(files,
              (std::set<std::string>{"model.json", "model.safetensors", "logs.tar", "run.tar",
                                     "run-mix.tar", "run-inprocess.tar", "status.txt"}));
    const test::RunResult logs =
        test::run_shell("tar -tf " + test::shell_quote((dir_ / "out" / "logs.tar").string()), 30);
    EXPECT_NE(logs.out.find("metrics-finetune.jsonl"), std::string::npos) << logs.out;
    EXPECT_NE(logs.out.find("metrics-inprocess.jsonl"), std::string::npos) << logs.out;
    EXPECT_NE(test::read_text(dir_ / "out" / "status.txt").find("status: finished"),
              std::string::npos);
    // The model it brings back is a model: it assembles a kit (the decoder's run, encoder +
    // decoder).
    const std::string exe = test::shell_quote(PARTASM_EXECUTABLE);
    const test::RunResult a = test::run_shell(
        exe + " -q assemble --model " + test::shell_quote((dir_ / "out").string()) + " " +
            test::shell_quote((dir_ / "csynth").string() + "/table_000000.glb") + " -o " +
            test::shell_quote((dir_ / "a.glb").string()),
        120);
    EXPECT_EQ(a.exit_code, 0) << a.err;
    EXPECT_TRUE(fs::exists(dir_ / "a.glb"));

    // A fresh work folder (another machine) resumes from OUT's run folders: nothing is trained
    // again, and the same weights come out.
    const test::RunResult b = script(dir_ / "work2", dir_ / "out2",
                                     "RESUME=" + test::shell_quote((dir_ / "out").string()));
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_NE(b.err.find("resuming run-mix"), std::string::npos) << b.err;
    EXPECT_NE(b.err.find("nothing to train"), std::string::npos) << b.err;
    EXPECT_EQ(test::read_text(dir_ / "out" / "model.safetensors"),
              test::read_text(dir_ / "out2" / "model.safetensors"));
}

TEST_F(TrainGpuScript, ATimeBudgetStopsWithExit75AndAResumableRun) {
    // A budget spent before training starts: exit 75, nothing finished in OUT.
    const test::RunResult r = script(dir_ / "work", dir_ / "out", "MINUTES=0.0001");
    EXPECT_EQ(r.exit_code, 75) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "model.safetensors"));
    EXPECT_NE(test::read_text(dir_ / "out" / "status.txt").find("stopped at the time budget"),
              std::string::npos);
    EXPECT_EQ(script(dir_ / "work", dir_ / "out", "MINUTES=x").exit_code, 2);
}

TEST(TrainGpuScriptNoGpu, ExitsTwoNamingWhatIsMissing) {
    // DEVICE=cuda here: Debian's libtorch is CPU-only, so either no CUDA libtorch or no GPU.
    const test::RunResult r = test::run_shell(
        "TORCH_DIR=/nonexistent bash " +
            test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/train-gpu.sh") + " " +
            test::shell_quote((fs::temp_directory_path() / "partasm-no-gpu-out").string()),
        60);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("train-gpu: no CUDA libtorch"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace partasm
