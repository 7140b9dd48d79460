// The torch-free inference engine (model/engine/engine.h) against libtorch
// (model/train/assembly_model.h): the same model files, the same noise, the same poses within 1e-4.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/error.h"
#include "model/train/assembly_model.h"
#include "model/engine/engine.h"
#include "model/engine/engine_pose_provider.h"
#include "model/train/model_pose_provider.h"
#include "model/train/networks.h"
#include "tests/model/model_fixtures.h"
#include "tests/model/random_model.h"
#include "tests/support/test_support.h"

namespace partasm::model {
namespace {

namespace fs = std::filesystem;

constexpr double kTolerance = 1e-4;

ModelConfig small_config(Architecture arch, EncodingMode enc, int noise_dim) {
    return {.architecture = arch,
            .layers = 3,
            .d_model = 32,
            .heads = 4,
            .ff_dim = 48,
            .points = 40,
            .noise_dim = noise_dim,
            .max_parts = 8,
            .encoding = enc,
            .decoder_layers = 2};
}

using test::write_random_model;

std::vector<io::ShapeRecord> shapes_of(const std::vector<int>& parts, int points, unsigned seed) {
    std::vector<io::ShapeRecord> out;
    for (std::size_t i = 0; i < parts.size(); ++i)
        out.push_back(test::make_shape("s" + std::to_string(i), parts[i], points,
                                       seed + unsigned(i), i % 2 == 0));
    return out;
}

double max_abs_diff(const io::PoseMatrix& a, const io::PoseMatrix& b) {
    EXPECT_EQ(a.rows(), b.rows());
    if (a.rows() != b.rows()) return 1e9;
    return (a - b).cwiseAbs().maxCoeff();
}

// Every layer of every sample of every shape, torch (padded batches of 3) vs the engine.
void expect_same_predictions(const std::string& model_dir, const std::vector<io::ShapeRecord>& recs,
                             int samples, bool zero_first) {
    const AssemblyModel torch_model = AssemblyModel::load(model_dir);
    const InferenceEngine engine = InferenceEngine::load(model_dir, EngineOptions{16});
    PredictOptions o;
    o.samples = samples;
    o.seed = 17;
    o.zero_noise_first = zero_first;
    o.batch_size = 3;
    const auto ptrs = test::record_pointers(recs);
    const auto a = torch_model.predict(ptrs, o);
    const auto b = engine.predict(ptrs, o);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i].poses.size(), b[i].poses.size());
        for (std::size_t s = 0; s < a[i].poses.size(); ++s) {
            ASSERT_EQ(a[i].poses[s].size(), b[i].poses[s].size());
            for (std::size_t l = 0; l < a[i].poses[s].size(); ++l)
                EXPECT_LT(max_abs_diff(a[i].poses[s][l], b[i].poses[s][l]), kTolerance)
                    << "shape " << i << " sample " << s << " layer " << l;
        }
    }
    // Samples differ (the noise is used) unless the model has none.
    if (samples > 1 && torch_model.config().noise_dim > 0)
        EXPECT_GT(max_abs_diff(b[0].final_poses(0), b[0].final_poses(1)), 1e-6);
}

struct Case {
    Architecture arch;
    EncodingMode enc;
    int noise_dim;
};

class EngineParity : public ::testing::TestWithParam<Case> {};

TEST_P(EngineParity, RandomModelGivesLibtorchPoses) {
    const Case k = GetParam();
    test::TempDir dir;
    write_random_model(dir.path(), small_config(k.arch, k.enc, k.noise_dim), false, 3);
    // Part counts 2..8 in padded batches (P = 8 and 5), one shape with a single class pair.
    expect_same_predictions(dir.path().string(), shapes_of({2, 5, 8, 3, 7}, 40, 20), 3, true);
    expect_same_predictions(dir.path().string(), shapes_of({4}, 40, 40), 2, false);
}

INSTANTIATE_TEST_SUITE_P(Architectures, EngineParity,
                         ::testing::Values(Case{Architecture::transformer, EncodingMode::both, 4},
                                           Case{Architecture::transformer, EncodingMode::inter, 4},
                                           Case{Architecture::transformer, EncodingMode::intra, 0},
                                           Case{Architecture::transformer, EncodingMode::none, 4},
                                           Case{Architecture::global, EncodingMode::both, 4},
                                           Case{Architecture::global, EncodingMode::none, 0}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                             return std::string(to_string(info.param.arch)) + "_" +
                                    to_string(info.param.enc) + "_noise" +
                                    std::to_string(info.param.noise_dim);
                         });

