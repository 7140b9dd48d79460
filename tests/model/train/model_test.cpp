// Networks, losses, matching, metrics and model files (model/train/nn.h: torch types).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <numeric>

#include "io/error.h"
#include "model/train/assembly_model.h"
#include "model/engine/matching.h"
#include "model/train/metrics.h"
#include "model/train/batch.h"
#include "model/train/batch_metrics.h"
#include "model/train/chamfer.h"
#include "model/train/losses.h"
#include "model/train/network_file.h"
#include "model/train/networks.h"
#include "model/train/pose_ops.h"
#include "tests/model/model_fixtures.h"
#include "tests/support/test_support.h"

namespace partasm::model {
namespace {

namespace fs = std::filesystem;

ModelConfig tiny_config(Architecture arch = Architecture::transformer) {
    return {.architecture = arch,
            .layers = 2,
            .d_model = 16,
            .heads = 2,
            .ff_dim = 32,
            .points = 32,
            .noise_dim = 4,
            .max_parts = 8,
            .decoder_layers = 1};
}

Batch sample_batch(int shapes, int parts, int points, unsigned seed) {
    std::vector<io::ShapeRecord> recs;
    for (int i = 0; i < shapes; ++i)
        recs.push_back(
            test::make_shape("s" + std::to_string(i), parts - (i % 2), points, seed + i));
    std::vector<const io::ShapeRecord*> ptrs;
    for (const auto& r : recs) ptrs.push_back(&r);
    return make_batch(ptrs, points, 8);
}

// Brute-force squared Chamfer of two point sets (REFERENCE.md definition).
double brute_chamfer(const torch::Tensor& a, const torch::Tensor& b) {
    const torch::Tensor d = (a.unsqueeze(1) - b.unsqueeze(0)).square().sum(-1);
    return (std::get<0>(d.min(1)).mean() + std::get<0>(d.min(0)).mean()).item<double>();
}

TEST(Chamfer, MatchesBruteForceAndIgnoresInvalidPoints) {
    torch::manual_seed(3);
    const torch::Tensor a = torch::randn({3, 50, 3}), b = torch::randn({3, 70, 3});
    const torch::Tensor cd = chamfer_distance(a, b);
    for (int m = 0; m < 3; ++m) EXPECT_NEAR(cd[m].item<double>(), brute_chamfer(a[m], b[m]), 1e-5);
    // Invalid points are neither matched nor averaged.
    torch::Tensor av = torch::ones({3, 50}, torch::kBool), bv = torch::ones({3, 70}, torch::kBool);
    av.slice(1, 30).fill_(false);
    bv.slice(1, 40).fill_(false);
    const torch::Tensor cm = chamfer_distance(a, b, av, bv);
    for (int m = 0; m < 3; ++m)
        EXPECT_NEAR(cm[m].item<double>(), brute_chamfer(a[m].slice(0, 0, 30), b[m].slice(0, 0, 40)),
                    1e-5);
}

TEST(Chamfer, DirectAndGemmNearestNeighboursAgree) {
    torch::manual_seed(8);
    const torch::Tensor a = torch::randn({4, 37, 3}), b = torch::randn({4, 53, 3});
    torch::Tensor bv = torch::rand({4, 53}) > 0.3;
    for (const torch::Tensor& valid : {torch::Tensor(), bv}) {
        const torch::Tensor i1 = nearest_indices(a, b, valid),
                            i2 = nearest_indices_gemm(a, b, valid);
        // Compare distances (indices may differ on exact ties only).
        const auto dist = [&](const torch::Tensor& idx) {
            return (a - b.gather(1, idx.unsqueeze(-1).expand({-1, -1, 3}))).square().sum(-1);
        };
        EXPECT_TRUE(torch::allclose(dist(i1), dist(i2), 1e-5, 1e-6));
        if (valid.defined()) EXPECT_TRUE(valid.gather(1, i1).all().item<bool>());
    }
}

// The CPU kernel's rows run in parallel (OpenMP through at::parallel_for): the indices are the
// same on one thread and on several, tile edges included (n, m not multiples of the 16-query tile).
TEST(Chamfer, NearestIndicesDoNotDependOnTheThreadCount) {
    torch::manual_seed(5);
    const torch::Tensor a = torch::randn({96, 203, 3}), b = torch::randn({96, 150, 3});
    const torch::Tensor bv = torch::rand({96, 150}) > 0.2;
    const int before = at::get_num_threads();
    at::set_num_threads(1);
    const torch::Tensor one = nearest_indices(a, b, bv);
    at::set_num_threads(2);
    const torch::Tensor two = nearest_indices(a, b, bv);
    at::set_num_threads(before);
    EXPECT_TRUE(torch::equal(one, two));
    const torch::Tensor gemm = nearest_indices_gemm(a, b, bv);
    const auto dist = [&](const torch::Tensor& idx) {
        return (a - b.gather(1, idx.unsqueeze(-1).expand({-1, -1, 3}))).square().sum(-1);
    };
    EXPECT_TRUE(torch::allclose(dist(one), dist(gemm), 1e-5, 1e-6));
}

TEST(Chamfer, GradientEqualsTheCdistFormulation) {
    torch::manual_seed(4);
    torch::Tensor a = torch::randn({2, 40, 3}).requires_grad_(true);
    torch::Tensor b = torch::randn({2, 30, 3}).requires_grad_(true);
    chamfer_distance(a, b).sum().backward();
    const torch::Tensor ga = a.grad().clone(), gb = b.grad().clone();
    a.mutable_grad().zero_();
    b.mutable_grad().zero_();
    const torch::Tensor d = (a.unsqueeze(2) - b.unsqueeze(1)).square().sum(-1);
    (std::get<0>(d.min(2)).mean(1) + std::get<0>(d.min(1)).mean(1)).sum().backward();
    EXPECT_TRUE(torch::allclose(ga, a.grad(), 1e-5, 1e-6));
    EXPECT_TRUE(torch::allclose(gb, b.grad(), 1e-5, 1e-6));
}

TEST(Geometry, QuaternionRotationMatchesEigen) {
    const Eigen::Quaternionf q =
        Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()));
    const torch::Tensor qt = torch::tensor({q.w(), q.x(), q.y(), q.z()}).reshape({1, 4});
    const torch::Tensor p = torch::tensor({0.3f, -1.0f, 2.0f}).reshape({1, 1, 3});
    const torch::Tensor r = quaternion_rotate(qt, p).reshape({3});
    const Eigen::Vector3f e = q * Eigen::Vector3f(0.3f, -1.0f, 2.0f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r[k].item<float>(), e[k], 1e-5);
}

