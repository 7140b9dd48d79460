// Ray-based surface sampling (docs/geometry.md, "Surface sampling").
//
// Cauchy-Crofton: for isotropic random lines, the expected number of intersections with a
// surface patch is proportional to its area, so the intersection points of lines that meet the
// part's bounding box are uniform over the surface. Such a line is drawn as a uniform point of
// the box surface and a cosine-weighted inward direction (LineCaster::cast_block).
#include "pipeline/geometry/surface_sampling.h"

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <numbers>

#include "io/error.h"
#include "pipeline/geometry/farthest_point_sampling.h"
#include "pipeline/random.h"

namespace partasm::pipeline {

namespace {

constexpr int kLinesPerBlock = 256;
// Lines are cast in waves of blocks until enough hits are gathered. The first wave has
// kFirstWave blocks; each later one is sized from the hits per line seen so far (plus 10%), at
// most kMaxWave blocks, so a part gets little more than the candidates it needs. Wave sizes
// depend only on hit counts, never on the thread count.
constexpr int kFirstWave = 4;
constexpr int kMaxWave = 64;

// ---- Embree RAII -------------------------------------------------------------------------------

[[noreturn]] void throw_embree(RTCDevice device, const char* what) {
    const RTCError code = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
    throw Error(ErrorKind::geometry, std::string("embree: ") + what + " failed (error " +
                                         std::to_string(int(code)) + ")");
}

class EmbreeDevice {
public:
    EmbreeDevice() : device_(rtcNewDevice("verbose=0")) {
        if (!device_) throw_embree(nullptr, "rtcNewDevice");
    }
    ~EmbreeDevice() { rtcReleaseDevice(device_); }
    EmbreeDevice(const EmbreeDevice&) = delete;
    EmbreeDevice& operator=(const EmbreeDevice&) = delete;
    RTCDevice get() const { return device_; }

private:
    RTCDevice device_;
};

// One device for the process: creating one per part costs more than sampling a small part.
RTCDevice shared_device() {
    static EmbreeDevice device;
    return device.get();
}

class EmbreeScene {
public:
    explicit EmbreeScene(RTCDevice device) : device_(device), scene_(rtcNewScene(device)) {
        if (!scene_) throw_embree(device_, "rtcNewScene");
    }
    ~EmbreeScene() { rtcReleaseScene(scene_); }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;
    RTCScene get() const { return scene_; }
    RTCDevice device() const { return device_; }

private:
    RTCDevice device_;
    RTCScene scene_;
};

// ---- geometry helpers --------------------------------------------------------------------------

struct Triangle {
    Eigen::Vector3d a, b, c;
};

Triangle triangle(const io::Mesh& mesh, Eigen::Index f) {
    const auto t = mesh.triangles.row(f);
    return {mesh.positions.row(t(0)).cast<double>().transpose(),
            mesh.positions.row(t(1)).cast<double>().transpose(),
            mesh.positions.row(t(2)).cast<double>().transpose()};
}

Eigen::Vector3d winding_normal(const Triangle& t) {
    const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
    const double len = n.norm();
    return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
}

void check_mesh(const io::Mesh& mesh) {
    const auto v = static_cast<std::uint32_t>(mesh.positions.rows());
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f)
        for (int k = 0; k < 3; ++k)
            if (mesh.triangles(f, k) >= v)
                throw Error(ErrorKind::format,
                            "triangle " + std::to_string(f) + " refers to vertex " +
                                std::to_string(mesh.triangles(f, k)) + " of " + std::to_string(v));
}

// Cumulative triangle areas (double), for area-weighted sampling and the zero-area check.
std::vector<double> cumulative_areas(const io::Mesh& mesh) {
    std::vector<double> cum(static_cast<std::size_t>(mesh.triangles.rows()));
    double total = 0;
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f) {
        const Triangle t = triangle(mesh, f);
        total += 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
        cum[static_cast<std::size_t>(f)] = total;
    }
    return cum;
}

struct Sample {
    Eigen::Vector3d point;
    Eigen::Vector3d normal;
};

struct RayHit {
    double t;
    unsigned prim;
    float u, v;
};

// Context handed through Embree to the filter that records every intersection along a ray.
struct CollectContext {
    RTCIntersectContext context;
    std::vector<RayHit>* hits;
};

void collect_all_hits(const RTCFilterFunctionNArguments* args) {
    auto* ctx = reinterpret_cast<CollectContext*>(args->context);
    for (unsigned k = 0; k < args->N; ++k) {
        if (args->valid[k] != -1) continue;
        const float t = RTCRayN_tfar(args->ray, args->N, k);
        ctx->hits->push_back({t, RTCHitN_primID(args->hit, args->N, k),
                              RTCHitN_u(args->hit, args->N, k), RTCHitN_v(args->hit, args->N, k)});
        args->valid[k] = 0;  // reject, so that traversal goes on to the next intersection
    }
}

