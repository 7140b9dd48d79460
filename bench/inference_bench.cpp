// Inference throughput, side by side in one process: the libtorch model (AssemblyModel, what
// partasm-torch runs) and the torch-free engine (InferenceEngine, what partasm assemble runs),
// same model file, same shapes, same noise (docs/benchmarks.md "### Torch-free inference engine").
//
// Usage: inference_bench [--model DIR] [--layers 6 --d-model 256 --heads 8 --ff-dim 512
//                        --points 1000 --noise-dim 64] [--parts 20] [--batch 8] [--samples 1]
//                        [--iters 10] [--threads 2] [--chunk 256] [--torch 0: engine only]
//                        [--dump DIR] [--peak 1: measure the GEMM peak first]
// Without --model a randomly initialised model of the given size is written to a temporary
// folder (weights do not matter for timing); --keep DIR writes it to DIR and keeps it (for
// `partasm assemble --model DIR`). --dump DIR writes the batch's inputs and the engine's
// zero-noise poses as raw little-endian arrays (points.f32: B x P x points x 3, equivalence.i32:
// B x P, poses.f32: B x P x 7, shape.json) so that bench/inference_pytorch.py can check that it
// runs the same model before timing it. Prints one JSON line per (impl, batch).
// --peak 1 (the default) first measures the machine's single-precision GEMM peak the way the
// engine calls OpenBLAS (one OpenBLAS thread per worker, --threads workers at once, square
// products of 256 and 1024: the larger rate is the peak; one JSON line "gemm_peak"), and every
// line then has the network's GEMM work per shape (counted by the engine's sgemm wrapper:
// gemm_gflop_per_shape), the rate that work would run at the peak (limit_shapes_per_s) and the
// share of it reached (pct_of_gemm_peak). Arithmetic outside sgemm (the 3 -> 64 PointNet layer,
// attention scores over at most 20 tokens, pooling) is below 1 % of it and not counted.
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_args.h"
#include "model/train/assembly_model.h"
#include "model/engine/blas.h"
#include "model/engine/engine.h"
#include "model/train/network_file.h"
#include "model/train/networks.h"
#include "model/train/train.h"
#include "pipeline/batch/parallel.h"

using namespace partasm;
using namespace partasm::model;
namespace fs = std::filesystem;

