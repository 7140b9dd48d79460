// Template retrieval as a Predictor (model/engine/retrieval.h): what eval and assemble run, samples
// and in-process assembly.
#include "model/engine/retrieval.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

#include "io/error.h"
#include "model/engine/predictor_pose_provider.h"
#include "pipeline/assembly/kit.h"
#include "tests/model/model_fixtures.h"

namespace partasm::model {
namespace {

// A predictor over `shapes` (64 points a part) with the retrieval options `o`.
RetrievalPredictor predictor(const std::vector<io::ShapeRecord>& shapes,
                             const RetrievalOptions& o) {
    return RetrievalPredictor(TemplateLibrary::build(test::record_pointers(shapes), 64, o));
}

PredictOptions with_samples(int samples) {
    PredictOptions po;
    po.samples = samples;
    return po;
}

TEST(Retrieval, PredictorGivesTheKCheapestTemplatesAsSamples) {
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    const RetrievalPredictor p(TemplateLibrary::build(test::record_pointers(shapes), 64));
    EXPECT_EQ(p.config().points, 64);
    EXPECT_EQ(p.config().max_parts, 5);
    PredictOptions o;
    o.samples = 4;  // one more than the library holds: the last template repeats
    const std::vector<ShapePrediction> pred = p.predict({&shapes[0], &shapes[2]}, o);
    ASSERT_EQ(pred.size(), 2u);
    ASSERT_EQ(pred[0].poses.size(), 4u);
    EXPECT_EQ(pred[0].poses[0].size(), 1u);  // one layer
    EXPECT_TRUE(pred[0].final_poses(0).isApprox(shapes[0].poses));
    EXPECT_TRUE(pred[1].final_poses(0).isApprox(shapes[2].poses));
    EXPECT_TRUE(pred[0].final_poses(3).isApprox(pred[0].final_poses(2)));
    // Each sample names the template it copied, with its match cost (the cheapest first).
    ASSERT_EQ(pred[0].sources.size(), 4u);
    EXPECT_EQ(pred[0].sources[0].id, shapes[0].shape_id);
    EXPECT_EQ(pred[0].sources[0].category, shapes[0].category);
    EXPECT_DOUBLE_EQ(pred[0].sources[0].cost, 0.0);
    EXPECT_GT(pred[0].sources[1].cost, 0.0);
    EXPECT_EQ(pred[0].sources[3].id, pred[0].sources[2].id);
    EXPECT_EQ(pred[1].sources[0].id, shapes[2].shape_id);
    // A kit is unlike every template when its cheapest costs unlike_cost per part or more: a
    // property of the kit, the same for every sample. A shape of the library itself (cost 0) is
    // not, even where unlike_cost is so small that every later sample costs more; at 0 every kit
    // is.
    for (const double cost : {1e-9, 0.0}) {
        RetrievalOptions strict;
        strict.unlike_cost = cost;
        const RetrievalPredictor q(
            TemplateLibrary::build(test::record_pointers(shapes), 64, strict));
        const std::vector<io::TemplateSource> src = q.predict({&shapes[0]}, o)[0].sources;
        ASSERT_EQ(src.size(), 4u);
        EXPECT_GT(src[1].cost, cost * double(shapes[0].part_count()));
        for (const io::TemplateSource& t : src) EXPECT_EQ(t.unlike, cost == 0.0) << cost;
    }
    // The thread count does not change the answer.
    EXPECT_TRUE(p.predict({&shapes[0]}, o)[0].final_poses(1).isApprox(pred[0].final_poses(1)));

    io::ShapeRecord few = shapes[0];
    for (io::PointMatrix& c : few.points) c.conservativeResize(10, 3);
    EXPECT_THROW(p.predict({&few}, o), Error);
    EXPECT_THROW(p.predict_inprocess({&shapes[0]}, {{false, false, false, false}}, o), Error);
}

// RetrievalOptions::shape_weight: among the cheapest templates, the one whose parts are shaped
// like the kit's wins over one that is merely cheaper by descriptor. The descriptors read a
// part's first 64 points, the shapes its first 32: the kit's part 0 holds the points of W's in
// another order (W costs 0) and begins with R's (R is the same shape).
TEST(Retrieval, PartShapesRankTheCheapestTemplatesAgain) {
    std::mt19937 rng(11);
    const io::PointMatrix a = test::box_points(Eigen::Vector3f(1.0f, 0.5f, 0.4f), 32, rng),
                          c = test::box_points(Eigen::Vector3f(1.0f, 0.2f, 0.2f), 32, rng),
                          e = test::box_points(Eigen::Vector3f(0.9f, 0.45f, 0.4f), 32, rng);
    const auto stack = [](const io::PointMatrix& x, const io::PointMatrix& y) {
        io::PointMatrix p(x.rows() + y.rows(), 3);
        p << x, y;
        return p;
    };
    io::ShapeRecord w = test::make_shape("W", 2, 64, 5, /*twins=*/false);
    io::ShapeRecord r = w;
    r.shape_id = "R";
    io::ShapeRecord kit = w;
    w.points[0] = stack(a, c);
    r.points[0] = stack(c, e);
    kit.points[0] = stack(c, a);
    const std::vector<io::ShapeRecord> shapes = {w, r};
    const auto first = [&](double weight, double unlike_cost = 0.25) {
        RetrievalOptions o;
        o.shape_weight = weight;
        o.unlike_cost = unlike_cost;
        const RetrievalPredictor p = predictor(shapes, o);
        const PredictOptions po = with_samples(2);
        return p.predict({&kit}, po)[0].sources;
    };
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
    const std::vector<PartDescriptor> parts = describe_parts(kit, 64);
    const TemplateMatch mw = lib.match(parts, 0), mr = lib.match(parts, 1);
    ASSERT_NEAR(mw.cost, 0.0, 1e-6);
    ASSERT_GT(mr.cost, 1e-3);
    EXPECT_NEAR(lib.shape_distance(kit, mr), 0.0, 1e-9);
    const double dw = lib.shape_distance(kit, mw);
    ASSERT_GT(dw, 0.0);
    EXPECT_DOUBLE_EQ(dw, least_turned_chamfer(kit.points[0], w.points[0].topRows(32)) +
                             least_turned_chamfer(kit.points[1], w.points[1].topRows(32)));
    // By cost alone W; with the shapes weighed past the cost gap R, then W; the costs reported
    // are the matches'.
    EXPECT_EQ(first(0.0)[0].id, "W");
    const double weight = 2.0 * mr.cost / dw;
    const std::vector<io::TemplateSource> ranked = first(weight);
    ASSERT_EQ(ranked.size(), 2u);
    EXPECT_EQ(ranked[0].id, "R");
    EXPECT_EQ(ranked[1].id, "W");
    EXPECT_NEAR(ranked[0].cost, mr.cost, 1e-9);
    EXPECT_EQ(first(0.5 * mr.cost / dw)[0].id, "W");
    // Unlike is the cheapest template's verdict, whichever is copied.
    for (const io::TemplateSource& t : first(weight, 1e-6)) EXPECT_FALSE(t.unlike) << t.id;
    // The weight goes through the files; a file without it ranks by cost alone.
    nlohmann::json j = to_json(RetrievalOptions{});
    EXPECT_DOUBLE_EQ(j["shape_weight"].get<double>(), RetrievalOptions{}.shape_weight);
    j.erase("shape_weight");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).shape_weight, 0.0);
    j["shape_weight"] = -1;
    EXPECT_THROW(retrieval_options_from_json(j), Error);
}

