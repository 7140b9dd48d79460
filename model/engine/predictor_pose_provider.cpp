// One pose provider for both Predictor implementations: a kit's candidates from predict or
// predict_inprocess.
#include "model/engine/predictor_pose_provider.h"

#include "pipeline/assembly/kit.h"

namespace partasm::model {

PredictorPoseProvider::PredictorPoseProvider(std::shared_ptr<const Predictor> predictor,
                                             std::string name, PredictOptions base, bool serialise)
    : predictor_(std::move(predictor)),
      name_(std::move(name)),
      base_(std::move(base)),
      mutex_(serialise ? std::make_unique<std::mutex>() : nullptr) {}

std::size_t PredictorPoseProvider::max_parts() const {
    return std::size_t(predictor_->config().max_parts);
}

int PredictorPoseProvider::points() const { return predictor_->config().points; }

bool PredictorPoseProvider::supports_fixed() const { return predictor_->has_inprocess_decoder(); }

std::vector<io::PoseMatrix> PredictorPoseProvider::predict(const pipeline::PreparedKit& kit,
                                                           const pipeline::PoseRequest& request) {
    std::vector<io::TemplateSource> unused;
    return predict_with_sources(kit, request, unused);
}

std::vector<io::PoseMatrix> PredictorPoseProvider::predict_with_sources(
    const pipeline::PreparedKit& kit, const pipeline::PoseRequest& request,
    std::vector<io::TemplateSource>& sources) {
    sources.clear();
    PredictOptions o = base_;
    o.samples = request.samples;
    o.seed = request.seed;
    o.zero_noise_first = request.zero_noise_first;
    // A kit that says what it is (AssembleOptions::category, the only source of a prepared kit's
    // category) draws its category's templates where the library holds it.
    if (!kit.record.category.empty()) o.own_category = true;
    // The kit's real size, for a template library: its file's units where the file says them
    // (a centimetre FBX), else metres, as glTF's are.
    o.metres_per_unit = kit.unit_scale > 0 ? kit.unit_scale : 1.0;
    o.batch_size = 1;
    const std::vector<const io::ShapeRecord*> shapes{&kit.record};
    std::unique_lock<std::mutex> lock;
    if (mutex_) lock = std::unique_lock<std::mutex>(*mutex_);
    if (!request.fixed.empty()) {
        std::vector<bool> placed(kit.part_count(), false);
        for (int i : request.fixed) placed.at(std::size_t(i)) = true;
        return predictor_->predict_inprocess(shapes, {placed}, o).at(0);
    }
    const std::vector<ShapePrediction> p = predictor_->predict(shapes, o);
    std::vector<io::PoseMatrix> out;
    for (std::size_t s = 0; s < p.at(0).poses.size(); ++s) out.push_back(p[0].final_poses(s));
    sources = p[0].sources;  // assemble_kit drops a list that does not match the candidates
    return out;
}

}  // namespace partasm::model
