// A trained network as the assembler's pose provider (pipeline/assembly/pose_provider.h), written
// once for both implementations of Predictor: EnginePoseProvider (torch-free, `partasm assemble`)
// and ModelPoseProvider (libtorch, `partasm-torch assemble`) only say which one they load, so the
// two executables cannot drift apart (docs/assembly.md).
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "model/engine/predictor.h"
#include "pipeline/assembly/pose_provider.h"

namespace partasm::model {

class PredictorPoseProvider : public pipeline::PoseProvider {
public:
    /// `name` goes to the report's "model" field. `base` carries the device and batch settings
    /// (samples, seed and zero noise come from each request). With `serialise`, predict calls run
    /// one at a time (for implementations that parallelise inside each call).
    PredictorPoseProvider(std::shared_ptr<const Predictor> predictor, std::string name,
                          PredictOptions base, bool serialise);

    std::string name() const override { return name_; }
    std::size_t max_parts() const override;
    int points() const override;
    /// True for models with an in-process decoder (Predictor::has_inprocess_decoder).
    bool supports_fixed() const override;

    /// The request's candidates for one kit: K samples of final poses (P x 7). Sample 0 is the
    /// zero-noise prediction when request.zero_noise_first; with fixed parts the decoder places
    /// the others around their kit poses (Predictor::predict_inprocess). Thread-safe.
    std::vector<io::PoseMatrix> predict(const pipeline::PreparedKit& kit,
                                        const pipeline::PoseRequest& request) override;
    /// The same, with the template of each candidate when the predictor is a template library
    /// (ShapePrediction::sources; none in-process, with fixed parts).
    std::vector<io::PoseMatrix> predict_with_sources(
        const pipeline::PreparedKit& kit, const pipeline::PoseRequest& request,
        std::vector<io::TemplateSource>& sources) override;

protected:
    const Predictor& predictor() const { return *predictor_; }

private:
    std::shared_ptr<const Predictor> predictor_;
    std::string name_;
    PredictOptions base_;
    std::unique_ptr<std::mutex> mutex_;  // set when serialised
};

}  // namespace partasm::model