// RetrievalOptions::distinct_samples: a Min-of-K sample that would place every part as an earlier
// one does (within the part accuracy's Chamfer, a part or its twin) goes behind the others. All
// four templates are the kit's own design (cost 0, ranked in library order): "twins" has the
// twins' poses swapped, "nudged" part 2 moved by 0.02, "other" part 2 moved by 0.5.
TEST(Retrieval, MinOfKSkipsASampleThatPlacesEveryPartAsAnEarlierOne) {
    const io::ShapeRecord kit = test::make_shape("kit", 3, 64, 5, /*twins=*/true);
    ASSERT_EQ(kit.equivalence[0], kit.equivalence[1]);
    io::ShapeRecord own = kit, twins = kit, nudged = kit, other = kit;
    own.shape_id = "own";
    twins.shape_id = "twins";
    twins.poses.row(0) = kit.poses.row(1);
    twins.poses.row(1) = kit.poses.row(0);
    nudged.shape_id = "nudged";
    nudged.poses(2, 0) += 0.02f;
    other.shape_id = "other";
    other.poses(2, 0) += 0.5f;
    const std::vector<io::ShapeRecord> shapes = {own, twins, nudged, other};
    const auto ids = [&](double distinct, int samples) {
        RetrievalOptions o;
        o.distinct_samples = distinct;
        const RetrievalPredictor p = predictor(shapes, o);
        const PredictOptions po = with_samples(samples);
        const ShapePrediction pred = p.predict({&kit}, po)[0];
        std::vector<std::string> out;
        for (const io::TemplateSource& t : pred.sources) out.push_back(t.id);
        // Each sample's poses are its template's (the kit is the templates' design).
        for (std::size_t k = 0; k < out.size(); ++k) {
            const auto& t = *std::find_if(shapes.begin(), shapes.end(),
                                          [&](const auto& r) { return r.shape_id == out[k]; });
            EXPECT_LT((pred.final_poses(int(k)) - t.poses).cwiseAbs().maxCoeff(), 1e-4f) << out[k];
        }
        return out;
    };
    using Ids = std::vector<std::string>;
    EXPECT_EQ(ids(0.0, 3), (Ids{"own", "twins", "nudged"}));  // as ranked
    EXPECT_EQ(ids(0.01, 2), (Ids{"own", "other"}));
    EXPECT_EQ(ids(0.01, 3), (Ids{"own", "other", "twins"}));  // then the passed-over, in order
    EXPECT_EQ(ids(0.01, 5), (Ids{"own", "other", "twins", "nudged", "nudged"}));
    EXPECT_EQ(ids(0.01, 1), (Ids{"own"}));
    // A nudge past the threshold counts: 0.02 moves part 2 by a Chamfer of 2 x 0.02^2.
    EXPECT_EQ(ids(0.0005, 3), (Ids{"own", "nudged", "other"}));
    // The option goes through the files; a file without it ranks as before.
    nlohmann::json j = to_json(RetrievalOptions{});
    EXPECT_DOUBLE_EQ(j["distinct_samples"].get<double>(), RetrievalOptions{}.distinct_samples);
    j.erase("distinct_samples");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).distinct_samples, 0.0);
}