TEST(Losses, HandMadeCases) {
    // One shape, two parts that are the same square of 4 points; identity ground truth.
    const torch::Tensor pts =
        torch::tensor(std::vector<float>{1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0})
            .reshape({1, 1, 4, 3})
            .repeat({1, 2, 1, 1});
    const torch::Tensor mask = torch::ones({1, 2}, torch::kBool);
    const torch::Tensor gt = identity_poses({1, 2}, torch::kFloat32);
    // Perfect prediction: every term zero.
    LossTerms z = pose_losses(gt, gt, pts, mask);
    EXPECT_NEAR(z.translation.item<double>(), 0.0, 1e-12);
    EXPECT_NEAR(z.rotation.item<double>(), 0.0, 1e-12);
    EXPECT_NEAR(z.shape.item<double>(), 0.0, 1e-12);
    // Part 0 moved by (0, 0, 0.5): translation term = mean over parts of |d|^2 = 0.25 / 2; rotation
    // term 0; the shape term: the 4 moved points are 0.25 from the nearest true ones (4 * 0.25 / 8
    // = 0.125); every true point has an exact partner in the unmoved part 1 (0).
    torch::Tensor pred = gt.clone();
    pred[0][0][2] = 0.5f;
    LossTerms t = pose_losses(pred, gt, pts, mask);
    EXPECT_NEAR(t.translation.item<double>(), 0.125, 1e-6);
    EXPECT_NEAR(t.rotation.item<double>(), 0.0, 1e-6);
    EXPECT_NEAR(t.shape.item<double>(), 0.125, 1e-6);
    // Part 1 rotated 90 degrees about z: the square maps onto itself (rotation Chamfer 0, it is
    // symmetric); 45 degrees: each point is |(1,0) - (cos45, sin45)|^2 = 2 - sqrt(2) from the
    // nearest, both ways, so the per-part Chamfer is 2 (2 - sqrt 2) and the mean over parts half.
    torch::Tensor rot = gt.clone();
    rot[0][1][3] = std::cos(M_PI / 4);
    rot[0][1][6] = std::sin(M_PI / 4);
    EXPECT_NEAR(pose_losses(rot, gt, pts, mask).rotation.item<double>(), 0.0, 1e-6);
    rot[0][1][3] = std::cos(M_PI / 8);
    rot[0][1][6] = std::sin(M_PI / 8);
    EXPECT_NEAR(pose_losses(rot, gt, pts, mask).rotation.item<double>(), (2 - std::sqrt(2.0)),
                1e-5);
    // Weights 1 / 10 / 1.
    EXPECT_NEAR(t.total(LossWeights{}).item<double>(), 0.125 + 0.125, 1e-6);
    // A padded slot with garbage changes nothing.
    const torch::Tensor pts3 = torch::cat({pts, torch::full({1, 1, 4, 3}, 9.0f)}, 1);
    torch::Tensor pred3 = torch::cat({pred, torch::full({1, 1, 7}, 3.0f)}, 1);
    const torch::Tensor gt3 = identity_poses({1, 3}, torch::kFloat32);
    const torch::Tensor mask3 = torch::tensor({true, true, false}).reshape({1, 3});
    LossTerms p = pose_losses(pred3, gt3, pts3, mask3);
    EXPECT_NEAR(p.translation.item<double>(), 0.125, 1e-6);
    EXPECT_NEAR(p.shape.item<double>(), 0.125, 1e-6);
}

