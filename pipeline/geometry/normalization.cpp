// Object normalization (docs/geometry.md, "Object normalization").
#include "pipeline/geometry/normalization.h"

#include <tbb/parallel_for.h>

#include <exception>

#include "io/error.h"

namespace partasm::pipeline {

double object_scale(const std::vector<CanonicalFrame>& frames) {
    double scale = 0;
    for (const CanonicalFrame& f : frames) scale = std::max(scale, f.extents.maxCoeff());
    if (!(scale > 0) || !std::isfinite(scale))
        throw Error(ErrorKind::geometry, "object scale: no part has a non-zero extent");
    return scale;
}

std::vector<CanonicalFrame> fit_canonical_frames(const io::Scene& scene,
                                                 const CanonicalFrameOptions& options) {
    const std::size_t n = scene.parts.size();
    std::vector<CanonicalFrame> frames(n);
    std::vector<std::exception_ptr> errors(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        try {
            frames[i] = with_context("part '" + scene.parts[i].name + "'", [&] {
                return fit_canonical_frame(scene.parts[i].mesh, options);
            });
        } catch (...) {
            errors[i] = std::current_exception();
        }
    });
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    return frames;
}

double object_scale(const io::Scene& scene) { return object_scale(fit_canonical_frames(scene)); }

io::Scene normalize_scene(const io::Scene& scene, const std::vector<CanonicalFrame>& frames,
                          double scale) {
    PARTASM_ASSERT(frames.size() == scene.parts.size(), "normalize_scene: one frame per part");
    PARTASM_ASSERT(scale > 0, "normalize_scene: scale must be positive");
    io::Scene out = scene;
    for (std::size_t i = 0; i < out.parts.size(); ++i) {
        io::Part& part = out.parts[i];
        const CanonicalFrame& frame = frames[i];
        const Eigen::Matrix4d to_canonical = frame.local_to_canonical();
        const Eigen::Matrix3d r = to_canonical.topLeftCorner<3, 3>();
        const Eigen::Vector3d t = to_canonical.topRightCorner<3, 1>();
        for (Eigen::Index v = 0; v < part.mesh.positions.rows(); ++v)
            part.mesh.positions.row(v) =
                ((r * part.mesh.positions.row(v).cast<double>().transpose() + t) / scale)
                    .cast<float>()
                    .transpose();
        for (Eigen::Index v = 0; v < part.mesh.normals.rows(); ++v)
            part.mesh.normals.row(v) =
                (r * part.mesh.normals.row(v).cast<double>().transpose()).cast<float>().transpose();
        // canonical -> scene, then the whole scene shrinks by 1/scale: only translations change
        // for a rigid transform; a non-rigid node transform keeps its linear part.
        Eigen::Matrix4d pose = scene.parts[i].transform * frame.canonical_to_local;
        Eigen::Matrix4d scaled = pose;
        scaled.topRightCorner<3, 1>() /= scale;
        part.transform = scaled;
    }
    return out;
}

}  // namespace partasm::pipeline