// RetrievalOptions::cover_categories_from: without a category, the samples from that one on are
// first the nearest template of each category the earlier ones do not hold (a request-only one
// too), cheapest first. Three chairs of the kit's own design (cost 0, distinct), a table and a
// request-only `other` shape a little (other) and more (table) unlike it.
TEST(Retrieval, MinOfKBringsInTheNearestTemplateOfEachOtherCategory) {
    io::ShapeRecord kit = test::make_shape("kit", 3, 64, 5, /*twins=*/false);
    kit.category = "chair";
    std::vector<io::ShapeRecord> shapes(5, kit);
    const char* ids[] = {"c0", "c1", "c2", "tbl", "oth"};
    for (std::size_t k = 0; k < shapes.size(); ++k) shapes[k].shape_id = ids[k];
    shapes[1].poses(2, 0) += 0.5f;
    shapes[2].poses(2, 0) += 1.0f;
    shapes[3].category = "table";
    shapes[3].points[0] *= 1.5f;
    shapes[4].category = "other";
    shapes[4].points[0] *= 1.2f;
    const auto sources = [&](double from, int samples, const std::string& category = {}) {
        RetrievalOptions o;
        o.request_only = {"other"};
        o.cover_categories_from = from;
        PredictOptions po = with_samples(samples);
        po.category = category;
        const std::vector<ShapePrediction> pred = predictor(shapes, o).predict({&kit}, po);
        std::vector<std::string> out;
        for (const io::TemplateSource& t : pred[0].sources) out.push_back(t.id);
        return out;
    };
    using Ids = std::vector<std::string>;
    EXPECT_EQ(sources(0, 4), (Ids{"c0", "c1", "c2", "tbl"}));  // `other` never competes
    EXPECT_EQ(sources(2, 4), (Ids{"c0", "c1", "oth", "tbl"}));
    EXPECT_EQ(sources(2, 5), (Ids{"c0", "c1", "oth", "tbl", "c2"}));
    EXPECT_EQ(sources(2, 3), (Ids{"c0", "c1", "oth"}));
    EXPECT_EQ(sources(2, 2), (Ids{"c0", "c1"}));                       // K not above it: as ranked
    EXPECT_EQ(sources(2, 4, "chair"), (Ids{"c0", "c1", "c2", "c2"}));  // a category: its own
    // The option goes through the files; a file without it brings none in.
    nlohmann::json j = to_json(RetrievalOptions{});
    EXPECT_DOUBLE_EQ(j["cover_categories_from"].get<double>(),
                     RetrievalOptions{}.cover_categories_from);
    j.erase("cover_categories_from");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).cover_categories_from, 0.0);
}

TEST(Retrieval, AKitsRealSizeInItsFilesUnitsChoosesAmongLikeDesigns) {
    // A 1 m and a 2 m design of the same proportions; the kit is the 2 m one, its file in
    // centimetres (scale 200 file units).
    std::vector<io::ShapeRecord> shapes = {test::make_shape("small", 4, 64, 1),
                                           test::make_shape("large", 4, 64, 1)};
    shapes[0].scale = 1.0;
    shapes[1].scale = 2.0;
    const auto p = std::make_shared<const RetrievalPredictor>(
        TemplateLibrary::build(test::record_pointers(shapes), 64));
    io::ShapeRecord kit = shapes[1];
    kit.scale = 200.0;
    PredictOptions o;
    o.metres_per_unit = 0.01;
    EXPECT_EQ(p->predict({&kit}, o)[0].sources[0].id, "large");
    // Read as metres, it is past every size ratio the cost tells apart: shape alone decides
    // (a tie, library order).
    o.metres_per_unit = 1.0;
    EXPECT_EQ(p->predict({&kit}, o)[0].sources[0].id, "small");
    // Sizes unknown: not compared.
    o.metres_per_unit = 0.0;
    EXPECT_EQ(p->predict({&kit}, o)[0].sources[0].id, "small");
    kit.scale = 2.0;
    o.metres_per_unit = 1.0;
    EXPECT_EQ(p->predict({&kit}, o)[0].sources[0].id, "large");

    // What `assemble` does: the pose provider reads the prepared kit's file units (a centimetre
    // file says 0.01; one that says nothing is taken as metres).
    PredictorPoseProvider provider(p, "lib", {}, false);
    pipeline::PreparedKit prepared;
    prepared.record = shapes[1];
    prepared.record.scale = 200.0;
    prepared.unit_scale = 0.01;
    std::vector<io::TemplateSource> sources;
    provider.predict_with_sources(prepared, {}, sources);
    ASSERT_EQ(sources.size(), 1u);
    EXPECT_EQ(sources[0].id, "large");
    prepared.unit_scale = 0.0;
    provider.predict_with_sources(prepared, {}, sources);
    EXPECT_EQ(sources.at(0).id, "small");
}

