// Metrics on hand-made cases (issue 8), the DGL-compatible SCD, `partasm eval` end to end with its
// report, and `partasm assemble --model` with a tiny trained model.
#include <sstream>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>

#include "io/assembly_report.h"
#include "io/export.h"
#include "model/train/evaluate.h"
#include "model/train/metrics.h"
#include "model/train/chamfer.h"
#include "model/train/part_symmetry.h"
#include "model/train/train.h"
#include "pipeline/geometry/scramble.h"
#include "tests/model/model_fixtures.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using namespace model;

// Three identical legs 0.05 x 0.4 x 0.05 in a row, 0.3 apart, touching a bar across their tops.
io::ShapeRecord legs_and_bar() {
    std::mt19937 rng(3);
    io::ShapeRecord r;
    r.shape_id = "legs";
    r.category = "test";
    r.split = "test";
    const int n = 200;
    const io::PointMatrix leg = test::box_points({0.05f, 0.4f, 0.05f}, n, rng);
    const io::PointMatrix bar = test::box_points({0.7f, 0.05f, 0.05f}, n, rng);
    r.poses = io::PoseMatrix::Zero(4, 7);
    for (int i = 0; i < 3; ++i) {
        r.part_names.push_back("leg_" + std::to_string(i));
        r.points.push_back(leg);
        r.equivalence.push_back(0);
        r.poses.row(i) << -0.3f + 0.3f * i, 0.0f, 0.0f, 1, 0, 0, 0;
    }
    r.part_names.push_back("bar");
    r.points.push_back(bar);
    r.equivalence.push_back(1);
    r.poses.row(3) << 0.0f, 0.225f, 0.0f, 1, 0, 0, 0;
    r.part_labels.assign(4, "");
    r.contacts = io::ContactMatrix::Zero(16, 4);
    for (int i = 0; i < 3; ++i) {
        const float x = -0.3f + 0.3f * i;
        r.contacts.row(r.contact_row(i, 3)) << 1, 0, 0.2f, 0;     // top of leg i
        r.contacts.row(r.contact_row(3, i)) << 1, x, -0.025f, 0;  // under the bar
    }
    return r;
}

ShapeScore score_of(const io::ShapeRecord& r, const io::PoseMatrix& poses) {
    return score_shapes({&r}, {poses}).at(0);
}

TEST(Metrics, ExactPosesAreFullyCorrect) {
    const io::ShapeRecord r = legs_and_bar();
    const ShapeScore s = score_of(r, r.poses);
    EXPECT_EQ(s.parts_correct, 4);
    EXPECT_EQ(s.contacts, 6);
    EXPECT_EQ(s.contacts_correct, 6);
    EXPECT_NEAR(s.scd, 0.0, 1e-12);
}

TEST(Metrics, OnePartMovedByPointTwoIsWrong) {
    const io::ShapeRecord r = legs_and_bar();
    io::PoseMatrix moved = r.poses;
    moved(3, 2) += 0.2f;  // the bar, 0.2 along z
    const ShapeScore s = score_of(r, moved);
    EXPECT_EQ(s.parts_correct, 3);
    EXPECT_EQ(s.contacts_correct, 0);  // every contact involves the bar
    EXPECT_GT(s.scd, 0.0);
}

TEST(Metrics, SwappedIdenticalLegsAreStillRight) {
    const io::ShapeRecord r = legs_and_bar();
    io::PoseMatrix swapped = r.poses;
    swapped.row(0) = r.poses.row(2);
    swapped.row(2) = r.poses.row(0);
    const ShapeScore s = score_of(r, swapped);
    EXPECT_EQ(s.parts_correct, 4);
    EXPECT_EQ(s.contacts_correct, 6);
    EXPECT_NEAR(s.scd, 0.0, 1e-12);
}

