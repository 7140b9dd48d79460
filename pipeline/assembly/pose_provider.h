// Where assembly poses come from: the interface `partasm assemble` asks for poses, and the
// provider that returns known poses (a previous assembly report or a `partasm scramble`
// report). The network implements the same interface in model/ (docs/assembly.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "io/assembly_report.h"
#include "io/shape_record.h"
#include "pipeline/assembly/kit.h"

namespace partasm::pipeline {

/// What the assembler asks a provider for.
struct PoseRequest {
    /// Number of candidate assemblies (noise samples), >= 1.
    int samples = 1;
    /// Seed of the noise; candidate k uses a stream derived from (seed, k). Sample 0 of a
    /// provider with noise is the zero-noise prediction when `zero_noise_first` is set.
    std::uint64_t seed = 0;
    bool zero_noise_first = true;
    /// Indices of parts that stay where they are in the kit (in-process assembly, paper III-A
    /// "Decoder"); empty: assemble everything. Only providers with supports_fixed().
    std::vector<int> fixed;
};

class PoseProvider {
public:
    virtual ~PoseProvider() = default;

    /// Goes to the report's "model" field (the model path, "poses:<file>").
    virtual std::string name() const = 0;
    /// Largest kit it assembles (parts); 0: no limit.
    virtual std::size_t max_parts() const { return 0; }
    /// Points per part it reads from the kit record (the network's input size); 0: any (then
    /// AssembleOptions::kit.points is used).
    virtual int points() const { return 0; }
    /// Whether it can keep `PoseRequest::fixed` parts in place and pose the others around them.
    virtual bool supports_fixed() const { return false; }

    /// request.samples candidate pose sets, each P x 7 (io::PoseMatrix rows: canonical ->
    /// normalized assembled space, +Y up). With `fixed` parts the space is the kit's normalized
    /// space (x_norm = (x_kit - record.centre) / record.scale) and the fixed parts' rows are their
    /// kit poses. Throws Error(model) when inference fails, Error(input) for a kit it cannot
    /// take.
    virtual std::vector<io::PoseMatrix> predict(const PreparedKit& kit,
                                                const PoseRequest& request) = 0;
    /// predict(), and where each candidate came from where the provider knows it (a template
    /// library: the template it copied, one per candidate); `sources` is left empty otherwise.
    /// What assemble_kit calls, so that the report can name the template.
    virtual std::vector<io::PoseMatrix> predict_with_sources(
        const PreparedKit& kit, const PoseRequest& request,
        std::vector<io::TemplateSource>& sources) {
        sources.clear();
        return predict(kit, request);
    }
};

/// Known kit -> assembled transforms by part name: every sample is the same assembly.
class KnownPoseProvider : public PoseProvider {
public:
    /// kit_to_assembled: part name -> 4x4 rigid, kit scene frame -> assembled frame, file units.
    KnownPoseProvider(std::string name, std::map<std::string, Eigen::Matrix4d> kit_to_assembled);

    std::string name() const override { return name_; }
    /// Poses in normalized space centred on known_assembly_centre (so that Placement::centre
    /// reproduces the known assembly shifted by that centre). Throws Error(input) naming a kit
    /// part that has no transform.
    std::vector<io::PoseMatrix> predict(const PreparedKit& kit,
                                        const PoseRequest& request) override;

    /// The centre predict() uses: the centre of the box around the kit parts' boxes moved by
    /// their known transforms (file units, assembled frame).
    Eigen::Vector3d known_assembly_centre(const PreparedKit& kit) const;

private:
    const Eigen::Matrix4d& transform_of(const std::string& part) const;
    std::string name_;
    std::map<std::string, Eigen::Matrix4d> transforms_;
};

/// Reads known transforms from a `partasm assemble --report` file (schema partasm.assembly/1,
/// parts[].matrix) or a `partasm scramble --report` file (parts[].kit_to_assembled). The
/// provider's name is "poses:<file name>". Throws Error(input) when unreadable, Error(format)
/// when it is neither.
KnownPoseProvider load_known_poses(const std::string& path);

}  // namespace partasm::pipeline
