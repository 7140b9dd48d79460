// INTERNAL to model/: what a pose provider asks of a network for one prepared kit, written once
// for both networks (InferenceEngine and AssemblyModel: the same predict / predict_inprocess
// interface), so that `partasm assemble` and `partasm-torch assemble` cannot drift apart.
#pragma once

#include <vector>

#include "io/shape_record.h"
#include "model/prediction.h"
#include "pipeline/assembly_kit.h"
#include "pipeline/pose_provider.h"

namespace partasm::model {

/// The request's candidates for one kit: K samples of final poses (P x 7), with the fixed parts
/// kept through the in-process decoder when the request names any. `o` carries the device and
/// batch settings; samples, seed and zero-noise come from the request.
template <class Network>
std::vector<io::PoseMatrix> predict_kit(const Network& net, const pipeline::PreparedKit& kit,
                                        const pipeline::PoseRequest& request, PredictOptions o) {
    o.samples = request.samples;
    o.seed = request.seed;
    o.zero_noise_first = request.zero_noise_first;
    o.batch_size = 1;
    const std::vector<const io::ShapeRecord*> shapes{&kit.record};
    if (!request.fixed.empty()) {
        std::vector<bool> placed(kit.part_count(), false);
        for (int i : request.fixed) placed.at(std::size_t(i)) = true;
        return net.predict_inprocess(shapes, {placed}, o).at(0);
    }
    const std::vector<ShapePrediction> p = net.predict(shapes, o);
    std::vector<io::PoseMatrix> out;
    for (std::size_t s = 0; s < p.at(0).poses.size(); ++s) out.push_back(p[0].final_poses(s));
    return out;
}

}  // namespace partasm::model