TEST(Losses, MinOfNTakesTheBestSampleOfTheLayerSum) {
    Batch b = sample_batch(2, 3, 16, 1);
    const std::int64_t S = 3;
    Batch rep = b.repeat(S);
    // Sample 1 is the truth for every layer; samples 0 and 2 are offset.
    torch::Tensor good = rep.poses.clone();
    torch::Tensor off = good.clone();
    off.narrow(-1, 0, 3).add_(0.3);
    good.slice(0, 0, 2).copy_(off.slice(0, 0, 2));
    good.slice(0, 4, 6).copy_(off.slice(0, 4, 6));
    ObjectiveOptions o;
    const ObjectiveResult r = min_of_n_objective({good, good}, rep, S, o);
    EXPECT_NEAR(r.loss.item<double>(), 0.0, 1e-6);
    EXPECT_EQ(r.best_sample[0].item<std::int64_t>(), 1);
    EXPECT_EQ(r.best_sample[1].item<std::int64_t>(), 1);
    // All samples offset: the loss is the sum over the two layers of the same terms.
    const ObjectiveResult r2 = min_of_n_objective({off, off}, rep, S, o);
    const ObjectiveResult r1 = min_of_n_objective({off}, rep, S, o);
    EXPECT_NEAR(r2.loss.item<double>(), 2 * r1.loss.item<double>(), 1e-5);
}

TEST(Matching, SolvesAssignmentsOptimally) {
    // Brute force over permutations of random 5 x 5 matrices.
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0, 1);
    for (int trial = 0; trial < 20; ++trial) {
        const int n = 1 + trial % 5;
        std::vector<double> c(n * n);
        for (double& x : c) x = u(rng);
        const std::vector<int> a = solve_assignment(c, n);
        double got = 0;
        for (int i = 0; i < n; ++i) got += c[i * n + a[i]];
        std::vector<int> p(n);
        std::iota(p.begin(), p.end(), 0);
        double best = 1e9;
        do {
            double s = 0;
            for (int i = 0; i < n; ++i) s += c[i * n + p[i]];
            best = std::min(best, s);
        } while (std::next_permutation(p.begin(), p.end()));
        EXPECT_NEAR(got, best, 1e-12);
    }
    // Ties keep the identity.
    EXPECT_EQ(solve_assignment(std::vector<double>(9, 1.0), 3), (std::vector<int>{0, 1, 2}));
    EXPECT_TRUE(solve_assignment({}, 0).empty());
}