TEST(Retrieval, CategoriesChooseWhichTemplatesCompete) {
    const std::vector<io::ShapeRecord> shapes =
        test::three_template_shapes("chair", "table", "chair");
    const RetrievalPredictor p(TemplateLibrary::build(test::record_pointers(shapes), 64));
    io::ShapeRecord kit = shapes[1];  // the table itself
    PredictOptions o;
    o.samples = 2;
    EXPECT_EQ(p.predict({&kit}, o)[0].sources[0].id, shapes[1].shape_id);
    // --category chair: only the chairs compete, whatever the kit's own category.
    o.category = "chair";
    // (Each result kept: a range-for over a member of a temporary would read freed memory.)
    const std::vector<ShapePrediction> given = p.predict({&kit}, o);
    for (const io::TemplateSource& t : given[0].sources) EXPECT_EQ(t.category, "chair") << t.id;
    // By the kit's own category; one the library lacks (or none) draws from every template.
    o.category.clear();
    o.own_category = true;
    kit.category = "chair";
    const std::vector<ShapePrediction> own = p.predict({&kit}, o);
    for (const io::TemplateSource& t : own[0].sources) EXPECT_EQ(t.category, "chair") << t.id;
    for (const char* c : {"sofa", ""}) {
        kit.category = c;
        EXPECT_EQ(p.predict({&kit}, o)[0].sources[0].id, shapes[1].shape_id) << c;
    }
    // In-process assembly draws the same way.
    kit.category = "chair";
    const auto placed = std::vector<std::vector<bool>>{{true, true, false, false, false}};
    const auto ip = p.predict_inprocess({&kit}, placed, o);
    ASSERT_EQ(ip.size(), 1u);
    // A category the library does not hold is a usage error naming those it has.
    o.category = "sofa";
    try {
        p.predict({&kit}, o);
        ADD_FAILURE() << "drew from a category the library lacks";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
        EXPECT_NE(std::string(e.what()).find("'sofa'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("chair, table"), std::string::npos) << e.what();
    }
    EXPECT_THROW(p.predict_inprocess({&kit}, placed, o), Error);
    EXPECT_NO_THROW(p.check_category("table"));
    EXPECT_NO_THROW(p.check_category(""));
}

TEST(Retrieval, RequestOnlyTemplatesServeOnlyTheirOwnCategory) {
    const std::vector<io::ShapeRecord> shapes =
        test::three_template_shapes("chair", "other", "chair");
    RetrievalOptions ro;
    ro.request_only = {"other"};
    const RetrievalPredictor p(TemplateLibrary::build(test::record_pointers(shapes), 64, ro));
    io::ShapeRecord kit = shapes[1];  // the "other" template's own shape
    PredictOptions o;
    o.samples = 2;
    const std::vector<ShapePrediction> plain = p.predict({&kit}, o);
    for (const io::TemplateSource& t : plain[0].sources) EXPECT_EQ(t.category, "chair") << t.id;
    o.own_category = true;  // eval --by-category: the kit's own category draws it
    EXPECT_EQ(p.predict({&kit}, o)[0].sources[0].id, shapes[1].shape_id);
    o.own_category = false;
    o.category = "other";  // assemble --category other
    EXPECT_EQ(p.predict({&kit}, o)[0].sources[0].id, shapes[1].shape_id);

    // Every category request-only: a kit of no category has no template, a usage error.
    ro.request_only = {"other", "chair"};
    const RetrievalPredictor none(TemplateLibrary::build(test::record_pointers(shapes), 64, ro));
    o.category.clear();
    kit.category.clear();
    for (int inprocess = 0; inprocess < 2; ++inprocess) try {
            if (inprocess)
                none.predict_inprocess({&kit}, {{true, false, false, false, false}}, o);
            else
                none.predict({&kit}, o);
            ADD_FAILURE() << "assembled a kit with no template to draw";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::usage) << e.what();
            EXPECT_NE(std::string(e.what()).find("(other, chair)"), std::string::npos) << e.what();
        }
}

TEST(Retrieval, InProcessMovesTheTemplateOntoThePlacedParts) {
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    const RetrievalPredictor p(TemplateLibrary::build(test::record_pointers(shapes), 64));
    ASSERT_TRUE(p.has_inprocess_decoder());
    // Shape b as a half-built kit in another frame: every pose moved by one rigid motion G.
    io::ShapeRecord kit = shapes[1];
    const Eigen::Quaternionf g(Eigen::AngleAxisf(1.1f, Eigen::Vector3f(1, 2, 3).normalized()));
    const Eigen::Vector3f gt(0.3f, -0.2f, 0.5f);
    for (Eigen::Index i = 0; i < kit.poses.rows(); ++i) {
        const Eigen::Quaternionf q =
            g * Eigen::Quaternionf(kit.poses(i, 3), kit.poses(i, 4), kit.poses(i, 5), kit.poses(i, 6));
        const Eigen::Vector3f t = g * kit.poses.row(i).head<3>().transpose() + gt;
        kit.poses.row(i) << t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z();
    }
    const io::PoseMatrix truth = kit.poses;
    for (Eigen::Index i : {3, 4}) kit.poses.row(i) << 0, 0, 0, 1, 0, 0, 0;  // not placed yet
    PredictOptions o;
    o.samples = 2;
    const auto out = p.predict_inprocess({&kit}, {{true, true, true, false, false}}, o);
    ASSERT_EQ(out.size(), 1u);
    ASSERT_EQ(out[0].size(), 2u);
    const io::PoseMatrix& poses = out[0][0];
    for (Eigen::Index i : {0, 1, 2}) EXPECT_TRUE(poses.row(i).isApprox(kit.poses.row(i)));
    for (Eigen::Index i : {3, 4}) {
        EXPECT_TRUE(poses.row(i).head<3>().isApprox(truth.row(i).head<3>(), 1e-4f)) << i;
        const Eigen::Quaternionf a(poses(i, 3), poses(i, 4), poses(i, 5), poses(i, 6)),
            b(truth(i, 3), truth(i, 4), truth(i, 5), truth(i, 6));
        EXPECT_GT(std::abs(a.dot(b)), 1.0f - 1e-5f) << i;
    }
}

// Twins (one cloud, two places) tie in every descriptor, so the descriptor pairing is a toss-up
// that follows the part order; in-process assembly pairs them again by where the placed twin is,
// so the one to place takes the other place in any part order.
TEST(Retrieval, InProcessPairsTwinsByWhereThePlacedOneIs) {
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    // These random shapes' parts touch nothing, their true places included: the floating test
    // (InProcessPutsThePartToPlaceWhereItTouchesTheOthers) is off.
    RetrievalOptions no_float;
    no_float.inprocess_float_gap = 0.0;
    const RetrievalPredictor p(TemplateLibrary::build(test::record_pointers(shapes), 64, no_float));
    for (const std::vector<std::size_t>& order :
         {std::vector<std::size_t>{0, 1, 2, 3, 4}, std::vector<std::size_t>{1, 0, 2, 3, 4},
          std::vector<std::size_t>{4, 2, 1, 3, 0}}) {
        io::ShapeRecord kit = io::permute_parts(shapes[1], order);
        const io::PoseMatrix truth = kit.poses;
        // Kit part k is shape part order[k]: leave out whichever holds the twin 0, place the rest.
        const auto left = std::size_t(std::find(order.begin(), order.end(), 0) - order.begin());
        std::vector<bool> placed(5, true);
        placed[left] = false;
        kit.poses.row(Eigen::Index(left)) << 0, 0, 0, 1, 0, 0, 0;
        const auto out = p.predict_inprocess({&kit}, {placed});
        ASSERT_EQ(out.size(), 1u);
        const io::PoseMatrix& poses = out[0][0];
        EXPECT_TRUE(poses.row(Eigen::Index(left))
                        .head<3>()
                        .isApprox(truth.row(Eigen::Index(left)).head<3>(), 1e-4f))
            << "order " << order[0] << order[1] << order[2] << order[3] << order[4] << ": at "
            << poses.row(Eigen::Index(left)).head<3>() << ", truth "
            << truth.row(Eigen::Index(left)).head<3>();
    }
}

// A kit whose top is longer than the template's: the template's layout is stretched to the kit's
// part sizes before it is moved onto the placed parts, so that the leg to place goes where the
// longer top needs it, not under the template's shorter one.
TEST(Retrieval, InProcessStretchesTheTemplateToTheKitsPartSizes) {
    const std::vector<io::ShapeRecord> shapes = {test::little_table("table", 1.0f)};
    io::ShapeRecord kit = test::little_table("kit", 1.5f);
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
    ASSERT_GT(lib.options().stretch, 0.0);
    // The kit's truth: the template stretched to it (the legs further apart than 1.8). Only the
    // top is placed, so the placed parts say nothing of the spacing: the stretch alone does it.
    const std::vector<PartDescriptor> parts = describe_parts(kit, 64);
    kit.poses = lib.stretched_poses(parts, lib.match(parts, 0));
    ASSERT_GT(kit.poses(1, 0) - kit.poses(2, 0), 1.8f + 0.3f);
    const io::PoseMatrix truth = kit.poses;
    for (Eigen::Index i : {1, 2}) kit.poses.row(i) << 0, 0, 0, 1, 0, 0, 0;  // the legs to place
    const std::vector<std::vector<bool>> placed = {{true, false, false}};
    const auto out = RetrievalPredictor(lib).predict_inprocess({&kit}, placed);
    for (Eigen::Index i : {1, 2})
        EXPECT_TRUE(out[0][0].row(i).head<3>().isApprox(truth.row(i).head<3>(), 1e-4f))
            << out[0][0].row(i) << " against " << truth.row(i);
    // Unstretched, the legs stand where the template's do.
    RetrievalOptions o;
    o.stretch = 0.0;
    const auto rigid =
        predictor(shapes, o).predict_inprocess({&kit}, placed);
    EXPECT_GT((rigid[0][0].row(2).head<3>() - truth.row(2).head<3>()).norm(), 0.2f);
}

// A kit whose parts are the template's but stand further apart (legs 2.34 apart, not 1.8): the
// parts' sizes give no stretch, the placed parts' positions do, and the leg to place follows them.
TEST(Retrieval, InProcessSpacesThePartsToPlaceAsThePlacedOnesAre) {
    const std::vector<io::ShapeRecord> shapes = {test::little_table("table", 1.0f)};
    const RetrievalPredictor p(TemplateLibrary::build(test::record_pointers(shapes), 64));
    io::ShapeRecord kit = test::little_table("kit", 1.0f);
    kit.poses(1, 0) = 1.17f;
    kit.poses(2, 0) = -1.17f;
    const io::PoseMatrix truth = kit.poses;
    kit.poses.row(2) << 0, 0, 0, 1, 0, 0, 0;  // the leg to place
    const auto out = p.predict_inprocess({&kit}, {{true, true, false}});
    // The rigid fit alone, a compromise between the top and the moved leg, leaves the other leg
    // at x = -0.75, 0.43 from where it belongs (checked); spaced, it goes out to the kit's (the
    // fit's slight turn leaves it 0.13 low).
    EXPECT_LT(out[0][0](2, 0), -1.08f) << out[0][0].row(2);
    EXPECT_LT((out[0][0].row(2).head<3>() - truth.row(2).head<3>()).norm(), 0.16f)
        << out[0][0].row(2) << " against " << truth.row(2);
    // One placed part says nothing of the spacing: the template's moved rigidly.
    io::ShapeRecord one = kit;
    one.poses.row(1) << 0, 0, 0, 1, 0, 0, 0;
    const auto rigid = p.predict_inprocess({&one}, {{true, false, false}});
    EXPECT_LT((rigid[0][0].row(2).head<3>() - shapes[0].poses.row(2).head<3>()).norm(), 1e-4f)
        << rigid[0][0].row(2);
}

// test::little_table with a shelf (a 1.5 x 0.05 x 0.8 box of its own class) at height 0.3, part 3.
io::ShapeRecord table_with_shelf(const std::string& id, std::mt19937& rng) {
    io::ShapeRecord r = test::little_table(id, 1.0f);
    r.part_names.push_back("shelf");
    r.part_labels.push_back("");
    r.points.push_back(test::box_points(Eigen::Vector3f(1.5f, 0.05f, 0.8f), 64, rng));
    r.equivalence.push_back(2);
    r.poses.conservativeResize(4, 7);
    r.poses.row(3) << 0, 0.3f, 0, 1, 0, 0, 0;
    r.contacts = io::ContactMatrix::Zero(16, 4);
    return r;
}

// The only template sets its legs left and right, the kit's stand front and back: however the
// template is moved onto the placed parts, it puts the leg to place elsewhere. The kit's own
// placed parts say where: its top and shelf lie on the plane z = 0, the placed leg in front of
// it, so the leg to place takes the placed leg's mirror image behind (RetrievalOptions::mirror).
TEST(Retrieval, InProcessPutsAPartWhoseTwinIsPlacedInTheTwinsMirrorSlot) {
    std::mt19937 rng(21);
    const io::ShapeRecord table = table_with_shelf("table", rng);
    io::ShapeRecord kit = table;
    kit.poses.row(1) << 0, 0.5f, 0.4f, 1, 0, 0, 0;
    kit.poses.row(2) << 0, 0.5f, -0.4f, 1, 0, 0, 0;
    const io::PoseMatrix truth = kit.poses;
    kit.poses.row(2) << 0, 0, 0, 1, 0, 0, 0;  // the leg to place
    const std::vector<std::vector<bool>> placed = {{true, true, false, true}};
    const std::vector<io::ShapeRecord> shapes = {table};
    const auto leg = [&](double mirror) {
        RetrievalOptions o;
        o.mirror = mirror;
        const RetrievalPredictor p = predictor(shapes, o);
        const io::PoseMatrix out = p.predict_inprocess({&kit}, placed).at(0).at(0);
        for (Eigen::Index i : {0, 1, 3}) EXPECT_EQ(out.row(i), kit.poses.row(i));
        return Eigen::RowVectorXf(out.row(2));
    };
    ASSERT_GT(RetrievalOptions{}.mirror, 0.0);
    const Eigen::RowVectorXf mirrored = leg(RetrievalOptions{}.mirror), copied = leg(0.0);
    EXPECT_TRUE(mirrored.head<3>().isApprox(truth.row(2).head<3>(), 1e-5f)) << mirrored;
    // The leg's box is mirror symmetric in every axis: its mirrored rotation is one that maps
    // the box onto itself.
    const Eigen::Matrix3f rot =
        Eigen::Quaternionf(mirrored[3], mirrored[4], mirrored[5], mirrored[6]).toRotationMatrix();
    const Eigen::Vector3f leg_box(0.1f, 1.0f, 0.1f);
    EXPECT_TRUE((rot.cwiseAbs() * leg_box).isApprox(leg_box, 1e-5f)) << rot;
    EXPECT_GT((copied.head<3>() - truth.row(2).head<3>()).norm(), 0.3f) << copied;
    // A plane must hold most placed parts: asking for all of them (the placed leg's image is
    // the leg to place, not a placed part) leaves the template's pose.
    RetrievalOptions strict;
    strict.mirror_support = 1.0;
    const RetrievalPredictor sp(TemplateLibrary::build(test::record_pointers(shapes), 64, strict));
    EXPECT_EQ(Eigen::RowVectorXf(sp.predict_inprocess({&kit}, placed).at(0).at(0).row(2)), copied);
    // Both options go through the files; a file without `mirror` completes nothing, and a
    // support outside [0, 1] is refused.
    nlohmann::json j = to_json(strict);
    EXPECT_DOUBLE_EQ(j["mirror"].get<double>(), RetrievalOptions{}.mirror);
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).mirror_support, 1.0);
    j.erase("mirror");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).mirror, 0.0);
    j["mirror_support"] = 1.5;
    EXPECT_THROW(retrieval_options_from_json(j), Error);
    j["mirror_support"] = -0.1;
    EXPECT_THROW(retrieval_options_from_json(j), Error);
}

