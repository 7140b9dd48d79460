// End-to-end assembly of a 20-part kit (docs/benchmarks.md "## Assembly").
//
//   assemble_bench --write-kit DIR    writes DIR/kit20.glb and DIR/kit20.poses.json (a 20-part
//                                     cabinet, 2,352 triangles per part, scrambled with seed 1) for
//                                     timing the partasm executable (bench/assemble_e2e.sh)
//   assemble_bench --write-dataset DIR  a one-shape dataset (the cabinet, 1000 points per part;
//                                     split train and val) to train a paper-size model for timing
//   assemble_bench [benchmark flags]  in-process: run_assembly with known poses, stage by stage
//                                     (import, frames, sampling, ..., refine, export; counters in
//                                     ms)
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cstring>
#include <filesystem>
#include <map>

#include "io/assembly_report.h"
#include "io/dataset.h"
#include "io/export.h"
#include "io/sha256.h"
#include "pipeline/assembly/assembly.h"
#include "pipeline/geometry/scramble.h"

namespace {

using namespace partasm;
namespace fs = std::filesystem;

// A box of the given size centred at the origin, each face a grid of `n` x `n` quads.
io::Mesh grid_box(const Eigen::Vector3f& size, int n) {
    io::Mesh m;
    std::vector<Eigen::Vector3f> pos, nrm;
    std::vector<Eigen::Vector3<std::uint32_t>> tri;
    for (int axis = 0; axis < 3; ++axis)
        for (int sign = -1; sign <= 1; sign += 2) {
            const int u = (axis + 1) % 3, w = (axis + 2) % 3;
            const auto base = std::uint32_t(pos.size());
            for (int i = 0; i <= n; ++i)
                for (int j = 0; j <= n; ++j) {
                    Eigen::Vector3f p;
                    p[axis] = 0.5f * sign * size[axis];
                    p[u] = size[u] * (float(i) / n - 0.5f);
                    p[w] = size[w] * (float(j) / n - 0.5f);
                    pos.push_back(p);
                    Eigen::Vector3f nn = Eigen::Vector3f::Zero();
                    nn[axis] = float(sign);
                    nrm.push_back(nn);
                }
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const std::uint32_t a = base + std::uint32_t(i * (n + 1) + j),
                                        b = a + std::uint32_t(n + 1), c = b + 1, d = a + 1;
                    if (sign > 0) {
                        tri.push_back({a, b, c});
                        tri.push_back({a, c, d});
                    } else {
                        tri.push_back({a, c, b});
                        tri.push_back({a, d, c});
                    }
                }
        }
    m.positions.resize(Eigen::Index(pos.size()), 3);
    m.normals.resize(Eigen::Index(pos.size()), 3);
    for (std::size_t k = 0; k < pos.size(); ++k) {
        m.positions.row(Eigen::Index(k)) = pos[k].transpose();
        m.normals.row(Eigen::Index(k)) = nrm[k].transpose();
    }
    m.triangles.resize(Eigen::Index(tri.size()), 3);
    for (std::size_t k = 0; k < tri.size(); ++k)
        m.triangles.row(Eigen::Index(k)) = tri[k].transpose();
    return m;
}

// A 20-part cabinet in metres, +Y up: 2 sides, top, bottom, back, 3 shelves, 4 doors, 4 legs,
// 4 handles. 2,352 triangles per part (14 x 14 quads per face).
io::Scene cabinet20() {
    io::Scene s;
    s.format = "bench";
    s.unit_scale = 1.0;
    s.materials = {io::Material{.name = "wood", .base_color = {0.6f, 0.45f, 0.3f, 1.0f}}};
    auto add = [&](const std::string& name, const Eigen::Vector3f& size,
                   const Eigen::Vector3d& at) {
        io::Part p;
        p.name = name;
        p.mesh = grid_box(size, 14);
        p.transform.topRightCorner<3, 1>() = at;
        p.set_material(0);
        s.parts.push_back(std::move(p));
    };
    const double w = 0.8, h = 1.2, d = 0.4, t = 0.02, lift = 0.1;
    add("side_l", {float(t), float(h), float(d)}, {-w / 2, lift + h / 2, 0});
    add("side_r", {float(t), float(h), float(d)}, {w / 2, lift + h / 2, 0});
    add("top", {float(w + t), float(t), float(d)}, {0, lift + h, 0});
    add("bottom", {float(w + t), float(t), float(d)}, {0, lift, 0});
    add("back", {float(w), float(h), float(t)}, {0, lift + h / 2, -d / 2});
    for (int i = 0; i < 3; ++i)
        add("shelf_" + std::to_string(i), {float(w - t), float(t), float(d - t)},
            {0, lift + h * (i + 1) / 4.0, 0});
    for (int i = 0; i < 4; ++i)
        add("door_" + std::to_string(i), {float(w / 2 - 0.01), float(h / 2 - 0.01), float(t)},
            {(i % 2 ? 1 : -1) * w / 4, lift + (i / 2 ? 0.75 : 0.25) * h, d / 2 + t / 2});
    for (int i = 0; i < 4; ++i)
        add("leg_" + std::to_string(i), {0.04f, float(lift), 0.04f},
            {(i % 2 ? 1 : -1) * (w / 2 - 0.03), lift / 2 - t / 2,
             (i / 2 ? 1 : -1) * (d / 2 - 0.03)});
    for (int i = 0; i < 4; ++i)
        add("handle_" + std::to_string(i), {0.015f, 0.12f, 0.02f},
            {(i % 2 ? 1 : -1) * 0.05, lift + (i / 2 ? 0.75 : 0.25) * h, d / 2 + t + 0.01});
    return s;
}

