// Training end to end on tiny synthetic datasets, through the public API (no torch here).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "io/error.h"
#include "model/train/assembly_model.h"
#include "model/train/metrics.h"
#include "model/train/evaluate.h"
#include "model/train/train.h"
#include "tests/model/model_fixtures.h"
#include "tests/support/test_support.h"

namespace partasm::model {
namespace {

namespace fs = std::filesystem;

// Rotations of at most 0.5 rad: the test is about the pipeline fitting, not about escaping the
// rotation Chamfer's local minima (which large random rotations of a tiny model run into).
std::vector<io::ShapeRecord> four_shapes(int points) {
    std::vector<io::ShapeRecord> recs;
    for (int i = 0; i < 4; ++i)
        recs.push_back(test::make_shape("train_" + std::to_string(i), 3 + i % 2, points, 100 + i,
                                        true, "train", 0.5f));
    for (int i = 0; i < 2; ++i) {
        io::ShapeRecord v = recs[i];
        v.shape_id = "val_" + std::to_string(i);
        v.split = "val";
        recs.push_back(v);
    }
    return recs;
}

TrainOptions tiny_options(const fs::path& data, const fs::path& out) {
    return test::tiny_train_options(data, out);
}

std::vector<nlohmann::json> read_log(const fs::path& run) {
    std::vector<nlohmann::json> out;
    std::ifstream in(run / "metrics.jsonl");
    std::string line;
    while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
    return out;
}

std::vector<nlohmann::json> step_lines(const std::vector<nlohmann::json>& log) {
    std::vector<nlohmann::json> out;
    for (const auto& j : log)
        if (!j.contains("val_pa")) out.push_back(j);
    return out;
}

TEST(Train, TinyModelOverfitsFourShapesToFullPartAccuracy) {
    test::TempDir dir;
    const auto recs = four_shapes(32);
    test::write_dataset(dir / "data", recs);
    TrainOptions o = tiny_options(dir / "data", dir / "run");
    o.model.noise_dim = 0;  // one deterministic assembly per shape
    o.samples = 1;
    o.batch_size = 4;
    o.lr = 3e-3;
    o.epochs = 400;
    o.val_every = 100;
    const TrainSummary s = train(o);
    EXPECT_EQ(s.steps, 400);
    const AssemblyModel m = AssemblyModel::load((dir / "run").string());
    std::vector<const io::ShapeRecord*> ptrs;
    std::vector<io::PoseMatrix> final_poses;
    for (int i = 0; i < 4; ++i) ptrs.push_back(&recs[i]);
    for (const ShapePrediction& p : m.predict(ptrs)) final_poses.push_back(p.final_poses(0));
    MetricTotals t;
    for (const ShapeScore& sc : score_shapes(ptrs, final_poses)) t.add(sc);
    std::string curve;
    for (const auto& j : read_log(dir / "run"))
        if (j["step"].get<int>() % 50 == 0 && !j.contains("val_pa"))
            curve += j["loss"].dump() + " ";
    EXPECT_DOUBLE_EQ(t.pooled_pa(), 1.0)
        << t.to_json().dump() << "\nloss every 50 steps: " << curve;
    EXPECT_DOUBLE_EQ(t.ca(), 1.0) << t.to_json().dump();
    EXPECT_LT(t.mean_scd(), 0.01);
    // The validation pass saw the two val copies and logged SCD/PA/CA.
    const auto log = read_log(dir / "run");
    const auto& last = log.back();
    ASSERT_TRUE(last.contains("val_pa")) << last.dump();
    EXPECT_DOUBLE_EQ(last["val_pa"].get<double>(), 1.0);
    EXPECT_EQ(last["step"], 400);
    EXPECT_TRUE(fs::exists(dir / "run" / "checkpoint.safetensors"));
    EXPECT_EQ(m.info()["dataset"]["train_shapes"], 4);
}

TEST(Train, ResumeRepeatsTheUninterruptedRun) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    TrainOptions straight = tiny_options(dir / "data", dir / "straight");
    straight.part_drop = 0.2;
    straight.lr_schedule = "cosine";
    straight.grad_clip = 1.0;
    train(straight);
    TrainOptions first = straight;
    first.out = (dir / "split").string();
    first.max_steps = 3;
    const TrainSummary a = train(first);
    EXPECT_TRUE(a.stopped_early);
    EXPECT_EQ(a.steps, 3);
    TrainOptions second = first;
    second.max_steps = 0;
    second.resume = true;
    const TrainSummary b = train(second);
    EXPECT_EQ(b.steps, 6);
    const auto l1 = step_lines(read_log(dir / "straight")),
               l2 = step_lines(read_log(dir / "split"));
    ASSERT_EQ(l1.size(), 6u);
    ASSERT_EQ(l2.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) {
        EXPECT_EQ(l1[i]["step"], l2[i]["step"]);
        EXPECT_EQ(l1[i]["loss"].get<double>(), l2[i]["loss"].get<double>()) << "step " << i + 1;
    }
    EXPECT_EQ(test::read_text(dir / "straight" / "model.safetensors"),
              test::read_text(dir / "split" / "model.safetensors"));
    // Validation lines too, including the epoch mean of the epoch that was interrupted.
    const auto val_lines = [](const std::vector<nlohmann::json>& log) {
        std::vector<std::string> out;
        for (const auto& j : log)
            if (j.contains("val_pa")) out.push_back(j.dump());
        return out;
    };
    EXPECT_EQ(val_lines(read_log(dir / "straight")), val_lines(read_log(dir / "split")));
}

TEST(Train, TimeBudgetStopsWithACheckpointThatResumesToTheSameRun) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    TrainOptions straight = tiny_options(dir / "data", dir / "straight");
    train(straight);
    TrainOptions first = straight;
    first.out = (dir / "budget").string();
    first.max_minutes = 1e-9;  // spent by the first step: it stops there
    const TrainSummary a = train(first);
    EXPECT_TRUE(a.stopped_early);
    EXPECT_EQ(a.steps, 1);
    EXPECT_TRUE(fs::exists(dir / "budget" / "checkpoint.safetensors"));
    TrainOptions second = first;
    second.max_minutes = 0;  // mutable on resume
    second.resume = true;
    const TrainSummary b = train(second);
    EXPECT_FALSE(b.stopped_early);
    EXPECT_EQ(b.steps, 6);
    EXPECT_EQ(test::read_text(dir / "straight" / "model.safetensors"),
              test::read_text(dir / "budget" / "model.safetensors"));
}