void expect_same_inprocess(const std::string& model_dir, const std::vector<io::ShapeRecord>& recs) {
    const AssemblyModel torch_model = AssemblyModel::load(model_dir);
    const InferenceEngine engine = InferenceEngine::load(model_dir);
    ASSERT_EQ(engine.stage(), "inprocess");
    std::vector<std::vector<bool>> placed;
    for (std::size_t i = 0; i < recs.size(); ++i) {
        std::vector<bool> m(recs[i].part_count(), false);
        for (std::size_t p = 0; p < m.size(); ++p) m[p] = (p + i) % 3 == 0;  // 1..3 placed parts
        placed.push_back(m);
    }
    PredictOptions o;
    o.samples = 2;
    o.seed = 5;
    o.zero_noise_first = true;
    o.batch_size = 2;
    const auto ptrs = test::record_pointers(recs);
    const auto a = torch_model.predict_inprocess(ptrs, placed, o);
    const auto b = engine.predict_inprocess(ptrs, placed, o);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i].size(), 2u);
        ASSERT_EQ(b[i].size(), 2u);
        for (std::size_t s = 0; s < 2; ++s) {
            EXPECT_LT(max_abs_diff(a[i][s], b[i][s]), kTolerance)
                << "shape " << i << " sample " << s;
            for (std::size_t p = 0; p < placed[i].size(); ++p)
                if (placed[i][p])
                    EXPECT_EQ(b[i][s].row(Eigen::Index(p)), recs[i].poses.row(Eigen::Index(p)));
        }
    }
}

TEST(EngineParity, InprocessDecoderGivesLibtorchPoses) {
    test::TempDir dir;
    write_random_model(dir.path(), small_config(Architecture::transformer, EncodingMode::both, 4),
                       true, 9);
    expect_same_inprocess(dir.path().string(), shapes_of({2, 6, 8, 4}, 40, 60));
}

// With nothing placed the decoder would attend to an empty memory (NaN poses): both
// implementations refuse it, naming the shape.
TEST(EngineParity, InprocessWithNothingPlacedIsAUsageError) {
    test::TempDir dir;
    write_random_model(dir.path(), small_config(Architecture::transformer, EncodingMode::both, 4),
                       true, 9);
    const auto recs = shapes_of({3}, 40, 60);
    const std::vector<std::vector<bool>> none = {std::vector<bool>(3, false)};
    for (int impl = 0; impl < 2; ++impl) {
        try {
            if (impl == 0)
                AssemblyModel::load(dir.path().string()).predict_inprocess(test::record_pointers(recs), none);
            else
                InferenceEngine::load(dir.path().string()).predict_inprocess(test::record_pointers(recs), none);
            ADD_FAILURE() << "implementation " << impl << " accepted a mask with nothing placed";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::usage);
            EXPECT_NE(std::string(e.what()).find("at least one placed part"), std::string::npos)
                << e.what();
            EXPECT_NE(std::string(e.what()).find(recs[0].shape_id), std::string::npos) << e.what();
        }
    }
}

// Trained weights (not just initialisation): a tiny assembly model and its in-process stage.
TEST(EngineParity, TinyTrainedModelsGiveLibtorchPoses) {
    test::TempDir dir;
    std::vector<io::ShapeRecord> recs;
    for (int i = 0; i < 4; ++i)
        recs.push_back(test::make_shape("t" + std::to_string(i), 3 + i % 3, 32, 300 + i, true));
    test::write_dataset(dir.path() / "data", recs);
    TrainOptions o = test::tiny_train_options(dir.path() / "data", dir.path() / "assembly");
    o.epochs = 2;
    o.lr = 1e-2;
    train(o);
    expect_same_predictions((dir.path() / "assembly").string(), recs, 3, true);
    o.out = (dir.path() / "inprocess").string();
    o.stage = "inprocess";
    o.init = (dir.path() / "assembly").string();
    o.epochs = 1;
    train(o);
    expect_same_inprocess((dir.path() / "inprocess").string(), recs);
}

// What `partasm assemble` asks (pipeline::PoseProvider), with and without fixed parts: the engine's
// provider and the libtorch one give the same candidates.
TEST(EngineParity, PoseProvidersAgreeWithAndWithoutFixedParts) {
    test::TempDir dir;
    write_random_model(dir.path(), small_config(Architecture::transformer, EncodingMode::both, 4),
                       true, 13);
    EnginePoseProvider engine(dir.path().string(), "m");
    ModelPoseProvider torch_provider(dir.path().string(), "m");
    EXPECT_EQ(engine.name(), "m");
    EXPECT_EQ(engine.max_parts(), 8u);
    EXPECT_EQ(engine.points(), 40);
    EXPECT_TRUE(engine.supports_fixed());
    pipeline::PreparedKit kit;
    kit.record = test::make_shape("kit", 6, 40, 77);
    for (const std::vector<int>& fixed : {std::vector<int>{}, std::vector<int>{0, 3}}) {
        pipeline::PoseRequest req;
        req.samples = 3;
        req.seed = 21;
        req.fixed = fixed;
        const auto a = torch_provider.predict(kit, req), b = engine.predict(kit, req);
        ASSERT_EQ(a.size(), 3u);
        ASSERT_EQ(b.size(), 3u);
        for (std::size_t s = 0; s < 3; ++s)
            EXPECT_LT(max_abs_diff(a[s], b[s]), kTolerance) << "sample " << s;
        for (int f : fixed) EXPECT_EQ(b[1].row(f), kit.record.poses.row(f));
    }
}