// The surface of one part, ready for line casting. Vertices are moved to the bounding-sphere
// centre before they become floats, so precision does not depend on where the part sits.
class LineCaster {
public:
    LineCaster(const io::Mesh& mesh) : mesh_(mesh), scene_(shared_device()) {
        io::Bounds box;
        for (Eigen::Index i = 0; i < mesh.positions.rows(); ++i)
            box.extend(mesh.positions.row(i).cast<double>().transpose());
        center_ = box.center();
        radius_ = std::max(0.5 * box.size().norm(), 1e-30);
        half_ = 0.5 * box.size();
        // Face pair areas (x, y, z faces), cumulative, for picking the face a line enters by.
        const double ax = half_.y() * half_.z(), ay = half_.x() * half_.z(),
                     az = half_.x() * half_.y();
        face_cum_ = {ax, ax + ay, ax + ay + az};

        RTCDevice device = scene_.device();
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (!geom) throw_embree(device, "rtcNewGeometry");
        auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
            static_cast<std::size_t>(mesh.positions.rows())));
        auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
            static_cast<std::size_t>(mesh.triangles.rows())));
        if (!vertices || !indices) {
            rtcReleaseGeometry(geom);
            throw_embree(device, "rtcSetNewGeometryBuffer");
        }
        for (Eigen::Index i = 0; i < mesh.positions.rows(); ++i)
            for (int k = 0; k < 3; ++k)
                vertices[3 * i + k] = static_cast<float>(mesh.positions(i, k) - center_[k]);
        for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f)
            for (int k = 0; k < 3; ++k) indices[3 * f + k] = mesh.triangles(f, k);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(scene_.get(), geom);
        rtcReleaseGeometry(geom);
        rtcSetSceneFlags(scene_.get(), RTCSceneFlags(RTC_SCENE_FLAG_ROBUST |
                                                     RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION));
        rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_MEDIUM);
        rtcCommitScene(scene_.get());
        if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throw_embree(device, "rtcCommitScene");
    }

    // Casts block `block` of lines and appends its samples (deterministic for seed and block).
    void cast_block(std::uint64_t seed, std::uint64_t block, SampleMode mode,
                    std::vector<Sample>& out) const {
        Random rng(seed, block);
        std::vector<RayHit> hits;
        const double r = radius_;
        const double span = 2.0 * r * 1.001;
        for (int line = 0; line < kLinesPerBlock; ++line) {
            // An isotropic line conditioned on meeting the part's bounding box B: its entry
            // point is uniform over the surface of B and its direction cosine-weighted about
            // the inward normal there (the invariant line measure is |cos| dA dw). Every line
            // that meets the part meets B, so hits stay uniform over the part's surface, and
            // far fewer lines miss than with a bounding sphere (thin parts: legs, rods).
            const double f = rng.uniform() * face_cum_[2];
            const int axis = f < face_cum_[0] ? 0 : f < face_cum_[1] ? 1 : 2;
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            const double side = rng.uniform() < 0.5 ? -1.0 : 1.0;
            Eigen::Vector3d x;
            x[axis] = side * half_[axis];
            x[a1] = half_[a1] * rng.uniform(-1.0, 1.0);
            x[a2] = half_[a2] * rng.uniform(-1.0, 1.0);
            // Malley: a uniform point of the unit disk lifted to the hemisphere.
            const double rho2 = rng.uniform();
            const double theta = rng.uniform(0.0, 2.0 * std::numbers::pi);
            const double rho = std::sqrt(rho2);
            Eigen::Vector3d d;
            d[axis] = -side * std::sqrt(std::max(0.0, 1.0 - rho2));
            d[a1] = rho * std::cos(theta);
            d[a2] = rho * std::sin(theta);
            // The line's point closest to the centre lies inside the bounding sphere (radius r),
            // so the segment [origin, origin + span d] covers the line's whole chord of B.
            const Eigen::Vector3d p = x - d * x.dot(d);
            const Eigen::Vector3d origin = p - d * (0.5 * span);

            if (mode == SampleMode::outer) {
                RayHit first{}, last{};
                const bool hit_first = nearest(origin, d, span, first);
                if (!hit_first) continue;
                const bool hit_last = nearest(origin + d * span, -d, span, last);
                out.push_back(make_sample(first, d, /*outward=*/true));
                // A line that meets the surface once (an open sheet) reports that point twice.
                if (hit_last && std::abs((span - last.t) - first.t) > 1e-6 * r)
                    out.push_back(make_sample(last, -d, /*outward=*/true));
            } else {
                hits.clear();
                all_hits(origin, d, span, hits);
                std::sort(hits.begin(), hits.end(), [](const RayHit& a, const RayHit& b) {
                    return a.t < b.t || (a.t == b.t && a.prim < b.prim);
                });
                double last_t = -1e300;
                for (const RayHit& h : hits) {
                    // Robust traversal reports a hit on a shared edge for both triangles.
                    if (h.t - last_t <= 1e-6 * r) continue;
                    last_t = h.t;
                    out.push_back(make_sample(h, d, /*outward=*/false));
                }
            }
        }
    }