namespace {

io::ShapeRecord random_shape(int parts, int points, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    io::ShapeRecord r;
    r.shape_id = "bench" + std::to_string(seed);
    r.poses = io::PoseMatrix::Zero(parts, 7);
    r.contacts = io::ContactMatrix::Zero(parts * parts, 4);
    for (int i = 0; i < parts; ++i) {
        r.part_names.push_back("p" + std::to_string(i));
        r.part_labels.push_back("");
        io::PointMatrix p(points, 3);
        for (int k = 0; k < points; ++k) p.row(k) << u(rng), 0.3f * u(rng), 0.6f * u(rng);
        r.points.push_back(p);
        r.equivalence.push_back(i < 2 ? 0 : i - 1);  // parts 0 and 1 equivalent
        r.poses(i, 3) = 1.0f;
    }
    return r;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Writes the shapes and the engine's zero-noise poses as raw arrays for an outside check
// (points.f32, equivalence.i32, poses.f32, shape.json).
void dump_shapes(const InferenceEngine& engine, const std::vector<io::ShapeRecord>& shapes,
                 int parts, const std::string& dump_dir) {
    const ModelConfig& c = engine.config();
    fs::create_directories(dump_dir);
    std::vector<const io::ShapeRecord*> ptrs;
    for (const io::ShapeRecord& r : shapes) ptrs.push_back(&r);
    PredictOptions o;
    o.samples = 1;
    o.batch_size = static_cast<int>(ptrs.size());
    o.zero_noise_first = true;
    const auto out = engine.predict(ptrs, o);
    std::ofstream pts(fs::path(dump_dir) / "points.f32", std::ios::binary),
        eq(fs::path(dump_dir) / "equivalence.i32", std::ios::binary),
        poses(fs::path(dump_dir) / "poses.f32", std::ios::binary);
    for (std::size_t s = 0; s < shapes.size(); ++s) {
        for (int p = 0; p < parts; ++p) {
            const io::PointMatrix& cloud = shapes[s].points[std::size_t(p)];  // row-major n x 3
            pts.write(reinterpret_cast<const char*>(cloud.data()),
                      std::streamsize(sizeof(float)) * c.points * 3);
            const std::int32_t e = std::int32_t(shapes[s].equivalence[std::size_t(p)]);
            eq.write(reinterpret_cast<const char*>(&e), sizeof e);
            for (int k = 0; k < 7; ++k) {
                const float v = out[s].final_poses(0)(p, k);
                poses.write(reinterpret_cast<const char*>(&v), sizeof v);
            }
        }
    }
    std::ofstream(fs::path(dump_dir) / "shape.json")
        << nlohmann::json{{"batch", shapes.size()}, {"parts", parts}, {"points", c.points}}.dump()
        << "\n";
}

// GFLOP/s of `threads` workers each running single-threaded OpenBLAS sgemm (n x n x n) at once
// for at least `seconds`, after one untimed product each: the sum of each worker's products over
// the time it took.
double gemm_rate(int threads, int n, double seconds) {
    std::vector<std::thread> workers;
    std::vector<double> rate(std::size_t(threads), 0.0);
    for (int t = 0; t < threads; ++t)
        workers.emplace_back([&, t] {
            std::vector<float> a(std::size_t(n) * n, 0.5f), b(a), c(a.size());
            blas::sgemm_row_major(false, true, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f,
                                  c.data(), n);
            const auto s0 = std::chrono::steady_clock::now();
            std::uint64_t done = 0;
            while (seconds_since(s0) < seconds) {
                blas::sgemm_row_major(false, true, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f,
                                      c.data(), n);
                done += 2ull * n * n * n;
            }
            rate[std::size_t(t)] = double(done) / seconds_since(s0) / 1e9;
        });
    for (std::thread& w : workers) w.join();
    double total = 0;
    for (double r : rate) total += r;
    return total;
}

}  // namespace

int main(int argc, char** argv) {
    // As cli/main.cpp does for the network commands.
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
    std::map<std::string, int> a = {
        {"layers", 6},     {"d-model", 256}, {"heads", 8}, {"ff-dim", 512}, {"points", 1000},
        {"noise-dim", 64}, {"parts", 20},    {"batch", 8}, {"samples", 1},  {"iters", 10},
        {"threads", 2},    {"chunk", 256},   {"torch", 1}, {"peak", 1}};
    std::map<std::string, std::string> paths = {{"model", ""}, {"keep", ""}, {"dump", ""}};
    if (!bench::parse_bench_args(argc, argv, a, &paths)) return 1;
    std::string model_dir = paths["model"];
    const std::string keep_dir = paths["keep"], dump_dir = paths["dump"];
    set_thread_count(a["threads"]);            // libtorch
    pipeline::set_thread_count(a["threads"]);  // TBB (engine)
    fs::path tmp;
    if (model_dir.empty()) {
        const ModelConfig c = bench::bench_model_config(a, std::max(20, a["parts"]));
        torch::manual_seed(0);
        auto net = make_network(c);
        const fs::path dir = keep_dir.empty()
                                 ? fs::temp_directory_path() /
                                       ("partasm_inference_bench_" + std::to_string(::getpid()))
                                 : fs::path(keep_dir);
        if (keep_dir.empty()) tmp = dir;
        fs::create_directories(dir);
        write_model_files(dir.string(), *net, nullptr, {});
        model_dir = dir.string();
    }
    EngineOptions eo;
    eo.chunk_points = a["chunk"];
    auto t_load = std::chrono::steady_clock::now();
    const InferenceEngine engine = InferenceEngine::load(model_dir, eo);
    const double engine_load_ms = 1000.0 * seconds_since(t_load);
    t_load = std::chrono::steady_clock::now();
    const AssemblyModel torch_model = AssemblyModel::load(model_dir);
    const double torch_load_ms = 1000.0 * seconds_since(t_load);
    std::printf("{\"load_ms\": {\"engine\": %.1f, \"libtorch\": %.1f}}\n", engine_load_ms,
                torch_load_ms);
    double peak = 0;
    if (a["peak"]) {
        const double r256 = gemm_rate(a["threads"], 256, 1.0),
                     r1024 = gemm_rate(a["threads"], 1024, 1.0);
        peak = std::max(r256, r1024);
        nlohmann::json j = {{"gemm_peak",
                             {{"gflops", peak},
                              {"gflops_n256", r256},
                              {"gflops_n1024", r1024},
                              {"threads", a["threads"]},
                              {"openblas_kernels", blas::kernel_name()}}}};
        std::printf("%s\n", j.dump().c_str());
    }
    const ModelConfig& c = engine.config();
    std::vector<io::ShapeRecord> shapes;
    for (int i = 0; i < a["batch"]; ++i)
        shapes.push_back(random_shape(a["parts"], c.points, 100u + unsigned(i)));
    if (!dump_dir.empty()) dump_shapes(engine, shapes, a["parts"], dump_dir);
    for (const int batch : {1, a["batch"]}) {
        std::vector<const io::ShapeRecord*> ptrs;
        for (int i = 0; i < batch; ++i) ptrs.push_back(&shapes[std::size_t(i)]);
        PredictOptions o;
        o.samples = a["samples"];
        o.batch_size = batch;
        o.zero_noise_first = true;
        double max_diff = 0;
        // The network's GEMM work per shape, counted on one engine call (the same for libtorch:
        // the same network).
        const std::uint64_t f0 = blas::sgemm_flops();
        engine.predict(ptrs, o);
        const double gflop_per_shape = double(blas::sgemm_flops() - f0) / 1e9 / batch;
        for (const char* impl : {"libtorch", "engine"}) {
            const bool eng = std::string(impl) == "engine";
            if (!eng && !a["torch"]) continue;
            auto run = [&] { return eng ? engine.predict(ptrs, o) : torch_model.predict(ptrs, o); };
            run();  // warm-up
            const auto t0 = std::chrono::steady_clock::now();
            for (int it = 0; it < a["iters"]; ++it) run();
            const double s = seconds_since(t0);
            if (eng) {
                const auto x = torch_model.predict(ptrs, o), y = engine.predict(ptrs, o);
                for (std::size_t i = 0; i < x.size(); ++i)
                    max_diff = std::max<double>(
                        max_diff,
                        (x[i].final_poses(0) - y[i].final_poses(0)).cwiseAbs().maxCoeff());
            }
            nlohmann::json j = {{"impl", impl},
                                {"batch", batch},
                                {"samples", o.samples},
                                {"parts", a["parts"]},
                                {"points", c.points},
                                {"layers", c.layers},
                                {"d_model", c.d_model},
                                {"threads", a["threads"]},
                                {"ms_per_call", 1000.0 * s / a["iters"]},
                                {"shapes_per_s", batch * a["iters"] / s}};
            if (eng) j["max_abs_diff_vs_libtorch"] = max_diff;
            if (peak > 0 && gflop_per_shape > 0) {
                const double limit = peak / gflop_per_shape;
                j["gemm_gflop_per_shape"] = gflop_per_shape;
                j["limit_shapes_per_s"] = limit;
                j["pct_of_gemm_peak"] = 100.0 * (batch * a["iters"] / s) / limit;
            }
            std::printf("%s\n", j.dump().c_str());
            std::fflush(stdout);
        }
    }
    if (!tmp.empty()) fs::remove_all(tmp);
    return 0;
}
