// partasm render: PNG images of models, one view or a contact sheet (docs/rendering.md).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <sstream>

#include "cli/command.h"
#include "cli/import_options.h"
#include "io/error.h"
#include "io/image.h"
#include "io/import.h"
#include "pipeline/render/contact_sheet.h"
#include "pipeline/render/renderer.h"

namespace partasm::cli {

namespace {

struct RenderArgs {
    std::vector<std::string> inputs;
    std::string output;
    std::string views = "iso";
    std::string color = "part";
    std::string class_ids;
    std::string background = "white";
    std::string projection = "perspective";
    ImportFlags import;
    int size = 512;
    int width = 0, height = 0;
    int columns = 0;
    int egl_device = -1;
    bool outline = false;
    bool no_captions = false;
};

std::vector<int> parse_class_ids(const std::string& text) {
    std::vector<int> ids;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        try {
            std::size_t used = 0;
            ids.push_back(std::stoi(item, &used));
            if (used != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw Error(ErrorKind::usage, "--class-ids: '" + item + "' is not an integer");
        }
    }
    return ids;
}

int run_render(const RenderArgs& c) {
    pipeline::RenderOptions options;
    options.width = c.width > 0 ? c.width : c.size;
    options.height = c.height > 0 ? c.height : c.size;
    options.color = pipeline::parse_color_mode(c.color);
    options.background = pipeline::parse_background(c.background);
    options.projection = pipeline::parse_projection(c.projection);
    options.outline = c.outline;
    if (!c.class_ids.empty()) options.class_ids = parse_class_ids(c.class_ids);
    const std::vector<pipeline::View> views = pipeline::parse_views(c.views);
    const io::ImportOptions import = c.import.options();
    pipeline::ContactSheetOptions sheet;
    sheet.columns = c.columns;
    sheet.captions = !c.no_captions;
    sheet.background = options.background;

    pipeline::Renderer renderer(pipeline::EglOptions{c.egl_device});
    spdlog::debug("render: {}", renderer.description());
    io::Image image;
    std::vector<pipeline::SheetFailure> failures;
    if (c.inputs.size() == 1) {
        const io::Scene scene =
            with_context(c.inputs[0], [&] { return io::import_scene(c.inputs[0], import); });
        image = with_context(c.inputs[0], [&] {
            if (views.size() == 1) {
                options.view = views[0];
                return renderer.render(scene, options);
            }
            return pipeline::render_view_sheet(renderer, scene, views, options, sheet);
        });
    } else {
        image = pipeline::render_model_sheet(renderer, c.inputs, import, views, options, sheet,
                                             &failures);
    }
    io::write_png(image, c.output);
    spdlog::info("render: wrote {} ({}x{})", c.output, image.width, image.height);
    // A sheet of several files goes on past a failing one; the exit code still reports it.
    if (!failures.empty()) {
        std::fprintf(stderr, "partasm: render: %zu of %zu files failed (grey cells)\n",
                     failures.size(), c.inputs.size());
        return exit_code(failures.front().kind);
    }
    return 0;
}

}  // namespace

PARTASM_COMMAND(
    "render", "Render models to PNG: one view, or a contact sheet of views or of many models", 60,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto c = std::make_shared<RenderArgs>();
        app.add_option("files", c->inputs,
                       "Model files (any format import reads); several give a contact sheet "
                       "captioned with the file names")
            ->required();
        app.add_option("-o,--output", c->output, "Output PNG")->required();
        app.add_option("--views", c->views,
                       "Comma-separated views: iso, front, side, top; several give a contact sheet")
            ->capture_default_str();
        app.add_option("--color", c->color,
                       "Part colours: part (palette by part), class (by equivalence class), "
                       "material (the file's base colours and textures)")
            ->capture_default_str();
        app.add_option("--class-ids", c->class_ids,
                       "With --color class: comma-separated class id per part, in file order "
                       "(default: parts with the same label share a class)");
        app.add_option("--size", c->size, "Width and height of each view in pixels")
            ->capture_default_str()
            ->check(CLI::Range(1, 16384));
        app.add_option("--width", c->width, "Width of each view (overrides --size)")
            ->check(CLI::Range(1, 16384));
        app.add_option("--height", c->height, "Height of each view (overrides --size)")
            ->check(CLI::Range(1, 16384));
        app.add_option("--background", c->background, "white or transparent")
            ->capture_default_str();
        app.add_option("--projection", c->projection, "perspective or orthographic")
            ->capture_default_str();
        app.add_flag("--outline", c->outline, "Dark outlines on silhouettes and part boundaries");
        app.add_option("--columns", c->columns, "Contact sheet cells per row; 0 = automatic")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_flag("--no-captions", c->no_captions, "Contact sheet without captions");
        add_import_flags(app, c->import);
        app.add_option("--egl-device", c->egl_device,
                       "EGL device index (eglQueryDevicesEXT); -1 = automatic: a GPU if there is "
                       "one, else Mesa's surfaceless llvmpipe")
            ->capture_default_str();
        return [c] { return run_render(*c); };
    });

}  // namespace partasm::cli