void write_kit(const fs::path& dir) {
    fs::create_directories(dir);
    const io::Scene scene = cabinet20();
    const auto s = pipeline::scramble_scene(scene, 1);
    io::export_scene(s.kit, (dir / "kit20.glb").string());
    io::AssemblyReport truth;
    truth.model = "truth";
    for (std::size_t i = 0; i < scene.parts.size(); ++i)
        truth.parts.push_back({scene.parts[i].name, s.kit_to_assembled[i], 0});
    io::write_assembly_report(truth, (dir / "kit20.poses.json").string());
}

void write_dataset(const fs::path& dir) {
    fs::create_directories(dir);
    write_kit(dir);
    const io::Scene scene = cabinet20();
    const auto s = pipeline::scramble_scene(scene, 1);
    pipeline::KnownPoseProvider truth =
        pipeline::load_known_poses((dir / "kit20.poses.json").string());
    pipeline::PreparedKit k = pipeline::prepare_kit(s.kit);
    k.record.poses = truth.predict(k, {}).front();
    std::vector<io::ShapeRecord> records{k.record, k.record};
    records[0].shape_id = "cabinet_train";
    records[0].split = "train";
    records[1].shape_id = "cabinet_val";
    records[1].split = "val";
    const std::string shard = io::shard_name(0, io::DatasetFormat::hdf5);
    io::write_hdf5_shard((dir / shard).string(), records, 0);
    io::Manifest m;
    io::ManifestShard sh;
    sh.index = 0;
    sh.name = shard;
    sh.files = {shard};
    sh.shape_count = records.size();
    sh.sha256 = io::sha256_files({(dir / shard).string()});
    m.shards.push_back(sh);
    for (std::size_t i = 0; i < records.size(); ++i) {
        io::ManifestShape e;
        e.id = records[i].shape_id;
        e.split = records[i].split;
        e.shard = 0;
        e.slot = i;
        e.part_count = records[i].part_count();
        m.shapes.push_back(e);
    }
    m.input_count = records.size();
    io::write_manifest((dir / "manifest.json").string(), m);
}

void BM_AssembleKit20(benchmark::State& state) {
    const fs::path dir = fs::temp_directory_path() / "partasm_assemble_bench";
    write_kit(dir);
    pipeline::KnownPoseProvider provider =
        pipeline::load_known_poses((dir / "kit20.poses.json").string());
    pipeline::AssembleJob job;
    job.kit = (dir / "kit20.glb").string();
    job.output = (dir / "out.glb").string();
    job.options.samples = int(state.range(0));
    if (state.range(1)) job.thumbnail = (dir / "out.png").string();
    // Third argument: assemble's default refinement steps (pipeline/assembly/refine.h), timed as
    // "refine".
    if (state.range(2))
        job.options.refine = pipeline::with_refine_steps("snap,symmetry");  // assemble's default
    std::map<std::string, double> sums;
    for (auto _ : state) {
        const auto r = pipeline::run_assembly(job, provider);
        for (const auto& [stage, ms] : r.timings_ms) sums[stage] += ms;
    }
    for (const auto& [stage, ms] : sums)
        state.counters[stage + "_ms"] = ms / double(state.iterations());
    fs::remove_all(dir);
}
BENCHMARK(BM_AssembleKit20)
    ->ArgNames({"samples", "thumbnail", "refine"})
    ->Args({1, 0, 0})
    ->Args({1, 1, 0})
    ->Args({10, 0, 0})
    ->Args({1, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::strcmp(argv[1], "--write-kit") == 0) {
        write_kit(argv[2]);
        return 0;
    }
    if (argc == 3 && std::strcmp(argv[1], "--write-dataset") == 0) {
        write_dataset(argv[2]);
        return 0;
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    return 0;
}