TEST(Matching, ABudgetStopsOnlyAnAssignmentThatCostsMore) {
    // Random matrices of costs >= 0 (some zero, as padding is) and budgets around their optimum:
    // a stopped solve always had an optimum above the budget, one that finishes gives what the
    // solve without a budget gives, and a budget far below stops early.
    std::mt19937 rng(21);
    std::uniform_real_distribution<double> u(0, 1);
    int stopped = 0, finished = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 1 + trial % 8;
        std::vector<double> c(std::size_t(n) * n);
        for (double& x : c) x = u(rng) < 0.2 ? 0.0 : u(rng);
        const std::vector<int> full = solve_assignment(c, n);
        double opt = 0;
        for (int i = 0; i < n; ++i) opt += c[std::size_t(i) * n + full[i]];
        for (const double budget : {opt * 0.3, opt * 0.9, opt - 1e-6, opt, opt + 1e-6, opt * 2}) {
            const std::vector<int> a = solve_assignment(c, n, budget);
            if (a.empty()) {
                ++stopped;
                EXPECT_GT(opt, budget) << "trial " << trial;
            } else {
                ++finished;
                EXPECT_EQ(a, full) << "trial " << trial << " budget " << budget;
            }
        }
    }
    EXPECT_GT(stopped, 100);
    EXPECT_GT(finished, 600);
    // Every cost 1 and a budget of 0.5: the first row already costs more.
    EXPECT_TRUE(solve_assignment(std::vector<double>(16, 1.0), 4, 0.5).empty());
    EXPECT_EQ(solve_assignment(std::vector<double>(16, 1.0), 4, 4.0).size(), 4u);
}

TEST(Matching, SwapsIdenticalPartsAndOnlyThose) {
    // Parts 0 and 1 identical (class 0); part 2 alone. Prediction: 0 and 1 swapped, and part 2
    // also placed where part 0 belongs (it must not be matched: it is in its own class).
    io::ShapeRecord r = test::make_shape("m", 3, 64, 5);
    std::vector<const io::ShapeRecord*> ptrs{&r};
    const Batch b = make_batch(ptrs, 64, 8);
    torch::Tensor pred = b.poses.clone();
    pred[0][0] = b.poses[0][1];
    pred[0][1] = b.poses[0][0];
    pred[0][2] = b.poses[0][0];
    const torch::Tensor perm = match_assignment(pred, b.poses, b.points, b.equivalence, b.mask);
    EXPECT_EQ(perm[0][0].item<std::int64_t>(), 1);
    EXPECT_EQ(perm[0][1].item<std::int64_t>(), 0);
    EXPECT_EQ(perm[0][2].item<std::int64_t>(), 2);
    // After matching the swapped pair costs nothing.
    const LossTerms t =
        pose_losses(pred.narrow(1, 0, 2), gather_slots(b.poses, perm).narrow(1, 0, 2),
                    b.points.narrow(1, 0, 2), b.mask.narrow(1, 0, 2));
    EXPECT_NEAR(t.translation.item<double>(), 0.0, 1e-10);
    EXPECT_NEAR(t.shape.item<double>(), 0.0, 1e-10);
    // The metrics match too: parts 0 and 1 are correct, part 2 is not.
    std::vector<io::PoseMatrix> preds{pose_matrix(pred, 0, 3)};
    const ShapeScore s = score_shapes(ptrs, preds)[0];
    EXPECT_EQ(s.parts, 3);
    EXPECT_EQ(s.parts_correct, 2);
}