// Two templates for a kit of a top, a shelf and two legs, the top and the shelf placed: "fit"
// holds the kit's top and shelf where the kit has them but legs of another shape (their points
// gathered at the foot) at x = +-0.3; "like" holds the kit's very parts, its shelf 0.2 higher. The
// placed parts fit "fit" exactly, "like" only nearly; the match cost says "like" is the kit's
// design. By the fit alone "fit" lends its legs; with the cost counted
// (RetrievalOptions::inprocess_cost_weight), "like" does.
TEST(Retrieval, InProcessCountsTheMatchCostBesideTheFit) {
    std::mt19937 rng(31);
    io::ShapeRecord kit = table_with_shelf("kit", rng);
    io::ShapeRecord fit = kit, like = kit;
    fit.shape_id = "fit";
    like.shape_id = "like";
    // The same box as the kit's legs (so that nothing stretches), its points gathered at its foot.
    fit.points[1] = test::box_points(Eigen::Vector3f(0.1f, 1.0f, 0.1f), 64, rng);
    for (Eigen::Index k = 0; k < 64; ++k)
        fit.points[1](k, 1) = k == 0 ? 0.5f : -0.5f + 0.3f * (fit.points[1](k, 1) + 0.5f);
    fit.points[1](1, 1) = -0.5f;
    fit.points[2] = fit.points[1];
    fit.poses(1, 0) = 0.3f;
    fit.poses(2, 0) = -0.3f;
    like.poses(3, 1) = 0.5f;
    const std::vector<io::ShapeRecord> shapes = {fit, like};
    const io::PoseMatrix truth = kit.poses;
    for (Eigen::Index i : {1, 2}) kit.poses.row(i) << 0, 0, 0, 1, 0, 0, 0;  // the legs to place
    const std::vector<std::vector<bool>> placed = {{true, false, false, true}};
    const auto legs_x = [&](double weight) {
        RetrievalOptions o;
        o.inprocess_cost_weight = weight;
        // "like"'s legs, spaced as its higher shelf says, end short of the top: the floating
        // test (InProcessPutsThePartToPlaceWhereItTouchesTheOthers) is off.
        o.inprocess_float_gap = 0.0;
        const RetrievalPredictor p = predictor(shapes, o);
        const io::PoseMatrix out = p.predict_inprocess({&kit}, placed).at(0).at(0);
        return std::max(std::abs(out(1, 0)), std::abs(out(2, 0)));
    };
    ASSERT_GT(RetrievalOptions{}.inprocess_cost_weight, 0.0);
    EXPECT_NEAR(legs_x(0.0), 0.3f, 1e-4f);
    // "like", moved onto the placed parts, stands its legs where the kit's are, give or take
    // the compromise its higher shelf forces on the fit.
    EXPECT_NEAR(legs_x(RetrievalOptions{}.inprocess_cost_weight), truth(1, 0), 0.05f);
    // The weight goes through the files; a file without it ranks by the fit alone.
    nlohmann::json j = to_json(RetrievalOptions{});
    EXPECT_DOUBLE_EQ(j["inprocess_cost_weight"].get<double>(),
                     RetrievalOptions{}.inprocess_cost_weight);
    j.erase("inprocess_cost_weight");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).inprocess_cost_weight, 0.0);
}

