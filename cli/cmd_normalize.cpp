// partasm normalize FILE -o OUT [--report frames.json]: every part's mesh moved into its canonical
// frame, the object scaled to normalized units, with frames, equivalence classes and contacts.
#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "cli/geometry_json.h"
#include "cli/import_options.h"
#include "io/atomic_file.h"
#include "io/export.h"
#include "io/error.h"
#include "io/import.h"
#include "pipeline/geometry/contacts.h"
#include "pipeline/geometry/equivalence.h"
#include "pipeline/geometry/normalization.h"

namespace partasm::cli {
namespace {

struct NormalizeArgs {
    std::string file, out, report;
    bool at_origin = false;
    double equivalence_threshold = pipeline::EquivalenceOptions{}.threshold;
    double contact_threshold = pipeline::ContactOptions{}.squared_distance_threshold;
    ImportFlags import;
};

PARTASM_COMMAND(
    "normalize", "Move every part into its canonical frame, in normalized units", 31,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto args = std::make_shared<NormalizeArgs>();
        add_scene_in_out_args(app, args->file, args->out);
        app.add_option("--report", args->report,
                       "JSON with the scale, each part's frame, pose, extents and equivalence "
                       "class, and the contacts ('-': standard output)");
        app.add_flag("--at-origin", args->at_origin,
                     "Give every part the identity transform (parts overlap at the origin) "
                     "instead of its canonical -> scene pose");
        app.add_option("--equivalence-threshold", args->equivalence_threshold,
                       "Relative extent difference below which parts are equivalent")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--contact-threshold", args->contact_threshold,
                       "Squared distance (normalized units) below which parts touch")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        add_import_flags(app, args->import);
        return [args] {
            io::export_format_for(args->out);
            const io::Scene scene = io::import_scene(args->file, args->import.options());
            const auto frames =
                with_context(scene.source, [&] { return pipeline::fit_canonical_frames(scene); });
            const double scale =
                with_context(scene.source, [&] { return pipeline::object_scale(frames); });
            io::Scene out = pipeline::normalize_scene(scene, frames, scale);
            std::vector<Eigen::Matrix4d> poses;
            for (io::Part& p : out.parts) {
                poses.push_back(p.transform);
                if (args->at_origin) p.transform = Eigen::Matrix4d::Identity();
            }
            io::export_scene(out, args->out);

            if (!args->report.empty()) {
                std::vector<Eigen::Vector3d> extents;
                for (const auto& f : frames) extents.push_back(f.extents);
                pipeline::EquivalenceOptions eo;
                eo.threshold = args->equivalence_threshold;
                const std::vector<int> classes = pipeline::find_equivalence_classes(extents, eo);
                pipeline::ContactOptions co;
                co.squared_distance_threshold = args->contact_threshold;
                const auto contacts = with_context(scene.source, [&] {
                    return pipeline::find_contacts(scene, frames, scale, co);
                });
                nlohmann::ordered_json j;
                j["source"] = scene.source;
                j["scale"] = scale;
                j["units"] =
                    "normalised: file units / scale, except canonical_to_local (file units)";
                j["parts"] = nlohmann::ordered_json::array();
                for (std::size_t i = 0; i < scene.parts.size(); ++i)
                    j["parts"].push_back(nlohmann::ordered_json{
                        {"name", scene.parts[i].name},
                        {"canonical_to_local", matrix_json(frames[i].canonical_to_local)},
                        {"canonical_to_scene", matrix_json(poses[i])},
                        {"pose", pose_json(poses[i])},
                        {"extents", vector_json(frames[i].extents / scale)},
                        {"equivalence_class", classes[i]}});
                j["contacts"] = nlohmann::ordered_json::array();
                for (const auto& c : contacts)
                    j["contacts"].push_back(
                        nlohmann::ordered_json{{"i", c.i},
                                               {"j", c.j},
                                               {"point_i", vector_json(c.point_i)},
                                               {"squared_distance", c.squared_distance}});
                io::write_text_output(args->report, j.dump(2) + "\n");
            }
            spdlog::info("wrote {} ({} parts, scale {:.6g})", args->out, out.parts.size(), scale);
            return 0;
        };
    });

}  // namespace
}  // namespace partasm::cli