TEST(Metrics, PerfectAndDisplacedPredictions) {
    std::vector<io::ShapeRecord> recs = {test::make_shape("a", 4, 100, 1),
                                         test::make_shape("b", 3, 100, 2)};
    std::vector<const io::ShapeRecord*> ptrs{&recs[0], &recs[1]};
    std::vector<io::PoseMatrix> truth{recs[0].poses, recs[1].poses};
    MetricTotals t;
    for (const ShapeScore& s : score_shapes(ptrs, truth)) t.add(s);
    EXPECT_NEAR(t.mean_scd(), 0.0, 1e-9);
    EXPECT_DOUBLE_EQ(t.pooled_pa(), 1.0);
    EXPECT_DOUBLE_EQ(t.ca(), 1.0);
    EXPECT_EQ(t.contacts, 2 * 3 + 2 * 2);  // ordered pairs of consecutive parts
    // Shape b's part 2 moved by 2 in x, far outside its box: it fails PA, and its contact pairs
    // (1,2) and (2,1) fail CA.
    std::vector<io::PoseMatrix> moved = truth;
    moved[1](2, 0) += 2.0f;
    MetricTotals m;
    const std::vector<ShapeScore> scores = score_shapes(ptrs, moved);
    for (const ShapeScore& s : scores) m.add(s);
    // Per part, the Chamfer PA tests: zero where the pose is true; for the moved part, between
    // 2 (2 - its largest extent)^2 and 2 x 2^2 (every point 2 away or nearer, none nearer than
    // the shift less the part's size).
    ASSERT_EQ(scores[0].part_chamfer.size(), 4u);
    ASSERT_EQ(scores[1].part_chamfer.size(), 3u);
    for (float cd : scores[0].part_chamfer) EXPECT_NEAR(cd, 0.0f, 1e-9f);
    EXPECT_NEAR(scores[1].part_chamfer[0], 0.0f, 1e-9f);
    EXPECT_NEAR(scores[1].part_chamfer[1], 0.0f, 1e-9f);
    EXPECT_GT(scores[1].part_chamfer[2], 2.0f * 1.2f * 1.2f);
    EXPECT_LE(scores[1].part_chamfer[2], 8.0f + 1e-4f);
    EXPECT_EQ(m.parts_correct, 6);
    EXPECT_EQ(m.contacts_correct, 8);
    EXPECT_GT(m.mean_scd(), 0.0);
    EXPECT_NEAR(m.per_shape_pa(), (1.0 + 2.0 / 3.0) / 2, 1e-12);
    EXPECT_THROW(score_shapes(ptrs, {truth[0]}), Error);
}

TEST(InstanceEncoding, OneHotsOfSlotAndClassZeroOnPadding) {
    const torch::Tensor slots = torch::tensor(std::vector<std::int64_t>{0, 1, 2}).reshape({1, 3});
    const torch::Tensor eq = torch::tensor(std::vector<std::int64_t>{0, 0, -1}).reshape({1, 3});
    const torch::Tensor mask = torch::tensor({true, true, false}).reshape({1, 3});
    const torch::Tensor v = instance_encoding(slots, eq, mask, EncodingMode::both, 4);
    ASSERT_EQ(v.size(2), 8);
    const torch::Tensor want = torch::tensor(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,
                                                                1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0})
                                   .reshape({1, 3, 8});
    EXPECT_TRUE(torch::equal(v, want));
    EXPECT_EQ(instance_encoding(slots, eq, mask, EncodingMode::none, 4).size(2), 0);
    EXPECT_EQ(instance_encoding(slots, eq, mask, EncodingMode::intra, 4).size(2), 4);
}

class NetworkTest : public ::testing::TestWithParam<Architecture> {};

TEST_P(NetworkTest, PermutingPartsPermutesPosesConsistently) {
    torch::manual_seed(1);
    const ModelConfig c = tiny_config(GetParam());
    auto net = make_network(c);
    net->eval();
    torch::NoGradGuard ng;
    Batch b = sample_batch(2, 5, 32, 11);
    const std::int64_t S = 2;
    const torch::Tensor noise = torch::randn({S * 2, b.slot_count(), c.noise_dim});
    const auto out = net->forward(make_input(b, c, noise, S));
    ASSERT_EQ(out.size(),
              static_cast<std::size_t>(GetParam() == Architecture::transformer ? c.layers : 1));
    // Reverse the parts: points, classes, mask, noise and the slot index travel together.
    const torch::Tensor idx = torch::arange(b.slot_count() - 1, -1, -1, torch::kInt64);
    Batch p = b;
    p.points = b.points.index_select(1, idx);
    p.poses = b.poses.index_select(1, idx);
    p.equivalence = b.equivalence.index_select(1, idx);
    p.slots = b.slots.index_select(1, idx);
    p.mask = b.mask.index_select(1, idx);
    const auto outp = net->forward(make_input(p, c, noise.index_select(1, idx), S));
    for (std::size_t l = 0; l < out.size(); ++l) {
        const torch::Tensor back = outp[l].index_select(1, idx);
        const torch::Tensor m = repeat_samples(b.mask, S).unsqueeze(-1);
        EXPECT_TRUE(torch::allclose(back * m, out[l] * m, 1e-4, 1e-5)) << "layer " << l;
    }
}