// Two templates for a kit of a top, two legs and a shelf between them, the shelf to place: "air"
// holds the kit's very parts but its shelf 1.5 below the legs' feet; "held" its shelf where the
// kit has it, its legs 0.1 further out. The placed parts fit "air" exactly, "held" only nearly,
// so by the ranking alone "air" lends its shelf, in the air; with the floating test
// (RetrievalOptions::inprocess_float_gap) it goes behind "held", whose shelf touches the legs.
TEST(Retrieval, InProcessPutsThePartToPlaceWhereItTouchesTheOthers) {
    std::mt19937 rng(41);
    io::ShapeRecord kit = table_with_shelf("kit", rng);
    // A shelf as wide as the legs stand apart, so that it touches them.
    kit.points[3] = test::box_points(Eigen::Vector3f(1.8f, 0.05f, 0.8f), 64, rng);
    io::ShapeRecord air = kit, held = kit;
    air.shape_id = "air";
    held.shape_id = "held";
    air.poses(3, 1) = -1.5f;
    held.poses(1, 0) = 1.0f;
    held.poses(2, 0) = -1.0f;
    const std::vector<io::ShapeRecord> shapes = {air, held};
    const io::PoseMatrix truth = kit.poses;
    kit.poses.row(3) << 0, 0, 0, 1, 0, 0, 0;  // the shelf to place
    const std::vector<std::vector<bool>> placed = {{true, true, true, false}};
    const auto shelf_y = [&](double gap, int samples) {
        RetrievalOptions o;
        o.inprocess_float_gap = gap;
        const RetrievalPredictor p = predictor(shapes, o);
        const PredictOptions po = with_samples(samples);
        const std::vector<io::PoseMatrix> out = p.predict_inprocess({&kit}, placed, po).at(0);
        std::vector<float> y;
        for (const io::PoseMatrix& poses : out) {
            for (Eigen::Index i : {0, 1, 2}) EXPECT_EQ(poses.row(i), kit.poses.row(i));
            y.push_back(poses(3, 1));
        }
        return y;
    };
    ASSERT_GT(RetrievalOptions{}.inprocess_float_gap, 0.0);
    EXPECT_NEAR(shelf_y(0.0, 1).at(0), -1.5f, 1e-4f);
    EXPECT_NEAR(shelf_y(RetrievalOptions{}.inprocess_float_gap, 1).at(0), truth(3, 1), 0.05f);
    // The floating template is not dropped: it is the second sample.
    const std::vector<float> two = shelf_y(RetrievalOptions{}.inprocess_float_gap, 2);
    ASSERT_EQ(two.size(), 2u);
    EXPECT_NEAR(two[0], truth(3, 1), 0.05f);
    EXPECT_NEAR(two[1], -1.5f, 1e-4f);
    // A gap larger than the distance to the feet lets "air" stand first again.
    EXPECT_NEAR(shelf_y(2.0, 1).at(0), -1.5f, 1e-4f);
    // The gap goes through the files; a file without it ranks as before.
    nlohmann::json j = to_json(RetrievalOptions{});
    EXPECT_DOUBLE_EQ(j["inprocess_float_gap"].get<double>(),
                     RetrievalOptions{}.inprocess_float_gap);
    j.erase("inprocess_float_gap");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).inprocess_float_gap, 0.0);
    j["inprocess_float_gap"] = -0.1;
    EXPECT_THROW(retrieval_options_from_json(j), Error);
}