// A leg turned end over end (180 degrees about x) is the same leg: PA keeps it, the reference CA
// does not (its contact point is now at the bottom), the symmetry-aware CA does.
TEST(Metrics, SymmetryAwareCaForgivesASymmetricTwin) {
    const io::ShapeRecord r = legs_and_bar();
    io::PoseMatrix flipped = r.poses;
    flipped.row(0).tail(4) << 0.0f, 1.0f, 0.0f, 0.0f;  // q = (w 0, x 1, y 0, z 0)
    const ShapeScore s = score_of(r, flipped);
    EXPECT_EQ(s.parts_correct, 4);
    EXPECT_EQ(s.contacts, 6);
    EXPECT_EQ(s.contacts_correct, 4);  // (0, bar) and (bar, 0) lost
    EXPECT_EQ(s.contacts_correct_sym, 6);
    // A real mistake stays one: the bar moved loses its contacts in both.
    io::PoseMatrix moved = r.poses;
    moved(3, 2) += 0.2f;
    const ShapeScore m = score_of(r, moved);
    EXPECT_EQ(m.contacts_correct, 0);
    EXPECT_EQ(m.contacts_correct_sym, 0);
    MetricTotals t;
    t.add(s);
    EXPECT_NEAR(t.ca(), 4.0 / 6.0, 1e-12);
    EXPECT_NEAR(t.ca_sym(), 1.0, 1e-12);
    EXPECT_NEAR(t.to_json()["ca_sym"].get<double>(), 1.0, 1e-12);
}

TEST(PartSymmetry, AxisRotationsAreTheTwentyFourProperOnes) {
    const torch::Tensor r = axis_rotations();
    ASSERT_EQ(r.sizes(), (std::vector<std::int64_t>{24, 3, 3}));
    EXPECT_TRUE(torch::equal(r[0], torch::eye(3)));
    EXPECT_TRUE(torch::allclose(torch::linalg_det(r), torch::ones({24})));
    EXPECT_TRUE(
        torch::allclose(torch::matmul(r, r.transpose(1, 2)), torch::eye(3).expand({24, 3, 3})));
    EXPECT_EQ(std::get<0>(torch::unique_dim(r.reshape({24, 9}), 0)).size(0), 24);
}

TEST(PartSymmetry, BoxesHaveTheirOwnSymmetriesOnly) {
    std::mt19937 rng(5);
    // Three distinct extents: the identity and the three half turns about the axes. A square
    // cross-section (the leg): also the quarter turns about its long axis and the half turns
    // about the diagonals, 8 in all. Padded slots: the identity alone.
    const io::PointMatrix plank = test::box_points({0.1f, 0.4f, 0.8f}, 400, rng);
    const io::PointMatrix leg = test::box_points({0.05f, 0.4f, 0.05f}, 400, rng);
    torch::Tensor pts = torch::zeros({1, 3, 400, 3});
    for (int k = 0; k < 400; ++k)
        for (int c = 0; c < 3; ++c) {
            pts[0][0][k][c] = plank(k, c);
            pts[0][1][k][c] = leg(k, c);
        }
    const torch::Tensor mask = torch::tensor({true, true, false}).reshape({1, 3});
    const torch::Tensor sym = part_symmetries(pts, mask, 0.01);
    ASSERT_EQ(sym.sizes(), (std::vector<std::int64_t>{1, 3, 24}));
    EXPECT_EQ(sym[0][0].sum().item<int>(), 4);
    EXPECT_EQ(sym[0][1].sum().item<int>(), 8);
    EXPECT_EQ(sym[0][2].sum().item<int>(), 1);
    EXPECT_TRUE(sym[0][0][0].item<bool>());
    // Again, the parts in other slots beside a new one (a cube: all 24): cached and computed
    // parts mixed in one call give what each gives alone.
    const io::PointMatrix cube = test::box_points({0.3f, 0.3f, 0.3f}, 400, rng);
    torch::Tensor again = torch::zeros({2, 2, 400, 3});
    for (int k = 0; k < 400; ++k)
        for (int c = 0; c < 3; ++c) {
            again[0][0][k][c] = leg(k, c);
            again[0][1][k][c] = cube(k, c);
            again[1][0][k][c] = plank(k, c);
        }
    const torch::Tensor both = torch::tensor({true, true, true, false}).reshape({2, 2});
    const torch::Tensor s2 = part_symmetries(again, both, 0.01);
    EXPECT_TRUE(torch::equal(s2[0][0], sym[0][1]));
    EXPECT_EQ(s2[0][1].sum().item<int>(), 24);
    EXPECT_TRUE(torch::equal(s2[1][0], sym[0][0]));
    EXPECT_EQ(s2[1][1].sum().item<int>(), 1);
}