TEST(Train, AugmentedRunResumesExactlyAndDiffersFromThePlainOne) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    TrainOptions plain = tiny_options(dir / "data", dir / "plain");
    plain.epochs = 2;
    train(plain);
    TrainOptions straight = plain;
    straight.out = (dir / "straight").string();
    straight.augment_flip = 0.5;
    straight.augment_scale = 0.1;
    straight.augment_noise = 0.01;
    straight.augment_drop = 0.5;
    straight.augment_thicken = 1.0;
    straight.slot_shuffle = 0.5;
    train(straight);
    TrainOptions first = straight;
    first.out = (dir / "split").string();
    first.max_steps = 3;
    train(first);
    TrainOptions second = first;
    second.max_steps = 0;
    second.resume = true;
    train(second);
    const auto lp = step_lines(read_log(dir / "plain")),
               l1 = step_lines(read_log(dir / "straight")),
               l2 = step_lines(read_log(dir / "split"));
    ASSERT_EQ(l1.size(), 4u);
    ASSERT_EQ(l2.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i)
        EXPECT_EQ(l1[i]["loss"].get<double>(), l2[i]["loss"].get<double>()) << i;
    EXPECT_NE(lp[0]["loss"].get<double>(),
              l1[0]["loss"].get<double>());  // the augmentation took effect
    // Resuming with other augmentation options is refused like any other changed option.
    TrainOptions changed = second;
    changed.augment_noise = 0.02;
    EXPECT_THROW(train(changed), Error);
}