TEST_P(NetworkTest, PaddedSlotsNeverChangeRealOutputs) {
    torch::manual_seed(2);
    const ModelConfig c = tiny_config(GetParam());
    auto net = make_network(c);
    net->eval();
    torch::NoGradGuard ng;
    io::ShapeRecord r = test::make_shape("pad", 3, 32, 4);
    std::vector<const io::ShapeRecord*> one{&r};
    const Batch b = make_batch(one, 32, 8);
    const torch::Tensor noise = torch::randn({1, 3, c.noise_dim});
    const torch::Tensor ref = net->forward(make_input(b, c, noise, 1)).back();
    // Two padded slots holding garbage points and noise.
    Batch p = b;
    p.points = torch::cat({b.points, torch::randn({1, 2, 32, 3}) * 5}, 1);
    p.poses = torch::cat({b.poses, identity_poses({1, 2}, torch::kFloat32)}, 1);
    p.equivalence = torch::cat({b.equivalence, torch::full({1, 2}, -1, torch::kInt64)}, 1);
    p.slots = torch::arange(5, torch::kInt64).reshape({1, 5});
    p.mask = torch::cat({b.mask, torch::zeros({1, 2}, torch::kBool)}, 1);
    p.contacts = torch::zeros({1, 5, 5, 4});
    const torch::Tensor noisep = torch::cat({noise, torch::randn({1, 2, c.noise_dim}) * 3}, 1);
    const torch::Tensor out = net->forward(make_input(p, c, noisep, 1)).back();
    EXPECT_TRUE(torch::allclose(out.narrow(1, 0, 3), ref, 1e-4, 1e-5));
}

TEST_P(NetworkTest, OutputsAreUnitQuaternionsAndBoundedTranslations) {
    torch::manual_seed(3);
    const ModelConfig c = tiny_config(GetParam());
    auto net = make_network(c);
    Batch b = sample_batch(3, 4, 32, 21);
    const auto out =
        net->forward(make_input(b, c, torch::randn({3, b.slot_count(), c.noise_dim}), 1));
    for (const torch::Tensor& t : out) {
        EXPECT_TRUE(torch::allclose(t.narrow(-1, 3, 4).norm(2, -1),
                                    torch::ones({3, b.slot_count()}), 1e-5, 1e-5));
        EXPECT_LT(t.narrow(-1, 0, 3).abs().max().item<float>(), 1.0f);
    }
}

INSTANTIATE_TEST_SUITE_P(Architectures, NetworkTest,
                         ::testing::Values(Architecture::transformer, Architecture::global));

TEST(InprocessDecoder, QueriesPosesWithMaskedMemory) {
    torch::manual_seed(5);
    const ModelConfig c = tiny_config();
    InprocessDecoder dec(c);
    dec->eval();
    torch::NoGradGuard ng;
    const torch::Tensor q = torch::randn({2, 4, c.d_model}), mem = torch::randn({2, 4, c.d_model});
    const torch::Tensor qm =
        torch::tensor({true, false, false, false, false, true, false, false}).reshape({2, 4});
    const torch::Tensor mm = qm.logical_not();
    const torch::Tensor enc = torch::zeros({2, 4, c.encoding_dim()}),
                        noise = torch::randn({2, 4, c.noise_dim});
    const torch::Tensor poses = torch::randn({2, 4, 7});
    const auto out = dec->forward(q, qm, enc, noise, mem, poses, mm);
    ASSERT_EQ(out.size(), 1u);
    // Changing a memory slot that is masked out (here: the query's own slot) changes nothing.
    torch::Tensor mem2 = mem.clone();
    mem2[0][0] = 100.0f;
    const auto out2 = dec->forward(q, qm, enc, noise, mem2, poses, mm);
    EXPECT_TRUE(torch::allclose(out[0][0][0], out2[0][0][0], 1e-5, 1e-6));
}

// ---- model files
// ---------------------------------------------------------------------------------

struct ModelDir {
    test::TempDir dir;
    ModelConfig config = tiny_config();
    std::shared_ptr<AssemblyNetImpl> net;
    ModelDir() {
        torch::manual_seed(7);
        net = make_network(config);
        write_model_files(dir.path().string(), *net, nullptr,
                          {{"dataset", {{"manifest_sha256", "x"}}}});
    }
    std::string json() const { return (dir.path() / "model.json").string(); }
    std::string weights() const { return (dir.path() / "model.safetensors").string(); }
};

