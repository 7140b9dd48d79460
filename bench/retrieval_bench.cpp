// Template retrieval (model/engine/retrieval.h) against the bundled library: the time to pose one
// kit of P parts (docs/benchmarks.md "## Template retrieval").
//
//   retrieval_bench [benchmark flags]   from the repository root, or with PARTASM_LIBRARY=DIR
//
// The kit is P random boxes (256 points each, seeded), so every template is scored; the search is
// exhaustive, so its time depends on the part counts, not on what the parts look like.
#include <benchmark/benchmark.h>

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

}  // namespace

BENCHMARK_MAIN();