TEST(Train, SlotShuffleAloneChangesWhatTheNetworkSees) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    TrainOptions plain = tiny_options(dir / "data", dir / "plain");
    plain.epochs = 1;
    train(plain);
    TrainOptions shuffled = plain;
    shuffled.out = (dir / "shuffled").string();
    shuffled.slot_shuffle = 1.0;
    train(shuffled);
    const auto lp = step_lines(read_log(dir / "plain")),
               ls = step_lines(read_log(dir / "shuffled"));
    ASSERT_EQ(lp.size(), ls.size());
    bool differs = false;
    for (std::size_t i = 0; i < lp.size(); ++i)
        differs |= lp[i]["loss"].get<double>() != ls[i]["loss"].get<double>();
    EXPECT_TRUE(differs);
    TrainOptions bad = plain;
    bad.out = (dir / "bad").string();
    bad.slot_shuffle = 1.5;
    EXPECT_THROW(train(bad), Error);
}

TEST(Train, SeveralDataSetsWithRepeatsMakeOneEpochAndAreValidatedOneByOne) {
    test::TempDir dir;
    test::write_dataset(dir / "a", four_shapes(32));
    std::vector<io::ShapeRecord> other;
    for (int i = 0; i < 2; ++i)
        other.push_back(test::make_shape("b_" + std::to_string(i), 3, 32, 300 + i, true,
                                         i == 0 ? "train" : "val", 0.5f));
    test::write_dataset(dir / "b", other);
    TrainOptions o = tiny_options(dir / "a", dir / "run");
    o.data.push_back({(dir / "b").string(), 3});
    o.epochs = 1;
    o.batch_size = 1;
    const TrainSummary s = train(o);
    EXPECT_EQ(s.steps, 4 + 3);  // 4 shapes of a, 1 of b three times
    const auto log = read_log(dir / "run");
    ASSERT_TRUE(log.back().contains("val_by_source")) << log.back().dump();
    const nlohmann::json& by = log.back()["val_by_source"];
    ASSERT_EQ(by.size(), 2u);
    EXPECT_EQ(by[0]["val_shapes"], 2);
    EXPECT_EQ(by[1]["val_shapes"], 1);
    const AssemblyModel m = AssemblyModel::load((dir / "run").string());
    const nlohmann::json& ds = m.info()["dataset"];
    EXPECT_EQ(ds["train_shapes"], 5);
    ASSERT_EQ(ds["sources"].size(), 2u);
    EXPECT_EQ(ds["sources"][1]["repeat"], 3);
    EXPECT_EQ(ds["sources"][1]["train_shapes"], 1);
    TrainOptions bad = tiny_options(dir / "a", dir / "bad");
    bad.data.push_back({(dir / "b").string(), 0});
    EXPECT_THROW(train(bad), Error);
}