private:
    static RTCRayHit make_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                              double tfar) {
        RTCRayHit rh{};
        rh.ray.org_x = float(origin.x());
        rh.ray.org_y = float(origin.y());
        rh.ray.org_z = float(origin.z());
        rh.ray.dir_x = float(dir.x());
        rh.ray.dir_y = float(dir.y());
        rh.ray.dir_z = float(dir.z());
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = float(tfar);
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        return rh;
    }

    bool nearest(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tfar,
                 RayHit& hit) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh = make_ray(origin, dir, tfar);
        rtcIntersect1(scene_.get(), &context, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
        hit = {rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v};
        return true;
    }

    void all_hits(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tfar,
                  std::vector<RayHit>& hits) const {
        CollectContext ctx;
        rtcInitIntersectContext(&ctx.context);
        ctx.context.filter = collect_all_hits;
        ctx.hits = &hits;
        RTCRayHit rh = make_ray(origin, dir, tfar);
        rtcIntersect1(scene_.get(), &ctx.context, &rh);
    }

    // The hit point from barycentrics on the double-precision triangle (exactly on the surface).
    Sample make_sample(const RayHit& h, const Eigen::Vector3d& dir, bool outward) const {
        const Triangle t = triangle(mesh_, static_cast<Eigen::Index>(h.prim));
        const double u = std::clamp(double(h.u), 0.0, 1.0);
        const double v = std::clamp(double(h.v), 0.0, 1.0 - u);
        Sample s{(1.0 - u - v) * t.a + u * t.b + v * t.c, winding_normal(t)};
        if (outward && s.normal.dot(dir) > 0) s.normal = -s.normal;
        return s;
    }

    const io::Mesh& mesh_;
    EmbreeScene scene_;
    Eigen::Vector3d center_;
    double radius_ = 1;
    Eigen::Vector3d half_ = Eigen::Vector3d::Zero();  // half extents of the bounding box
    std::array<double, 3> face_cum_{};
};

std::vector<Sample> area_weighted(const io::Mesh& mesh, const std::vector<double>& cum, int count,
                                  std::uint64_t seed) {
    Random rng(seed, 0xFA11BAC4ull);
    std::vector<Sample> out;
    out.reserve(static_cast<std::size_t>(count));
    const double total = cum.back();
    for (int k = 0; k < count; ++k) {
        const double x = rng.uniform() * total;
        auto it = std::upper_bound(cum.begin(), cum.end(), x);
        if (it == cum.end()) --it;
        const Triangle t = triangle(mesh, it - cum.begin());
        double a = rng.uniform(), b = rng.uniform();
        if (a + b > 1.0) {
            a = 1.0 - a;
            b = 1.0 - b;
        }
        out.push_back({t.a + a * (t.b - t.a) + b * (t.c - t.a), winding_normal(t)});
    }
    return out;
}

PartSamples to_part_samples(const std::vector<Sample>& samples, const std::vector<int>& rows) {
    PartSamples ps;
    ps.points.resize(static_cast<Eigen::Index>(rows.size()), 3);
    ps.normals.resize(static_cast<Eigen::Index>(rows.size()), 3);
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const Sample& s = samples[static_cast<std::size_t>(rows[k])];
        ps.points.row(Eigen::Index(k)) = s.point.cast<float>().transpose();
        ps.normals.row(Eigen::Index(k)) = s.normal.cast<float>().transpose();
    }
    return ps;
}

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<Sample> cast_lines(const io::Mesh& mesh, const SampleOptions& options,
                               std::size_t target, SampleTimings& timings) {
    const auto t0 = Clock::now();
    const LineCaster caster(mesh);
    timings.bvh_build_s = seconds_since(t0);
    const auto t1 = Clock::now();
    const int max_blocks = std::max(1, options.max_lines / kLinesPerBlock);
    std::vector<Sample> samples;
    int wave = kFirstWave;
    for (int first = 0; first < max_blocks && samples.size() < target; first += wave) {
        if (first > 0) {
            // Blocks for the remaining hits at the rate so far; twice the last wave without hits.
            const double per_block = double(samples.size()) / double(first);
            const double remaining = double(target - samples.size());
            wave = per_block > 0 ? int(std::ceil(1.1 * remaining / per_block)) : 2 * wave;
            wave = std::clamp(wave, 1, kMaxWave);
        }
        const int count = std::min(wave, max_blocks - first);
        std::vector<std::vector<Sample>> blocks(static_cast<std::size_t>(count));
        tbb::parallel_for(0, count, [&](int b) {
            blocks[std::size_t(b)].reserve(2 * kLinesPerBlock);
            caster.cast_block(options.seed, std::uint64_t(first + b), options.mode,
                              blocks[std::size_t(b)]);
        });
        for (const auto& block : blocks) samples.insert(samples.end(), block.begin(), block.end());
    }
    if (samples.size() > target) samples.resize(target);
    timings.rays_s = seconds_since(t1);
    return samples;
}