void expect_model_error(const std::string& path, const std::string& needle) {
    try {
        AssemblyModel::load(path);
        FAIL() << "loaded: " << needle;
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST(ModelFile, RoundTripGivesTheSamePredictions) {
    ModelDir m;
    const AssemblyModel loaded = AssemblyModel::load(m.dir.path().string());
    EXPECT_EQ(to_json(loaded.config()), to_json(m.config));
    EXPECT_EQ(loaded.stage(), "assembly");
    EXPECT_EQ(loaded.info()["dataset"]["manifest_sha256"], "x");
    io::ShapeRecord r = test::make_shape("rt", 4, 32, 3);
    PredictOptions po;
    po.samples = 2;
    const auto pred = loaded.predict({&r}, po);
    ASSERT_EQ(pred.size(), 1u);
    ASSERT_EQ(pred[0].poses.size(), 2u);
    ASSERT_EQ(pred[0].poses[0].size(), 2u);  // layers
    const auto again = loaded.predict({&r}, po);
    EXPECT_MATRIX_NEAR(again[0].final_poses(1), pred[0].final_poses(1), 0.0);
    // Batching does not change a shape's predictions (noise is per shape).
    io::ShapeRecord r2 = test::make_shape("rt2", 3, 32, 4);
    po.batch_size = 1;
    const auto two = loaded.predict({&r, &r2}, po);
    EXPECT_MATRIX_NEAR(two[0].final_poses(0), pred[0].final_poses(0), 1e-5);
}

TEST(ModelFile, RefusesCorruptOrMismatchedFiles) {
    {
        ModelDir m;
        std::string bytes = test::read_text(m.weights());
        bytes[bytes.size() - 3] ^= 0x55;
        test::write_text(m.weights(), bytes);
        expect_model_error(m.json(), "SHA-256");
    }
    {
        ModelDir m;
        nlohmann::json j = nlohmann::json::parse(test::read_text(m.json()));
        j["architecture"]["d_model"] = 32;
        test::write_text(m.json(), j.dump());
        expect_model_error(m.json(), "shape");
    }
    {
        ModelDir m;
        nlohmann::json j = nlohmann::json::parse(test::read_text(m.json()));
        j["architecture"]["layers"] = 3;
        test::write_text(m.json(), j.dump());
        expect_model_error(m.json(), "missing");
    }
    {
        ModelDir m;
        nlohmann::json j = nlohmann::json::parse(test::read_text(m.json()));
        j["architecture"]["colour"] = 3;
        test::write_text(m.json(), j.dump());
        expect_model_error(m.json(), "unknown key");
    }
    {
        ModelDir m;
        nlohmann::json j = nlohmann::json::parse(test::read_text(m.json()));
        j.erase("weights_sha256");
        test::write_text(m.json(), j.dump());
        std::string bytes = test::read_text(m.weights());
        test::write_text(m.weights(), bytes.substr(0, bytes.size() / 2));
        expect_model_error(m.json(), "model.safetensors");
    }
    {
        ModelDir m;
        test::write_text(m.json(), "{\"format\": \"something-else\"}");
        expect_model_error(m.json(), "format");
        test::write_text(m.json(), "not json");
        expect_model_error(m.json(), "JSON");
        nlohmann::json j = {{"format", "partasm-model"},
                            {"format_version", 1},
                            {"architecture", to_json(m.config)},
                            {"weights", "../etc/passwd"}};
        test::write_text(m.json(), j.dump());
        expect_model_error(m.json(), "next to it");
    }
    try {
        test::TempDir empty;
        AssemblyModel::load(empty.path().string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::input);
    }
}

TEST(ModelFile, NonFiniteWeightsAreRefused) {
    ModelDir m;
    io::SafetensorsFile f = io::read_safetensors(m.weights());
    for (io::NamedTensor& t : f.tensors)
        if (t.name == "net.predictor.l3.bias") {
            const float nan = std::numeric_limits<float>::quiet_NaN();
            std::memcpy(t.bytes.data(), &nan, 4);
        }
    io::write_safetensors(m.weights(), f);
    nlohmann::json j = nlohmann::json::parse(test::read_text(m.json()));
    j.erase("weights_sha256");
    test::write_text(m.json(), j.dump());
    expect_model_error(m.json(), "NaN");
}

}  // namespace
}  // namespace partasm::model