TEST(Train, FineTuningStartsFromTheModelAndTakesItsArchitecture) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    TrainOptions base = tiny_options(dir / "data", dir / "base");
    base.epochs = 2;
    train(base);
    TrainOptions ft = tiny_options(dir / "data", dir / "ft");
    ft.init = (dir / "base").string();
    ft.model.d_model = 64;  // ignored: the architecture is the init model's
    ft.lr = 1e-12;          // the weights barely move: the result is the init model's
    ft.epochs = 1;
    train(ft);
    const AssemblyModel a = AssemblyModel::load((dir / "base").string());
    const AssemblyModel b = AssemblyModel::load((dir / "ft").string());
    EXPECT_EQ(b.config().d_model, a.config().d_model);
    const auto recs = four_shapes(32);
    std::vector<const io::ShapeRecord*> ptrs = {&recs[0]};
    const io::PoseMatrix pa = a.predict(ptrs)[0].final_poses(0),
                         pb = b.predict(ptrs)[0].final_poses(0);
    EXPECT_LT((pa - pb).cwiseAbs().maxCoeff(), 1e-4f);
    // From scratch with the same options the prediction is another one.
    TrainOptions scratch = ft;
    scratch.init.clear();
    scratch.model.d_model = 32;
    scratch.out = (dir / "scratch").string();
    train(scratch);
    const io::PoseMatrix pc =
        AssemblyModel::load((dir / "scratch").string()).predict(ptrs)[0].final_poses(0);
    EXPECT_GT((pa - pc).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(Train, RefusesAnExistingRunUnknownKeysAndChangedOptionsOnResume) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    TrainOptions o = tiny_options(dir / "data", dir / "run");
    o.epochs = 1;
    train(o);
    try {
        train(o);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
        EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
    }
    TrainOptions changed = o;
    changed.resume = true;
    changed.model.layers = 3;
    try {
        train(changed);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
        EXPECT_NE(std::string(e.what()).find("'layers'"), std::string::npos) << e.what();
    }
    // The part order is an option of the run like the others (model/engine/part_order.h).
    TrainOptions reordered = o;
    reordered.resume = true;
    reordered.model.part_order = "dataset";
    try {
        train(reordered);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'part_order'"), std::string::npos) << e.what();
    }
    TrainOptions unknown_order = tiny_options(dir / "data", dir / "run3");
    apply_train_config(unknown_order, nlohmann::json{{"part_order", "random"}});
    EXPECT_THROW(train(unknown_order), Error);
    TrainOptions c = o;
    EXPECT_THROW(apply_train_config(c, nlohmann::json{{"layerz", 3}}), Error);
    EXPECT_THROW(apply_train_config(c, nlohmann::json{{"layers", "three"}}), Error);
    apply_train_config(c, nlohmann::json{{"layers", 4}, {"encoding", "intra"}, {"lr", 0.01}});
    EXPECT_EQ(c.model.layers, 4);
    EXPECT_EQ(c.model.encoding, EncodingMode::intra);
    EXPECT_DOUBLE_EQ(c.lr, 0.01);
    // Points the dataset does not have.
    TrainOptions p = tiny_options(dir / "data", dir / "run2");
    p.model.points = 64;
    EXPECT_THROW(train(p), Error);
}

TEST(Train, GlobalBaselineAndInprocessDecoderTrain) {
    test::TempDir dir;
    const auto recs = four_shapes(32);
    test::write_dataset(dir / "data", recs);
    TrainOptions g = tiny_options(dir / "data", dir / "global");
    g.model.architecture = Architecture::global;
    g.epochs = 2;
    const TrainSummary gs = train(g);
    EXPECT_EQ(gs.steps, 4);
    EXPECT_EQ(AssemblyModel::load((dir / "global").string()).config().architecture,
              Architecture::global);

    TrainOptions a = tiny_options(dir / "data", dir / "assembly");
    a.epochs = 2;
    a.part_drop = 0.2;
    train(a);
    TrainOptions d = tiny_options(dir / "data", dir / "inprocess");
    d.stage = "inprocess";
    d.init = (dir / "assembly").string();
    d.epochs = 2;
    // A decoder depth other than the one recorded in the assembly model's config: the model
    // file must record the decoder that was built (it recorded the encoder's before).
    d.model.decoder_layers = a.model.decoder_layers + 1;
    train(d);
    const AssemblyModel m = AssemblyModel::load((dir / "inprocess").string());
    EXPECT_EQ(m.stage(), "inprocess");
    EXPECT_EQ(m.config().decoder_layers, a.model.decoder_layers + 1);
    // Placed parts keep their known poses; the others get the decoder's.
    std::vector<std::vector<bool>> placed = {{true, false, true}};
    PredictOptions po;
    po.samples = 2;
    const auto out = m.predict_inprocess({&recs[0]}, placed, po);
    ASSERT_EQ(out.size(), 1u);
    ASSERT_EQ(out[0].size(), 2u);
    EXPECT_MATRIX_NEAR(out[0][1].row(0), recs[0].poses.row(0), 0.0);
    EXPECT_MATRIX_NEAR(out[0][1].row(2), recs[0].poses.row(2), 0.0);
    EXPECT_THROW(
        AssemblyModel::load((dir / "assembly").string()).predict_inprocess({&recs[0]}, placed),
        Error);
    // The decoder's stage validates the decoder (in-process, Eq. 12), not the frozen encoder:
    // its last validation is eval's in-process table on the same val shapes.
    const auto log = read_log(dir / "inprocess");
    const nlohmann::json& last = log.back();
    ASSERT_TRUE(last.contains("val_pa")) << last;
    EXPECT_EQ(last["val_kind"], "inprocess");
    EvalOptions eo;
    eo.model = (dir / "inprocess").string();
    eo.data = (dir / "data").string();
    eo.split = "val";
    eo.samples = 1;
    eo.gallery = 0;
    eo.progress = pipeline::ProgressMode::none;
    const pipeline::EvalReport rep = evaluate(eo);
    bool found = false;
    for (const pipeline::MetricTable& t : rep.tables) {
        if (t.title.rfind("In-process", 0) != 0) continue;
        found = true;
        EXPECT_NEAR(last["val_pa"].get<double>(), t.rows.back().pa, 1e-9);
        EXPECT_NEAR(last["val_ca"].get<double>(), t.rows.back().ca, 1e-9);
        EXPECT_NEAR(last["val_scd"].get<double>(), t.rows.back().scd, 1e-5);
    }
    EXPECT_TRUE(found);
}