// A kit of eight boxes of distinct sizes in a ring and a small cube standing on box 0, the cube to
// place, and two templates: "out" holds the kit's parts but box 0, with the cube on it, 0.4
// further out; "turned" its parts where the kit has them but the long box 4, across the ring,
// turned a quarter about its centre. The placed parts fit "out" better as a whole (one part 0.4
// off against one long part turned), but it misplaces the very box the cube stands on; with the
// neighbours' misfit weighed (RetrievalOptions::inprocess_neighbour_weight), "turned", whose box
// 0 stands where the kit's does, lends the cube.
TEST(Retrieval, InProcessWeighsHowTheTemplatePlacesThePartsNeighbour) {
    std::mt19937 rng(43);
    io::ShapeRecord kit = test::make_shape("kit", 9, 64, 7, /*twins=*/false);
    kit.points[0] = test::box_points(Eigen::Vector3f(0.3f, 0.3f, 0.3f), 64, rng);
    kit.points[4] = test::box_points(Eigen::Vector3f(1.0f, 0.1f, 0.1f), 64, rng);
    kit.points[8] = test::box_points(Eigen::Vector3f(0.2f, 0.2f, 0.2f), 64, rng);
    for (int i = 0; i < 8; ++i) {
        const float a = float(EIGEN_PI) * float(i) / 4.0f;
        kit.poses.row(i) << std::cos(a), 0, std::sin(a), 1, 0, 0, 0;
    }
    kit.poses.row(8) << 1.0f, 0.25f, 0, 1, 0, 0, 0;  // on box 0 (its top at 0.15)
    io::ShapeRecord out = kit, turned = kit;
    out.shape_id = "out";
    turned.shape_id = "turned";
    out.poses(0, 0) = 1.4f;
    out.poses(8, 0) = 1.4f;
    const Eigen::Quaternionf quarter(
        Eigen::AngleAxisf(float(EIGEN_PI / 2), Eigen::Vector3f::UnitY()));
    turned.poses.row(4).tail<4>() << quarter.w(), quarter.x(), quarter.y(), quarter.z();
    const std::vector<io::ShapeRecord> shapes = {out, turned};
    const io::PoseMatrix truth = kit.poses;
    kit.poses.row(8) << 0, 0, 0, 1, 0, 0, 0;  // the cube to place
    std::vector<bool> placed(9, true);
    placed[8] = false;
    const auto cube = [&](double weight) {
        RetrievalOptions o;
        o.inprocess_neighbour_weight = weight;
        o.inprocess_float_gap = 0.0;  // the neighbours alone
        const RetrievalPredictor p = predictor(shapes, o);
        const io::PoseMatrix poses = p.predict_inprocess({&kit}, {placed}).at(0).at(0);
        for (Eigen::Index i = 0; i < 8; ++i) EXPECT_EQ(poses.row(i), kit.poses.row(i));
        return Eigen::Vector3f(poses.row(8).head<3>().transpose());
    };
    const Eigen::Vector3f at = truth.row(8).head<3>().transpose();
    EXPECT_GT((cube(0.0) - at).norm(), 0.15f) << cube(0.0).transpose();
    ASSERT_GT(RetrievalOptions{}.inprocess_neighbour_weight, 0.0);
    EXPECT_LT((cube(RetrievalOptions{}.inprocess_neighbour_weight) - at).norm(), 0.05f)
        << cube(RetrievalOptions{}.inprocess_neighbour_weight).transpose();
    // The weight goes through the files; a file without it does not count the neighbours.
    nlohmann::json j = to_json(RetrievalOptions{});
    EXPECT_DOUBLE_EQ(j["inprocess_neighbour_weight"].get<double>(),
                     RetrievalOptions{}.inprocess_neighbour_weight);
    j.erase("inprocess_neighbour_weight");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(j).inprocess_neighbour_weight, 0.0);
}

}  // namespace
}  // namespace partasm::model
