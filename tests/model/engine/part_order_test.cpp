// The network's part order (model/engine/part_order.h): sorted by canonical size, so that
// predictions do not depend on the order the parts come in; "dataset" keeps the old behaviour.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "io/error.h"
#include "model/train/assembly_model.h"
#include "model/engine/engine.h"
#include "model/engine/model_config.h"
#include "model/engine/part_order.h"
#include "tests/model/model_fixtures.h"
#include "tests/model/random_model.h"
#include "tests/support/test_support.h"

namespace partasm::model {
namespace {

namespace fs = std::filesystem;

TEST(PartOrder, SortsBySizeThenClassThenIndex) {
    io::ShapeRecord r = test::make_shape("s", 5, 40, 3, true);
    std::vector<double> size(5);
    for (int i = 0; i < 5; ++i) {
        const io::PointMatrix& c = r.points[std::size_t(i)];
        size[std::size_t(i)] = (c.colwise().maxCoeff() - c.colwise().minCoeff()).sum();
    }
    const std::vector<std::size_t> order = size_part_order(r);
    ASSERT_EQ(order.size(), 5u);
    for (std::size_t k = 1; k < order.size(); ++k) EXPECT_GE(size[order[k - 1]], size[order[k]]);
    // The twins (parts 0 and 1, one class, identical clouds) are adjacent, in index order.
    const auto a = std::find(order.begin(), order.end(), 0u),
               b = std::find(order.begin(), order.end(), 1u);
    EXPECT_EQ(b - a, 1);
    // Permuting the input gives the same parts in the same slots (up to the twins).
    const std::vector<std::size_t> reversed = {4, 3, 2, 1, 0};
    const io::ShapeRecord p = io::permute_parts(r, reversed);
    std::vector<std::string> names_r, names_p;
    for (std::size_t k : order) names_r.push_back(r.part_names[k]);
    for (std::size_t k : size_part_order(p)) names_p.push_back(p.part_names[k]);
    for (auto* n : {&names_r, &names_p})
        for (std::string& s : *n)
            if (s == "p1") s = "p0";  // the twins are interchangeable
    EXPECT_EQ(names_r, names_p);
    EXPECT_THROW(check_part_order("random"), Error);
}

TEST(PartOrder, NetworkOrderRestoresTheCallersRows) {
    const io::ShapeRecord r = test::make_shape("s", 4, 30, 8, false);
    const NetworkOrder keep({&r}, "dataset", 30);
    EXPECT_EQ(keep.records()[0], &r);  // no copy
    const NetworkOrder sorted({&r}, "size", 30);
    const io::ShapeRecord& n = *sorted.records()[0];
    const std::vector<std::size_t> order = size_part_order(r, 30);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(n.part_names[k], r.part_names[order[k]]);
    io::PoseMatrix poses = n.poses;  // network order
    sorted.restore(0, poses);
    EXPECT_EQ(poses, r.poses);
    const std::vector<bool> mask = {true, false, false, true};
    const std::vector<bool> m = sorted.to_network(0, mask);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(m[k], mask[order[k]]);
}

TEST(PartOrder, ConfigDefaultsToSizeAndOldFilesReadAsDataset) {
    EXPECT_EQ(ModelConfig{}.part_order, "size");
    EXPECT_EQ(to_json(ModelConfig{})["part_order"], "size");
    nlohmann::json old = to_json(ModelConfig{});
    old.erase("part_order");
    EXPECT_EQ(model_config_from_json(old).part_order, "dataset");
    old["part_order"] = "random";
    EXPECT_THROW(model_config_from_json(old), Error);
}

ModelConfig tiny(const std::string& part_order) {
    return {.layers = 2,
            .d_model = 32,
            .heads = 4,
            .ff_dim = 48,
            .points = 40,
            .noise_dim = 4,
            .max_parts = 8,
            .decoder_layers = 2,
            .part_order = part_order};
}

// Largest difference between the poses of r (rows in r's order) and those of the permuted
// record p (rows in p's order: p's row k is r's row perm[k]).
double permuted_diff(const io::PoseMatrix& a, const io::PoseMatrix& b,
                     const std::vector<std::size_t>& perm) {
    double d = 0;
    for (std::size_t k = 0; k < perm.size(); ++k)
        d = std::max<double>(
            d, (a.row(Eigen::Index(perm[k])) - b.row(Eigen::Index(k))).cwiseAbs().maxCoeff());
    return d;
}

// The same shape in two part orders gets the same pose for every part, by both implementations,
// for every noise sample and in-process; a "dataset"-order model does not.
TEST(PartOrder, PredictionsDoNotDependOnTheInputOrder) {
    test::TempDir dir;
    test::write_random_model(dir / "size", tiny("size"), true, 11);
    test::write_random_model(dir / "dataset", tiny("dataset"), false, 11);
    const io::ShapeRecord r = test::make_shape("s", 6, 40, 21, false);  // distinct sizes: no ties
    const std::vector<std::size_t> perm = {3, 5, 0, 4, 1, 2};
    const io::ShapeRecord p = io::permute_parts(r, perm);
    PredictOptions o;
    o.samples = 3;
    o.seed = 4;
    o.zero_noise_first = true;
    const AssemblyModel torch_model = AssemblyModel::load((dir / "size").string());
    const InferenceEngine engine = InferenceEngine::load((dir / "size").string());
    for (int impl = 0; impl < 2; ++impl) {
        const auto a = impl ? engine.predict({&r}, o) : torch_model.predict({&r}, o);
        const auto b = impl ? engine.predict({&p}, o) : torch_model.predict({&p}, o);
        for (int s = 0; s < 3; ++s)
            EXPECT_LT(permuted_diff(a[0].final_poses(std::size_t(s)),
                                    b[0].final_poses(std::size_t(s)), perm),
                      1e-5)
                << (impl ? "engine" : "libtorch") << " sample " << s;
        // In-process: parts 0 and 2 of r placed, the rest predicted.
        std::vector<bool> placed_r = {true, false, true, false, false, false}, placed_p(6);
        for (std::size_t k = 0; k < 6; ++k) placed_p[k] = placed_r[perm[k]];
        const auto ia = impl ? engine.predict_inprocess({&r}, {placed_r}, o)
                             : torch_model.predict_inprocess({&r}, {placed_r}, o);
        const auto ib = impl ? engine.predict_inprocess({&p}, {placed_p}, o)
                             : torch_model.predict_inprocess({&p}, {placed_p}, o);
        for (int s = 0; s < 3; ++s)
            EXPECT_LT(permuted_diff(ia[0][std::size_t(s)], ib[0][std::size_t(s)], perm), 1e-5)
                << (impl ? "engine" : "libtorch") << " in-process sample " << s;
        EXPECT_EQ(ia[0][0].row(0), r.poses.row(0));  // placed parts keep their poses
    }
    const InferenceEngine old = InferenceEngine::load((dir / "dataset").string());
    EXPECT_GT(permuted_diff(old.predict({&r}, o)[0].final_poses(0),
                            old.predict({&p}, o)[0].final_poses(0), perm),
              1e-3);
}

}  // namespace
}  // namespace partasm::model