TEST(Train, DecoderInitStartsTheDecoderFromAnotherModelsDecoder) {
    test::TempDir dir;
    const auto recs = four_shapes(32);
    test::write_dataset(dir / "data", recs);
    TrainOptions a = tiny_options(dir / "data", dir / "assembly");
    a.epochs = 1;
    train(a);
    TrainOptions d = tiny_options(dir / "data", dir / "decoder");
    d.stage = "inprocess";
    d.init = (dir / "assembly").string();
    d.epochs = 2;
    train(d);

    // One step at a vanishing rate from the trained decoder: the same predictions; from
    // scratch with the same seed: others.
    auto one_step = [&](const std::string& name, const std::string& from) {
        TrainOptions o = d;
        o.out = (dir / name).string();
        o.decoder_init = from;
        o.lr = 1e-12;
        o.max_steps = 1;
        train(o);
        return AssemblyModel::load(o.out);
    };
    const std::vector<std::vector<bool>> placed = {{true, false, true}};
    PredictOptions po;
    po.samples = 1;
    const auto want = AssemblyModel::load((dir / "decoder").string())
                          .predict_inprocess({&recs[0]}, placed, po)[0][0];
    const auto warm = one_step("warm", (dir / "decoder").string())
                          .predict_inprocess({&recs[0]}, placed, po)[0][0];
    const auto cold = one_step("cold", "").predict_inprocess({&recs[0]}, placed, po)[0][0];
    EXPECT_MATRIX_NEAR(warm, want, 1e-5);
    EXPECT_GT((cold - want).cwiseAbs().maxCoeff(), 1e-3);
    const nlohmann::json info =
        nlohmann::json::parse(test::read_text(dir / "warm" / "model.json"));
    EXPECT_EQ(info["training"]["options"]["decoder_init"], (dir / "decoder").string());

    // A model without a decoder, a decoder of another depth, and the assembly stage: refused.
    TrainOptions bad = d;
    bad.out = (dir / "bad1").string();
    bad.decoder_init = (dir / "assembly").string();
    EXPECT_THROW(train(bad), Error);
    bad.out = (dir / "bad2").string();
    bad.decoder_init = (dir / "decoder").string();
    bad.model.decoder_layers = d.model.decoder_layers + 1;
    EXPECT_THROW(train(bad), Error);
    TrainOptions stage1 = a;
    stage1.out = (dir / "bad3").string();
    stage1.decoder_init = (dir / "decoder").string();
    EXPECT_THROW(train(stage1), Error);
}