TEST(EngineParity, NoiseIsSeededAndSampleZeroIsZero) {
    const auto a = shape_noise(3, 1, 3, 8, 4, true), b = shape_noise(3, 1, 3, 8, 4, true),
               c = shape_noise(3, 2, 3, 8, 4, true);
    ASSERT_EQ(a.size(), 3u * 8u * 4u);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
    for (int k = 0; k < 32; ++k) EXPECT_EQ(a[std::size_t(k)], 0.0f);
    // More samples keep the earlier ones.
    const auto more = shape_noise(3, 1, 4, 8, 4, true);
    EXPECT_TRUE(std::equal(a.begin(), a.end(), more.begin()));
    double mean = 0, var = 0;
    const auto big = shape_noise(1, 0, 1, 200, 50, false);
    for (float x : big) mean += x;
    mean /= double(big.size());
    for (float x : big) var += (x - mean) * (x - mean);
    var /= double(big.size());
    EXPECT_NEAR(mean, 0.0, 0.05);
    EXPECT_NEAR(var, 1.0, 0.05);
}

void expect_engine_error(const fs::path& dir, const std::string& needle) {
    try {
        InferenceEngine::load(dir.string());
        FAIL() << "loaded: " << needle;
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("model.safetensors"), std::string::npos) << e.what();
    }
}

// Rewrites model.safetensors through `edit` and drops the hash so the tensor checks are reached.
template <class F>
void edit_weights(const fs::path& dir, F edit) {
    io::SafetensorsFile f = io::read_safetensors((dir / "model.safetensors").string());
    edit(f);
    io::write_safetensors((dir / "model.safetensors").string(), f);
    nlohmann::json j = nlohmann::json::parse(test::read_text(dir / "model.json"));
    j.erase("weights_sha256");
    test::write_text(dir / "model.json", j.dump());
}

TEST(EngineLoad, MissingOrMisshapedTensorsAreModelErrors) {
    const ModelConfig c = small_config(Architecture::transformer, EncodingMode::both, 4);
    {
        test::TempDir d;
        write_random_model(d.path(), c, false, 1);
        edit_weights(d.path(), [](io::SafetensorsFile& f) {
            std::erase_if(f.tensors, [](const io::NamedTensor& t) {
                return t.name == "net.layers.1.norm2.bias";
            });
        });
        expect_engine_error(d.path(), "tensor 'net.layers.1.norm2.bias' is missing");
    }
    {
        test::TempDir d;
        write_random_model(d.path(), c, false, 1);
        edit_weights(d.path(), [](io::SafetensorsFile& f) {
            for (io::NamedTensor& t : f.tensors)
                if (t.name == "net.pointnet.l2.weight") {
                    t.shape = {64, 128};
                }
        });
        expect_engine_error(
            d.path(),
            "tensor 'net.pointnet.l2.weight' has shape [64, 128], the model needs [128, 64]");
    }
    {
        test::TempDir d;
        write_random_model(d.path(), c, false, 1);
        edit_weights(d.path(), [](io::SafetensorsFile& f) {
            io::NamedTensor t = f.tensors.front();
            t.name = "net.extra";
            f.tensors.push_back(t);
            std::sort(
                f.tensors.begin(), f.tensors.end(),
                [](const io::NamedTensor& a, const io::NamedTensor& b) { return a.name < b.name; });
        });
        expect_engine_error(d.path(), "unexpected tensor 'net.extra'");
    }
    {
        test::TempDir d;
        write_random_model(d.path(), c, false, 1);
        nlohmann::json j = nlohmann::json::parse(test::read_text(d.path() / "model.json"));
        j["stage"] = "inprocess";
        test::write_text(d.path() / "model.json", j.dump());
        expect_engine_error(d.path(), "tensor 'decoder.input_proj.weight' is missing");
    }
}

TEST(EngineLoad, RefusesShapesItCannotTakeAndOtherDevices) {
    test::TempDir d;
    write_random_model(d.path(), small_config(Architecture::transformer, EncodingMode::both, 4),
                       false, 1);
    const InferenceEngine engine = InferenceEngine::load(d.path().string());
    const auto too_many = shapes_of({9}, 40, 1), too_few = shapes_of({3}, 20, 1);
    EXPECT_THROW(engine.predict(test::record_pointers(too_many)), Error);
    EXPECT_THROW(engine.predict(test::record_pointers(too_few)), Error);
    PredictOptions o;
    o.device = "cuda";
    const auto ok = shapes_of({3}, 40, 1);
    try {
        engine.predict(test::record_pointers(ok), o);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
    }
    EXPECT_THROW(engine.predict_inprocess(test::record_pointers(ok), {{true, false, false}}),
                 Error);  // no decoder
}

}  // namespace
}  // namespace partasm::model