void check_options(const SampleOptions& options) {
    if (options.points < 1)
        throw Error(ErrorKind::usage,
                    "sampling: points must be >= 1, got " + std::to_string(options.points));
    if (options.oversampling < 1)
        throw Error(ErrorKind::usage, "sampling: oversampling must be >= 1, got " +
                                          std::to_string(options.oversampling));
}

}  // namespace

SampleMode parse_sample_mode(const std::string& text) {
    if (text == "all") return SampleMode::all;
    if (text == "outer") return SampleMode::outer;
    throw Error(ErrorKind::usage, "unknown sample mode '" + text + "' (expected outer or all)");
}

const char* to_string(SampleMode mode) { return mode == SampleMode::all ? "all" : "outer"; }

std::uint64_t part_seed(std::uint64_t seed, std::size_t index) {
    return mix64(mix64(seed) + 0x632BE59BD9B4E019ull * (std::uint64_t(index) + 1));
}

PartSamples sample_triangles_uniform(const io::Mesh& mesh, int count, std::uint64_t seed) {
    check_mesh(mesh);
    const std::vector<double> cum = cumulative_areas(mesh);
    if (cum.empty() || !(cum.back() > 0)) throw Error(ErrorKind::geometry, "zero surface area");
    const std::vector<Sample> samples = area_weighted(mesh, cum, count, seed);
    std::vector<int> rows(samples.size());
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = int(k);
    PartSamples ps = to_part_samples(samples, rows);
    ps.used_fallback = true;
    return ps;
}

PartSamples sample_part(const io::Part& part, const SampleOptions& options) {
    check_options(options);
    return with_context("part '" + part.name + "'", [&] {
        const io::Mesh& mesh = part.mesh;
        check_mesh(mesh);
        const std::vector<double> cum = cumulative_areas(mesh);
        if (cum.empty() || !(cum.back() > 0)) throw Error(ErrorKind::geometry, "zero surface area");

        const std::size_t n = static_cast<std::size_t>(options.points);
        const std::size_t target = n * static_cast<std::size_t>(options.oversampling);
        SampleTimings timings;
        std::vector<Sample> candidates = cast_lines(mesh, options, target, timings);
        bool fallback = false;
        if (candidates.size() < n) {
            spdlog::debug("part '{}': {} ray hits for {} points, sampling by triangle area",
                          part.name, candidates.size(), n);
            const auto t = Clock::now();
            candidates = area_weighted(mesh, cum, int(target), options.seed);
            timings.rays_s += seconds_since(t);
            fallback = true;
        }
        timings.candidates = candidates.size();

        const auto t_fps = Clock::now();
        std::vector<int> rows;
        if (options.farthest_point) {
            io::MatrixX3f pts(static_cast<Eigen::Index>(candidates.size()), 3);
            for (std::size_t k = 0; k < candidates.size(); ++k)
                pts.row(Eigen::Index(k)) = candidates[k].point.cast<float>().transpose();
            rows = farthest_point_sampling(pts, options.points);
        } else {
            rows.resize(n);
            for (std::size_t k = 0; k < n; ++k) rows[k] = int(k);
        }
        PartSamples ps = to_part_samples(candidates, rows);
        timings.fps_s = seconds_since(t_fps);
        ps.used_fallback = fallback;
        ps.timings = timings;
        return ps;
    });
}

std::vector<PartSamples> sample_parts(const io::Scene& scene, const SampleOptions& options) {
    check_options(options);
    const std::size_t count = scene.parts.size();
    std::vector<PartSamples> out(count);
    std::vector<std::exception_ptr> errors(count);
    tbb::parallel_for(std::size_t(0), count, [&](std::size_t i) {
        try {
            SampleOptions part_options = options;
            part_options.seed = part_seed(options.seed, i);
            out[i] = sample_part(scene.parts[i], part_options);
        } catch (...) {
            errors[i] = std::current_exception();
        }
    });
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    return out;
}

}  // namespace partasm::pipeline