TEST(Metrics, KnownChamferValue) {
    // A = {(0,0,0)}, B = {(1,0,0), (0,2,0)}: mean_a min_b = 1, mean_b min_a = (1 + 4) / 2.
    const torch::Tensor a = torch::tensor({0.0f, 0.0f, 0.0f}).reshape({1, 1, 3});
    const torch::Tensor b = torch::tensor({1.0f, 0.0f, 0.0f, 0.0f, 2.0f, 0.0f}).reshape({1, 2, 3});
    EXPECT_NEAR(chamfer_distance(a, b).item<double>(), 3.5, 1e-6);
    EXPECT_NEAR(chamfer_distance(b, a).item<double>(), 3.5, 1e-6);
}

TEST(Metrics, DglScdAveragesOverTwentySlots) {
    // One part of 2 points far from the origin, the prediction 0.1 off: corrected SCD 0.02, the
    // reference's 20-slot average 0.02 / 20.
    io::PointMatrix truth(2, 3), pred(2, 3);
    truth << 10, 0, 0, 10, 1, 0;
    pred = truth;
    pred.col(2).array() += 0.1f;
    EXPECT_NEAR(dgl_shape_chamfer(pred, truth, 20, 2), 0.02 / 20, 1e-7);
    EXPECT_NEAR(dgl_shape_chamfer(truth, truth, 20, 2), 0.0, 1e-12);
    // A point nearer the origin than to the other shape is attracted by the padded slots: near
    // -> origin 0.01 instead of 24.01; far -> near 24.01 (closer than the origin's 25).
    io::PointMatrix near(1, 3), far(1, 3);
    near << 0.1f, 0, 0;
    far << 5, 0, 0;
    EXPECT_NEAR(dgl_shape_chamfer(near, far, 20, 1), (0.01 + 24.01) / 20, 1e-4);
}

TEST(Metrics, PosedPointsApplyThePoses) {
    const io::ShapeRecord r = legs_and_bar();
    const io::PointMatrix p = posed_points(r, r.poses);
    ASSERT_EQ(p.rows(), 4 * 200);
    EXPECT_NEAR(p(0, 0), r.points[0](0, 0) - 0.3f, 1e-6);
}

// A tiny assembly model and an in-process one trained on the model tests' boxes.
struct TinyRuns {
    test::TempDir dir;
    fs::path data, assembly, inprocess;
    TinyRuns() {
        data = dir / "data";
        std::vector<io::ShapeRecord> recs;
        for (int i = 0; i < 4; ++i)
            recs.push_back(test::make_shape("s" + std::to_string(i), 3 + i % 2, 32, 100 + i, true,
                                            i < 2 ? "train" : "test", 0.5f));
        recs[2].category = "other";
        // Normals (outward from each box centre) let eval score the candidates as assemble does.
        for (io::ShapeRecord& r : recs)
            for (const io::PointMatrix& p : r.points) r.normals.push_back(p.rowwise().normalized());
        test::write_dataset(data, recs);
        TrainOptions o = test::tiny_train_options(data, {});
        o.epochs = 2;
        o.lr = TrainOptions{}.lr;
        assembly = dir / "runs" / "a_assembly";
        o.out = assembly.string();
        train(o);
        inprocess = dir / "runs" / "b_inprocess";
        o.out = inprocess.string();
        o.stage = "inprocess";
        o.init = assembly.string();
        train(o);
    }
};

TinyRuns& runs() {
    static TinyRuns* r = new TinyRuns();
    return *r;
}

