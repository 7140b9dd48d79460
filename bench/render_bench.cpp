// Renderer benchmarks (llvmpipe or GPU, whichever EGL picks): a 512x512 thumbnail of a 20-part,
// ~50k-triangle chair, context creation, and a 100-model contact sheet rendered in memory.
// bench/render_vs_blender.sh compares the same work with Blender's Workbench engine.
//
//   render_bench [benchmark flags]           run the benchmarks
//   render_bench --write-models DIR          write DIR/chair_50k.glb and DIR/sheet/chair_NNN.glb
//                                            (100 chairs of ~5.6k triangles) for the comparison
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include "bench/furniture_models.h"
#include "io/export.h"
#include "pipeline/render/contact_sheet.h"
#include "pipeline/render/renderer.h"

namespace {

using namespace partasm;

constexpr bench::ChairDetail kSheetDetail{4, 24, 6};

pipeline::Renderer& renderer() {
    static pipeline::Renderer r;
    return r;
}

void BM_Thumbnail512(benchmark::State& state) {
    const io::Scene chair = bench::make_chair(1);
    pipeline::RenderOptions o;
    o.outline = state.range(0) != 0;
    for (auto _ : state) benchmark::DoNotOptimize(renderer().render(chair, o));
    state.counters["triangles"] = double(chair.triangle_count());
    state.SetLabel(renderer().description());
}
BENCHMARK(BM_Thumbnail512)->Arg(0)->Arg(1)->ArgName("outline")->Unit(benchmark::kMillisecond);

void BM_ThumbnailWithNewContext(benchmark::State& state) {
    const io::Scene chair = bench::make_chair(1);
    for (auto _ : state) benchmark::DoNotOptimize(pipeline::render_thumbnail(chair));
}
BENCHMARK(BM_ThumbnailWithNewContext)->Unit(benchmark::kMillisecond);

void BM_ContactSheet100(benchmark::State& state) {
    std::vector<io::Scene> chairs;
    for (unsigned i = 0; i < 100; ++i) chairs.push_back(bench::make_chair(i, kSheetDetail));
    pipeline::RenderOptions o;
    o.width = o.height = static_cast<int>(state.range(0));
    for (auto _ : state) {
        std::vector<pipeline::SheetCell> cells;
        for (unsigned i = 0; i < chairs.size(); ++i)
            cells.push_back({renderer().render(chairs[i], o), fmt::format("chair_{:03}", i)});
        benchmark::DoNotOptimize(pipeline::compose_contact_sheet(cells));
    }
}
BENCHMARK(BM_ContactSheet100)
    ->Arg(128)
    ->ArgName("cell")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

int write_models(const std::string& dir) {
    namespace fs = std::filesystem;
    fs::create_directories(fs::path(dir) / "sheet");
    const io::Scene chair = bench::make_chair(1);
    io::export_scene(chair, (fs::path(dir) / "chair_50k.glb").string());
    fmt::print("{}/chair_50k.glb: {} parts, {} triangles\n", dir, chair.parts.size(),
               chair.triangle_count());
    for (unsigned i = 0; i < 100; ++i)
        io::export_scene(bench::make_chair(i, kSheetDetail),
                         (fs::path(dir) / "sheet" / fmt::format("chair_{:03}.glb", i)).string());
    fmt::print("{}/sheet: 100 chairs of {} triangles\n", dir,
               bench::make_chair(0, kSheetDetail).triangle_count());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::strcmp(argv[1], "--write-models") == 0) return write_models(argv[2]);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