TEST(TrainCli, TrainsFromAConfigFileAndWritesTheLog) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    test::write_text(
        dir / "cfg.json",
        R"({"layers": 1, "d_model": 16, "heads": 2, "ff_dim": 32, "points": 32, "noise_dim": 2,
                         "max_parts": 8, "batch_size": 2, "samples": 2, "epochs": 5})");
    const std::string base = "--threads 1 train --data " +
                             test::shell_quote((dir / "data").string()) + " --config " +
                             test::shell_quote((dir / "cfg.json").string()) + " --progress off";
    // Flags override the config file.
    const test::RunResult r = test::run_partasm(base + " --epochs 2 --json --out-dir " +
                                                test::shell_quote((dir / "run").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    {
        const auto summary = nlohmann::json::parse(r.out);  // --json: the summary alone
        EXPECT_EQ(summary["steps"], 4);
        EXPECT_EQ(summary["total_steps"], 4);
        EXPECT_EQ(summary["start_step"], 0);
        EXPECT_EQ(summary["epochs_done"], 2);
        EXPECT_TRUE(summary["val_pa"].is_number());
        EXPECT_EQ(summary["model"], (dir / "run").string() + "/model.json");
    }
    const auto log = read_log(dir / "run");
    ASSERT_EQ(log.size(), 2u * 2 + 2);  // 2 epochs of 2 steps, one validation line each
    EXPECT_EQ(log[0]["step"], 1);
    EXPECT_EQ(log[0]["epoch"], 1);
    EXPECT_TRUE(log[0].contains("loss"));
    EXPECT_TRUE(log[2].contains("val_scd") && log[2].contains("val_pa") &&
                log[2].contains("val_ca"));
    const nlohmann::json model = nlohmann::json::parse(test::read_text(dir / "run" / "model.json"));
    EXPECT_EQ(model["architecture"]["layers"], 1);
    EXPECT_EQ(model["training"]["options"]["epochs"], 2);
    EXPECT_EQ(model["dataset"]["manifest_sha256"].get<std::string>().size(), 64u);
    EXPECT_NE(r.err.find("4 steps this run (steps 1..4 of 4, 2 epochs completed"),
              std::string::npos)
        << r.err;
    // A resume that stretches the run reports what it did; one of a finished run, that there was
    // nothing to do, with the true last loss from the log (issue 19 item 8).
    const std::string out = " --out-dir " + test::shell_quote((dir / "run").string());
    const test::RunResult more = test::run_partasm(base + " --epochs 3 --resume" + out);
    ASSERT_EQ(more.exit_code, 0) << more.err;
    EXPECT_NE(more.err.find("2 steps this run (steps 5..6 of 6, 1 epochs completed"),
              std::string::npos)
        << more.err;
    const test::RunResult again = test::run_partasm(base + " --epochs 3 --resume" + out);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    const std::string last = read_log(dir / "run").size() ? [&] {
        std::string l;
        for (const auto& j : read_log(dir / "run"))
            if (!j.contains("val_pa")) l = fmt::format("{:.5f}", j["loss"].get<double>());
        return l;
    }() : "";
    EXPECT_NE(again.err.find("nothing to train"), std::string::npos) << again.err;
    EXPECT_NE(again.err.find("last loss " + last), std::string::npos) << again.err;
    // Usage errors: unknown config key, bad value, existing run.
    test::write_text(dir / "bad.json", R"({"layerz": 2})");
    const test::RunResult bad =
        test::run_partasm("train --data " + test::shell_quote((dir / "data").string()) +
                          " --out-dir " + test::shell_quote((dir / "r2").string()) + " --config " +
                          test::shell_quote((dir / "bad.json").string()));
    EXPECT_EQ(bad.exit_code, 1);
    EXPECT_NE(bad.err.find("layerz"), std::string::npos) << bad.err;
    EXPECT_EQ(test::run_partasm(base + " --layers two --out-dir " +
                                test::shell_quote((dir / "r3").string()))
                  .exit_code,
              1);
    EXPECT_EQ(test::run_partasm(base + " --out-dir " + test::shell_quote((dir / "run").string()))
                  .exit_code,
              1);
    // A missing dataset is an input error.
    EXPECT_EQ(test::run_partasm("train --data /nonexistent/ds --out-dir " +
                                test::shell_quote((dir / "r4").string()))
                  .exit_code,
              2);
}

TEST(TrainCli, ProgressTakesTheBatchCommandsValues) {
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    const std::string base =
        "--threads 1 train --data " + test::shell_quote((dir / "data").string()) +
        " --layers 1 --d-model 16 --heads 2 --ff-dim 32 --points 32 --noise-dim 2 "
        "--max-parts 8 --batch-size 2 --samples 2 --epochs 1";
    // lines: plain progress lines (every 10 s and at the end), as preprocess and assemble print.
    const test::RunResult lines = test::run_partasm(base + " --progress lines --out-dir " +
                                                    test::shell_quote((dir / "a").string()));
    ASSERT_EQ(lines.exit_code, 0) << lines.err;
    EXPECT_NE(lines.err.find("epoch 1/1 step 2/2 loss"), std::string::npos) << lines.err;
    // none (and the older "off"): no progress lines; auto off a terminal means lines.
    for (const char* mode : {"none", "off"}) {
        const test::RunResult quiet =
            test::run_partasm(base + " --progress " + mode + " --out-dir " +
                              test::shell_quote((dir / mode).string()));
        ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
        EXPECT_EQ(quiet.err.find("step 2/2"), std::string::npos) << quiet.err;
    }
    const test::RunResult automatic =
        test::run_partasm(base + " --out-dir " + test::shell_quote((dir / "c").string()));
    ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
    EXPECT_NE(automatic.err.find("step 2/2"), std::string::npos) << automatic.err;
    const test::RunResult bad = test::run_partasm(base + " --progress loud --out-dir " +
                                                  test::shell_quote((dir / "d").string()));
    EXPECT_EQ(bad.exit_code, 1);
    EXPECT_NE(bad.err.find("expected auto, bar, lines or none"), std::string::npos) << bad.err;
}

TEST(TrainDistributed, TwoProcessesFollowTheCombinedBatch) {
    if (!distributed_available()) GTEST_SKIP() << "built without gloo (libgloo-dev)";
    test::TempDir dir;
    test::write_dataset(dir / "data", four_shapes(32));
    const std::string common =
        "--threads 1 train --data " + test::shell_quote((dir / "data").string()) +
        " --layers 1 --d-model 16 --heads 2 --ff-dim 32 --points 32 --noise-dim 2 "
        "--max-parts 8 --samples 2 --epochs 3 --progress off";
    const test::RunResult one = test::run_partasm(common + " --batch-size 4 --out-dir " +
                                                  test::shell_quote((dir / "one").string()));
    ASSERT_EQ(one.exit_code, 0) << one.err;
    std::mt19937 rng(std::random_device{}());
    const int port = 20000 + static_cast<int>(rng() % 20000);
    const std::string exe = test::shell_quote(test::executable());
    const std::string env =
        "MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(port) + " WORLD_SIZE=2";
    const std::string two = env + " RANK=1 " + exe + " " + common + " --batch-size 2 --out-dir " +
                            test::shell_quote((dir / "two").string()) + " & " + env + " RANK=0 " +
                            exe + " " + common + " --batch-size 2 --out-dir " +
                            test::shell_quote((dir / "two").string()) + "; r=$?; wait; exit $r";
    const test::RunResult r = test::run_shell(two, 120);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto a = step_lines(read_log(dir / "one")), b = step_lines(read_log(dir / "two"));
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_NEAR(a[i]["loss"].get<double>(), b[i]["loss"].get<double>(),
                    1e-4 * (1 + a[i]["loss"].get<double>()))
            << "step " << i + 1;
}

}  // namespace
}  // namespace partasm::model