TEST(EvalCli, WritesTablesAndReportForEveryMetric) {
    TinyRuns& t = runs();
    test::TempDir out;
    const auto r = test::run_partasm(
        "eval --model " + test::shell_quote(t.inprocess.string()) + " --data " +
        test::shell_quote(t.data.string()) + " --samples 3 --gallery 1 --report-dir " +
        test::shell_quote((out / "report").string()) + " --candidates " +
        test::shell_quote((out / "candidates.jsonl").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("| all | 2 |"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(test::read_text(out / "report" / "report.json"));
    std::vector<std::string> titles;
    for (const auto& tab : j["tables"]) titles.push_back(tab["title"]);
    ASSERT_EQ(titles.size(), 8u);
    EXPECT_EQ(titles[0], "Min-of-3, best sample per metric");
    EXPECT_EQ(titles[2], "Zero noise (single sample)");
    EXPECT_EQ(titles[3], "Zero noise, predicted rotations with the true translations");
    EXPECT_EQ(titles[4], "Zero noise, true rotations with the predicted translations");
    EXPECT_EQ(titles[5], "Min-of-3, selected without ground truth");
    EXPECT_EQ(titles[6], "Min-of-3, selection rules compared");
    EXPECT_EQ(titles[7], "In-process (paper Eq. 12)");
    // The diagnostics score the same shapes, and each shape row gives them per part: the parts
    // below the PA threshold are the tables' right parts.
    for (int t = 3; t <= 4; ++t) {
        const auto& all = j["tables"][t]["rows"][2];
        EXPECT_EQ(all["shapes"], 2);
        EXPECT_GE(all["pa"].get<double>(), 0.0);
        EXPECT_LE(all["pa"].get<double>(), 1.0);
        const char* key = t == 3 ? "part_cd_rotations" : "part_cd_translations";
        int right = 0, parts = 0;
        for (const auto& s : j["shapes"]) {
            ASSERT_TRUE(s.contains(key)) << key;
            ASSERT_EQ(s[key].size(), s["parts"].get<std::size_t>()) << key;
            for (const auto& cd : s[key]) right += cd.get<double>() < 0.01, ++parts;
        }
        EXPECT_EQ(parts, all["parts"].get<int>()) << key;
        EXPECT_EQ(right, int(std::lround(all["pa"].get<double>() * parts))) << key;
    }
    // Per category rows plus "all"; Min-of-N is never worse than the zero-noise sample.
    const auto& best = j["tables"][0]["rows"];
    const auto& zero = j["tables"][2]["rows"];
    ASSERT_EQ(best.size(), 3u);  // other, test, all
    EXPECT_EQ(best[2]["name"], "all");
    EXPECT_GE(best[2]["pa"].get<double>(), zero[2]["pa"].get<double>());
    // The selected sample is one of the samples: never better than the best per metric.
    const auto& selected = j["tables"][5]["rows"];
    EXPECT_EQ(selected[2]["shapes"], 2);
    EXPECT_LE(selected[2]["pa"].get<double>(), best[2]["pa"].get<double>() + 1e-12);
    EXPECT_GE(selected[2]["scd"].get<double>(), best[2]["scd"].get<double>() - 1e-12);
    EXPECT_LE(best[2]["scd"].get<double>(), zero[2]["scd"].get<double>() + 1e-12);
    EXPECT_GT(best[2]["scd"].get<double>(),
              best[2]["scd_dgl"].get<double>());  // P/20 of it, roughly
    // The rules table: zero noise, then every --select rule, the default (symmetry) first, whose
    // row is the "all" row of the selected table; the note gives each rule's PA difference.
    const auto& rules = j["tables"][6]["rows"];
    ASSERT_EQ(rules.size(), 5u);
    EXPECT_EQ(rules[0]["name"], "zero noise (sample 0)");
    EXPECT_EQ(rules[0]["pa"], zero[2]["pa"]);
    EXPECT_EQ(rules[1]["name"], "--select symmetry");
    EXPECT_EQ(rules[1]["pa"], selected[2]["pa"]);
    EXPECT_EQ(rules[4]["name"], "--select consensus");
    const std::string note = j["tables"][6]["note"];
    for (const char* rule : {"symmetry", "defects", "contacts", "consensus"})
        EXPECT_NE(note.find(std::string(" ") + rule + " "), std::string::npos) << note;
    EXPECT_NE(note.find("of 2 shapes changed"), std::string::npos) << note;
    // --candidates: one JSONL line per evaluated shape, one entry per sample, the truth's
    // metrics beside the selection scores; the kept samples' PA adds up to the rules table.
    std::vector<nlohmann::json> lines;
    {
        std::istringstream in(test::read_text(out / "candidates.jsonl"));
        for (std::string line; std::getline(in, line);)
            lines.push_back(nlohmann::json::parse(line));
    }
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0]["shape_id"], "s2");
    int zero_correct = 0, parts = 0;
    for (const auto& l : lines) {
        ASSERT_EQ(l["samples"].size(), 3u);
        for (const char* key :
             {"scd", "parts_correct", "contacts", "contacts_correct", "penetrating_pairs",
              "contact_pairs", "components", "inside_fraction", "agreement", "asymmetry",
              "mean_gap", "max_gap", "max_penetration"})
            EXPECT_TRUE(l["samples"][0].contains(key)) << key;
        EXPECT_FALSE(l["samples"][0].contains("template"));  // a network copies no template
        const double a = l["samples"][1]["agreement"];
        EXPECT_GE(a, 0.0);
        EXPECT_LE(a, 1.0);
        zero_correct += l["samples"][0]["parts_correct"].get<int>();
        parts += l["parts"].get<int>();
    }
    EXPECT_NEAR(double(zero_correct) / parts, zero[2]["pa"].get<double>(), 1e-12);
    ASSERT_EQ(j["galleries"].size(), 2u);
    EXPECT_TRUE(
        fs::exists(out / "report" / j["galleries"][0]["shapes"][0]["image"].get<std::string>()));
    EXPECT_TRUE(fs::exists(out / "report" / "report.html"));
    EXPECT_TRUE(fs::exists(out / "report" / "report.md"));
    // One row per evaluated shape (the test split: s2, s3), with that shape's metrics.
    ASSERT_EQ(j["shapes"].size(), 2u);
    EXPECT_EQ(j["shapes"][0]["shape_id"], "s2");
    EXPECT_EQ(j["shapes"][0]["category"], "other");
    EXPECT_EQ(j["shapes"][0]["parts"], 3);
    double pa_sum = 0;
    for (const auto& s : j["shapes"]) pa_sum += s["pa"].get<double>();
    // Their PA averages to the per-shape PA of the SCD-selected table.
    EXPECT_NEAR(pa_sum / 2, j["tables"][1]["rows"][2]["pa_per_shape"].get<double>(), 1e-9);
}

TEST(EvalCli, SplitAllEvaluatesEveryShape) {
    TinyRuns& t = runs();
    const auto r = test::run_partasm("eval --model " + test::shell_quote(t.assembly.string()) +
                                     " --data " + test::shell_quote(t.data.string()) +
                                     " --data-split all --samples 1 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["split"], "all");
    ASSERT_EQ(j["shapes"].size(), 4u);
    EXPECT_EQ(j["tables"][0]["rows"].back()["shapes"], 4);
}

TEST(EvalCli, GalleriesAreDisjointWorstFirstAndTheOldSplitSpellingWarns) {
    TinyRuns& t = runs();
    test::TempDir dir;
    const std::string base = "eval --model " + test::shell_quote(t.assembly.string()) + " --data " +
                             test::shell_quote(t.data.string()) +
                             " --samples 1 --json --gallery 3 --report-dir ";
    const auto r =
        test::run_partasm(base + test::shell_quote((dir / "a").string()) + " --data-split all");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    // Four shapes, three asked for: the best three, then the one left as the worst.
    ASSERT_EQ(j["galleries"].size(), 2u);
    ASSERT_EQ(j["galleries"][0]["shapes"].size(), 3u);
    ASSERT_EQ(j["galleries"][1]["shapes"].size(), 1u);
    std::set<std::string> best;
    for (const auto& s : j["galleries"][0]["shapes"]) best.insert(s["shape_id"].get<std::string>());
    EXPECT_FALSE(best.count(j["galleries"][1]["shapes"][0]["shape_id"].get<std::string>()));
    double worst_best = 0;
    for (const auto& s : j["galleries"][0]["shapes"])
        worst_best = std::max(worst_best, s["scd"].get<double>());
    EXPECT_GE(j["galleries"][1]["shapes"][0]["scd"].get<double>(), worst_best);
    // The spelling of earlier releases still works, with a warning.
    const auto old =
        test::run_partasm(base + test::shell_quote((dir / "b").string()) + " --split all");
    ASSERT_EQ(old.exit_code, 0) << old.err;
    EXPECT_NE(old.err.find("eval: --split is deprecated, use --data-split"), std::string::npos)
        << old.err;
    EXPECT_EQ(nlohmann::json::parse(old.out)["tables"], j["tables"]);
}

// Paper Eq. 12 places each part among the others: a one-part shape (real furniture has some)
// has nothing to place it among, so it is left out of the in-process table (and said so),
// instead of asking the decoder to attend to an empty memory.
TEST(EvalCli, OnePartShapesAreLeftOutOfInProcess) {
    TinyRuns& t = runs();
    test::TempDir dir;
    std::vector<io::ShapeRecord> recs = {test::make_shape("single", 1, 32, 7, true, "test", 0.5f),
                                         test::make_shape("triple", 3, 32, 8, true, "test", 0.5f)};
    for (io::ShapeRecord& r : recs)
        for (const io::PointMatrix& p : r.points) r.normals.push_back(p.rowwise().normalized());
    test::write_dataset(dir / "data", recs);
    const auto r = test::run_partasm("eval --model " + test::shell_quote(t.inprocess.string()) +
                                     " --data " + test::shell_quote((dir / "data").string()) +
                                     " --samples 1 --json --progress bar");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Progress on stderr, one bar per pass, each ending complete; stdout holds the JSON alone.
    EXPECT_NE(r.err.find("eval: [==============================] 2/2 shapes"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("eval: in-process: [==============================] 2/2 shapes"),
              std::string::npos)
        << r.err;
    const auto j = nlohmann::json::parse(r.out);
    bool found = false;
    for (const auto& table : j["tables"]) {
        if (table["title"].get<std::string>().rfind("In-process", 0) != 0) continue;
        found = true;
        EXPECT_NE(table["note"].get<std::string>().find("1 one-part shape(s) left out"),
                  std::string::npos)
            << table["note"];
        EXPECT_EQ(table["rows"].back()["shapes"], 1);
    }
    EXPECT_TRUE(found);
    EXPECT_EQ(j["tables"][0]["rows"].back()["shapes"], 2) << "the whole-assembly tables keep both";
}

// A model trained with part_order "size" (the default) sees every shape's parts in the same
// order whatever order they come in: eval with the parts shuffled gives the same metrics, for
// every sample. The one freedom left is which of two identical twins (these shapes have one
// pair) takes the first of their two slots: that does not change a whole assembly (the twins'
// poses swap), but it changes what the in-process decoder is asked when one twin is removed, so
// in-process SCD agrees only to a few percent (PA and CA exactly, here).
TEST(EvalCli, ShuffledPartsGiveTheSameMetricsToASizeOrderModel) {
    TinyRuns& t = runs();
    const std::string base = "eval --model " + test::shell_quote(t.inprocess.string()) +
                             " --data " + test::shell_quote(t.data.string()) +
                             " --data-split all --samples 2 --gallery 0 --json";
    const auto a = test::run_partasm(base);
    const auto b = test::run_partasm(base + " --shuffle-parts 5");
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
    ASSERT_EQ(ja["tables"].size(), jb["tables"].size());
    for (std::size_t k = 0; k < ja["tables"].size(); ++k) {
        const auto& ra = ja["tables"][k]["rows"];
        const auto& rb = jb["tables"][k]["rows"];
        ASSERT_EQ(ra.size(), rb.size());
        const bool inprocess =
            ja["tables"][k]["title"].get<std::string>().rfind("In-process", 0) == 0;
        for (std::size_t r = 0; r < ra.size(); ++r)
            for (const char* key : {"pa", "ca", "scd"}) {
                const double x = ra[r][key].get<double>(), y = rb[r][key].get<double>();
                const double tol = inprocess && std::string(key) == "scd" ? 0.05 * x : 1e-6;
                EXPECT_NEAR(x, y, tol)
                    << ja["tables"][k]["title"] << " / " << ra[r]["name"] << " / " << key;
            }
    }
    EXPECT_NE(test::run_partasm(base + " --shuffle-parts -1").exit_code, 0);
}

TEST(EvalCli, AblationTabulatesEveryRun) {
    TinyRuns& t = runs();
    const auto r = test::run_partasm("eval --ablation --model " +
                                     test::shell_quote((t.dir / "runs").string()) + " --data " +
                                     test::shell_quote(t.data.string()) + " --samples 2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["tables"].size(), 2u);
    ASSERT_EQ(j["tables"][0]["rows"].size(), 2u);
    EXPECT_NE(j["tables"][0]["rows"][0]["name"].get<std::string>().find("a_assembly"),
              std::string::npos);
}

TEST(AssembleModelCli, AssemblesKitsDeterministicallyAndKeepsFixedParts) {
    TinyRuns& t = runs();
    test::TempDir dir;
    const auto s = pipeline::scramble_scene(test::make_chair_scene(), 9);
    io::export_scene(s.kit, (dir / "kit.glb").string());
    const std::string base = "assemble " + test::shell_quote((dir / "kit.glb").string()) +
                             " --model " + test::shell_quote(t.assembly.string()) +
                             " --samples 3 --seed 4 -o ";
    auto r = test::run_partasm(base + test::shell_quote((dir / "a.glb").string()) + " --report " +
                               test::shell_quote((dir / "a.json").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_partasm(base + test::shell_quote((dir / "b.glb").string()) + " --report " +
                          test::shell_quote((dir / "b.json").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::AssemblyReport a = io::read_assembly_report((dir / "a.json").string());
    EXPECT_EQ(a.model, t.assembly.string());
    ASSERT_EQ(a.parts.size(), 6u);
    EXPECT_EQ(test::run_partasm("diff " + test::shell_quote((dir / "a.json").string()) + " " +
                                test::shell_quote((dir / "b.json").string()) + " --tol 0")
                  .exit_code,
              0);
    // The assembly model has no decoder; the in-process one keeps the seat in place.
    r = test::run_partasm(base + test::shell_quote((dir / "c.glb").string()) + " --fixed seat");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    r = test::run_partasm("assemble " + test::shell_quote((dir / "kit.glb").string()) +
                          " --model " + test::shell_quote(t.inprocess.string()) +
                          " --fixed seat,back -o " + test::shell_quote((dir / "d.glb").string()) +
                          " --report " + test::shell_quote((dir / "d.json").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::AssemblyReport d = io::read_assembly_report((dir / "d.json").string());
    EXPECT_EQ(d.parts[4].name, "seat");
    EXPECT_EQ(d.parts[4].matrix, Eigen::Matrix4d::Identity());
    // A kit over the model's 8 slots is refused with a clear message.
    io::Scene big = s.kit;
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 2; ++i) {
            io::Part p = s.kit.parts[std::size_t(i)];
            p.name += "_copy" + std::to_string(k);
            big.parts.push_back(p);
        }
    io::export_scene(big, (dir / "big.glb").string());
    r = test::run_partasm("assemble " + test::shell_quote((dir / "big.glb").string()) +
                          " --model " + test::shell_quote(t.assembly.string()) + " -o " +
                          test::shell_quote((dir / "e.glb").string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("at most 8"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace partasm
