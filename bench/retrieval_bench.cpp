// Template retrieval (model/engine/retrieval.h) against the bundled library: the time to pose one
// kit of P parts (docs/benchmarks.md "## Template retrieval").
//
//   retrieval_bench [benchmark flags]   from the repository root, or with PARTASM_LIBRARY=DIR
//
// The kit is P random boxes (256 points each, seeded), so every template is scored; the search is
// exhaustive, so its time depends on the part counts, not on what the parts look like. In-process
// (BM_RetrieveKitInProcess): half the kit's parts single boxes on the plane x = 0, the other half
// mirror twins in pairs across it; the singles and one twin of each pair placed, the other twins
// to place, with the library's mirror slots (`mirror` as the file says) and without (mirror 0).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>

#include "model/engine/retrieval.h"
#include "pipeline/batch/parallel.h"

namespace {

using namespace partasm;

io::ShapeRecord random_kit(int parts, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> size(0.05f, 1.0f), u(-0.5f, 0.5f);
    io::ShapeRecord r;
    r.shape_id = "kit";
    r.poses = io::PoseMatrix::Zero(parts, 7);
    r.contacts = io::ContactMatrix::Zero(parts * parts, 4);
    for (int i = 0; i < parts; ++i) {
        r.part_names.push_back("p" + std::to_string(i));
        r.part_labels.emplace_back();
        const Eigen::Vector3f s(size(rng), size(rng), size(rng));
        io::PointMatrix p(256, 3);
        for (int k = 0; k < 256; ++k) p.row(k) << u(rng) * s.x(), u(rng) * s.y(), u(rng) * s.z();
        r.points.push_back(p);
        r.equivalence.push_back(i);
        r.poses(i, 3) = 1.0f;
    }
    return r;
}

const model::RetrievalPredictor& library() {
    static const auto lib = model::RetrievalPredictor::load(
        std::getenv("PARTASM_LIBRARY") ? std::getenv("PARTASM_LIBRARY") : "assets/models/default");
    return *lib;
}

void BM_RetrieveKit(benchmark::State& state) {
    pipeline::set_thread_count(1);
    const io::ShapeRecord kit = random_kit(int(state.range(0)), 7);
    model::PredictOptions o;
    o.samples = int(state.range(1));
    for (auto _ : state) benchmark::DoNotOptimize(library().predict({&kit}, o));
    state.counters["templates"] = double(library().library().templates().size());
}
BENCHMARK(BM_RetrieveKit)
    ->ArgNames({"parts", "samples"})
    ->Args({4, 1})
    ->Args({10, 1})
    ->Args({20, 1})
    ->Args({20, 10})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Singles at x = 0 (parts 0 .. P/2 - 1), then twins (one cloud) at +-x; placed: the singles and
// the first twin of each pair.
io::ShapeRecord mirrored_kit(int parts, unsigned seed, std::vector<bool>& placed) {
    io::ShapeRecord r = random_kit(parts, seed);
    std::mt19937 rng(seed + 1);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    placed.assign(std::size_t(parts), true);
    for (int i = 0; i < parts / 2; ++i) r.poses.row(i).head<3>() << 0.0f, u(rng), u(rng);
    for (int i = parts / 2; i + 1 < parts; i += 2) {
        r.points[std::size_t(i + 1)] = r.points[std::size_t(i)];
        r.equivalence[std::size_t(i + 1)] = r.equivalence[std::size_t(i)];
        const float x = 0.2f + std::abs(u(rng)), y = u(rng), z = u(rng);
        r.poses.row(i).head<3>() << -x, y, z;
        r.poses.row(i + 1).head<3>() << x, y, z;
        placed[std::size_t(i + 1)] = false;
    }
    // Ids renumbered in order of first appearance, as records hold them.
    std::vector<std::int32_t> ids;
    for (std::int32_t& e : r.equivalence) {
        const auto it = std::find(ids.begin(), ids.end(), e);
        const auto id = std::int32_t(it - ids.begin());
        if (it == ids.end()) ids.push_back(e);
        e = id;
    }
    return r;
}

const model::RetrievalPredictor& library_without_mirror() {
    static const model::RetrievalPredictor off = [] {
        model::TemplateLibrary lib = library().library();
        model::RetrievalOptions o = lib.options();
        o.mirror = 0.0;
        lib.set_options(o);
        return model::RetrievalPredictor(std::move(lib));
    }();
    return off;
}

void BM_RetrieveKitInProcess(benchmark::State& state) {
    pipeline::set_thread_count(1);
    std::vector<bool> placed;
    const io::ShapeRecord kit = mirrored_kit(int(state.range(0)), 7, placed);
    const model::RetrievalPredictor& p = state.range(1) ? library() : library_without_mirror();
    for (auto _ : state) benchmark::DoNotOptimize(p.predict_inprocess({&kit}, {placed}));
    state.counters["mirror"] = p.library().options().mirror;
}
BENCHMARK(BM_RetrieveKitInProcess)
    ->ArgNames({"parts", "mirror"})
    ->Args({8, 0})
    ->Args({8, 1})
    ->Args({20, 0})
    ->Args({20, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
