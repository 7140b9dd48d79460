// The GL side of pipeline/render/renderer.h: shaders, framebuffers, drawing and read-back.
//
// Drawing: one pass into a 4x MSAA framebuffer (RGBA8 + 24-bit depth), resolved by a blit
// into a single-sample one and read back. Lighting is computed in linear RGB and encoded to
// sRGB in the shader. Outlines come from a second, single-sample pass that writes part ids and
// linear depth, turned into edges on the CPU (deterministic and cheap at thumbnail sizes).
#include "pipeline/render/renderer.h"

#include <GLES3/gl3.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <utility>

#include "io/error.h"
#include "io/image.h"

namespace partasm::pipeline {

namespace {

// ---- RAII for GL object names -------------------------------------------------------------

template <void (*Delete)(GLuint)>
class GlName {
public:
    GlName() = default;
    explicit GlName(GLuint name) : name_(name) {}
    ~GlName() { reset(); }
    GlName(GlName&& o) noexcept : name_(std::exchange(o.name_, 0)) {}
    GlName& operator=(GlName&& o) noexcept {
        if (this != &o) {
            reset();
            name_ = std::exchange(o.name_, 0);
        }
        return *this;
    }
    GlName(const GlName&) = delete;
    GlName& operator=(const GlName&) = delete;
    GLuint get() const { return name_; }
    void reset() {
        if (name_) Delete(name_);
        name_ = 0;
    }

private:
    GLuint name_ = 0;
};

void delete_buffer(GLuint n) { glDeleteBuffers(1, &n); }
void delete_vertex_array(GLuint n) { glDeleteVertexArrays(1, &n); }
void delete_texture(GLuint n) { glDeleteTextures(1, &n); }
void delete_renderbuffer(GLuint n) { glDeleteRenderbuffers(1, &n); }
void delete_framebuffer(GLuint n) { glDeleteFramebuffers(1, &n); }
void delete_program(GLuint n) { glDeleteProgram(n); }
void delete_shader(GLuint n) { glDeleteShader(n); }

using GlBuffer = GlName<delete_buffer>;
using GlVertexArray = GlName<delete_vertex_array>;
using GlTexture = GlName<delete_texture>;
using GlRenderbuffer = GlName<delete_renderbuffer>;
using GlFramebuffer = GlName<delete_framebuffer>;
using GlProgram = GlName<delete_program>;
using GlShader = GlName<delete_shader>;

template <void (*Gen)(GLsizei, GLuint*), class T>
T gen() {
    GLuint n = 0;
    Gen(1, &n);
    return T(n);
}

void check_gl(const char* what) {
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR)
        throw Error(ErrorKind::geometry,
                    fmt::format("OpenGL: {} failed (error 0x{:04x})", what, e));
}

// ---- shaders (GLSL ES 3.00) ----------------------------------------------------------------

constexpr const char* kVertexShader = R"(#version 300 es
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_model_view;
uniform mat3 u_normal_matrix;
uniform mat4 u_projection;
out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
void main() {
    vec4 p = u_model_view * vec4(a_position, 1.0);
    v_position = p.xyz;
    v_normal = u_normal_matrix * a_normal;
    v_uv = a_uv;
    gl_Position = u_projection * p;
}
)";

// Two-sided: the normal always faces the viewer, since furniture meshes are often open or
// inconsistently wound. Without file normals the face normal comes from screen-space
// derivatives of the view-space position (flat shading, crisp edges on boxy parts).
constexpr const char* kShadeFragmentShader = R"(#version 300 es
precision highp float;
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
uniform vec4 u_color;
uniform bool u_has_normals;
uniform bool u_has_texture;
uniform bool u_orthographic;
uniform vec3 u_sky;
uniform sampler2D u_texture;
out vec4 o_color;

vec3 to_srgb(vec3 c) {
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(lo, hi, step(vec3(0.0031308), c));
}

void main() {
    vec3 view_dir = u_orthographic ? vec3(0.0, 0.0, 1.0) : normalize(-v_position);
    vec3 face = cross(dFdx(v_position), dFdy(v_position));
    vec3 n = dot(face, face) > 0.0 ? normalize(face) : view_dir;
    if (u_has_normals && dot(v_normal, v_normal) > 0.0) {
        vec3 s = normalize(v_normal);
        n = dot(s, n) < 0.0 ? -s : s;
    }
    vec3 base = u_color.rgb;
    if (u_has_texture) base *= texture(u_texture, v_uv).rgb;
    // Key light from the upper left, a weak fill from the right, sky/ground ambient: in the
    // 3/4 view the top, front and side faces get clearly different shades.
    const vec3 key = normalize(vec3(-0.60, 0.60, 0.55));
    const vec3 fill = normalize(vec3(0.75, -0.10, 0.45));
    float hemi = 0.5 + 0.5 * dot(n, u_sky);
    float lambert = 0.62 * max(dot(n, key), 0.0) + 0.12 * max(dot(n, fill), 0.0);
    float spec = 0.10 * pow(max(dot(n, normalize(key + view_dir)), 0.0), 40.0);
    vec3 lit = base * (0.16 + 0.16 * hemi + lambert) + vec3(spec);
    o_color = vec4(to_srgb(clamp(lit, 0.0, 1.0)), 1.0);
}
)";

// Part id (1-based, 16 bits) in RG, linear depth over [near, far] (16 bits) in BA.
constexpr const char* kIdFragmentShader = R"(#version 300 es
precision highp float;
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
uniform float u_id_lo;
uniform float u_id_hi;
uniform vec2 u_depth_range;
out vec4 o_color;
void main() {
    float d = clamp((-v_position.z - u_depth_range.x) / (u_depth_range.y - u_depth_range.x), 0.0, 1.0);
    float q = floor(d * 65535.0 + 0.5);
    float hi = floor(q / 256.0);
    o_color = vec4(u_id_lo / 255.0, u_id_hi / 255.0, hi / 255.0, (q - hi * 256.0) / 255.0);
}
)";

GlShader compile_shader(GLenum type, const char* source) {
    GlShader shader(glCreateShader(type));
    glShaderSource(shader.get(), 1, &source, nullptr);
    glCompileShader(shader.get());
    GLint ok = 0;
    glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetShaderInfoLog(shader.get(), sizeof log, nullptr, log);
        throw Error(ErrorKind::geometry, std::string("OpenGL: shader does not compile: ") + log);
    }
    return shader;
}

GlProgram link_program(const char* vertex, const char* fragment) {
    GlShader vs = compile_shader(GL_VERTEX_SHADER, vertex);
    GlShader fs = compile_shader(GL_FRAGMENT_SHADER, fragment);
    GlProgram program(glCreateProgram());
    glAttachShader(program.get(), vs.get());
    glAttachShader(program.get(), fs.get());
    glLinkProgram(program.get());
    GLint ok = 0;
    glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetProgramInfoLog(program.get(), sizeof log, nullptr, log);
        throw Error(ErrorKind::geometry, std::string("OpenGL: program does not link: ") + log);
    }
    return program;
}

// ---- framebuffers -----------------------------------------------------------------------------

struct Framebuffer {
    GlFramebuffer fbo;
    GlRenderbuffer color, depth;
};

Framebuffer make_framebuffer(int width, int height, int samples, bool with_depth) {
    Framebuffer fb;
    fb.fbo = gen<glGenFramebuffers, GlFramebuffer>();
    glBindFramebuffer(GL_FRAMEBUFFER, fb.fbo.get());
    fb.color = gen<glGenRenderbuffers, GlRenderbuffer>();
    glBindRenderbuffer(GL_RENDERBUFFER, fb.color.get());
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              fb.color.get());
    if (with_depth) {
        fb.depth = gen<glGenRenderbuffers, GlRenderbuffer>();
        glBindRenderbuffer(GL_RENDERBUFFER, fb.depth.get());
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width,
                                         height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                  fb.depth.get());
    }
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        throw Error(
            ErrorKind::geometry,
            fmt::format("OpenGL: {}x{} framebuffer with {} samples is incomplete (0x{:04x})", width,
                        height, samples, status));
    check_gl("creating a framebuffer");
    return fb;
}

// Reads the bound read framebuffer; GL rows are bottom-up, io::Image rows top-down.
io::Image read_pixels(int width, int height) {
    io::Image image(width, height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<std::uint8_t> rows(image.pixels.size());
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    check_gl("reading pixels");
    const std::size_t stride = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height; ++y)
        std::copy_n(rows.data() + static_cast<std::size_t>(height - 1 - y) * stride, stride,
                    image.pixels.data() + static_cast<std::size_t>(y) * stride);
    return image;
}

// ---- scene upload -----------------------------------------------------------------------------

float srgb_to_linear(std::uint8_t c) {
    const double x = c / 255.0;
    return static_cast<float>(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

struct DrawRange {
    std::uint32_t first_triangle = 0, triangle_count = 0;
    Eigen::Vector4f color{0.8f, 0.8f, 0.8f, 1.0f};  // linear
    GLuint texture = 0;
};

struct GpuPart {
    GlVertexArray vao;
    GlBuffer positions, normals, uvs, indices;
    bool has_normals = false, has_uvs = false;
    Eigen::Matrix4d transform;
    std::vector<DrawRange> ranges;
};

}  // namespace

// ---- the renderer ------------------------------------------------------------------------------

struct Renderer::Impl {
    GlContext context;
    GlProgram shade, ids;
    GLint max_samples = 1, max_size = 0;
    struct Targets {
        int width = 0, height = 0, samples = 0;
        Framebuffer multisample, resolve, ids;
    } targets;

    explicit Impl(const EglOptions& egl) : context(egl) {
        shade = link_program(kVertexShader, kShadeFragmentShader);
        ids = link_program(kVertexShader, kIdFragmentShader);
        glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
        glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
        check_gl("initialising");
    }

    void ensure_targets(int width, int height, int samples) {
        if (targets.width == width && targets.height == height && targets.samples == samples)
            return;
        targets = Targets{};
        if (samples > 1) targets.multisample = make_framebuffer(width, height, samples, true);
        targets.resolve = make_framebuffer(width, height, 0, samples <= 1);
        targets.width = width;
        targets.height = height;
        targets.samples = samples;
    }

    std::vector<GpuPart> upload(const io::Scene& scene, const RenderOptions& options,
                                std::map<std::string, GlTexture>& textures) {
        const auto palette = part_colors(scene, options);
        std::vector<GpuPart> parts;
        parts.reserve(scene.parts.size());
        for (std::size_t i = 0; i < scene.parts.size(); ++i) {
            const io::Part& part = scene.parts[i];
            const io::Mesh& mesh = part.mesh;
            GpuPart gp;
            gp.transform = part.transform;
            if (mesh.triangle_count() == 0 || mesh.vertex_count() == 0) {
                parts.push_back(std::move(gp));
                continue;
            }
            gp.vao = gen<glGenVertexArrays, GlVertexArray>();
            glBindVertexArray(gp.vao.get());
            const auto upload_attr = [](GlBuffer& buf, GLuint loc, int comps, const float* data,
                                        std::size_t count) {
                buf = gen<glGenBuffers, GlBuffer>();
                glBindBuffer(GL_ARRAY_BUFFER, buf.get());
                glBufferData(GL_ARRAY_BUFFER,
                             static_cast<GLsizeiptr>(count * comps * sizeof(float)), data,
                             GL_STATIC_DRAW);
                glEnableVertexAttribArray(loc);
                glVertexAttribPointer(loc, comps, GL_FLOAT, GL_FALSE, 0, nullptr);
            };
            upload_attr(gp.positions, 0, 3, mesh.positions.data(), mesh.vertex_count());
            gp.has_normals = mesh.normals.rows() == mesh.positions.rows();
            if (gp.has_normals)
                upload_attr(gp.normals, 1, 3, mesh.normals.data(), mesh.vertex_count());
            gp.has_uvs = mesh.uvs.rows() == mesh.positions.rows() && mesh.uvs.rows() > 0;
            if (gp.has_uvs) upload_attr(gp.uvs, 2, 2, mesh.uvs.data(), mesh.vertex_count());
            gp.indices = gen<glGenBuffers, GlBuffer>();
            glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gp.indices.get());
            glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                         static_cast<GLsizeiptr>(mesh.triangle_count() * 3 * sizeof(std::uint32_t)),
                         mesh.triangles.data(), GL_STATIC_DRAW);
            glBindVertexArray(0);

            const auto tri_count = static_cast<std::uint32_t>(mesh.triangle_count());
            if (options.color == ColorMode::material && !part.materials.empty()) {
                for (const io::MaterialRange& r : part.materials) {
                    DrawRange dr;
                    dr.first_triangle = std::min(r.first_triangle, tri_count);
                    dr.triangle_count = std::min(r.triangle_count, tri_count - dr.first_triangle);
                    if (r.material >= 0 && r.material < static_cast<int>(scene.materials.size())) {
                        const io::Material& m = scene.materials[r.material];
                        dr.color = m.base_color;
                        if (!m.base_color_texture.empty() && gp.has_uvs)
                            dr.texture = texture_for(scene, m.base_color_texture, textures);
                    }
                    gp.ranges.push_back(dr);
                }
            } else {
                DrawRange dr;
                dr.triangle_count = tri_count;
                if (options.color != ColorMode::material) {
                    const auto c = palette[i];
                    dr.color = {srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]),
                                1.0f};
                }
                gp.ranges.push_back(dr);
            }
            parts.push_back(std::move(gp));
        }
        check_gl("uploading meshes");
        return parts;
    }

    // A base-colour texture, loaded once per render call; 0 (untextured) when it cannot be read.
    GLuint texture_for(const io::Scene& scene, const std::string& relative,
                       std::map<std::string, GlTexture>& textures) {
        auto it = textures.find(relative);
        if (it != textures.end()) return it->second.get();
        const std::string path = (std::filesystem::path(scene.base_dir) / relative).string();
        GlTexture tex;
        try {
            const io::Image image = io::read_png(path);
            tex = gen<glGenTextures, GlTexture>();
            glBindTexture(GL_TEXTURE_2D, tex.get());
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            // Rows go up in memory order, so texture row 0 (t = 0) is the image's top row: the
            // glTF convention, uv (0, 0) = top-left (see docs/rendering.md).
            glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, image.width, image.height, 0, GL_RGBA,
                         GL_UNSIGNED_BYTE, image.pixels.data());
            glGenerateMipmap(GL_TEXTURE_2D);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
            check_gl("uploading a texture");
        } catch (const Error& e) {
            spdlog::warn("{}: texture not used: {}", scene.source, e.what());
            tex.reset();
        }
        const GLuint name = tex.get();
        textures.emplace(relative, std::move(tex));
        return name;
    }

    void draw_parts(const std::vector<GpuPart>& parts, const Camera& cam, GLuint program,
                    bool id_pass) {
        glUseProgram(program);
        const Eigen::Matrix4f proj = cam.projection.cast<float>();
        glUniformMatrix4fv(glGetUniformLocation(program, "u_projection"), 1, GL_FALSE, proj.data());
        const GLint loc_mv = glGetUniformLocation(program, "u_model_view");
        const GLint loc_nm = glGetUniformLocation(program, "u_normal_matrix");
        const GLint loc_color = glGetUniformLocation(program, "u_color");
        const GLint loc_has_normals = glGetUniformLocation(program, "u_has_normals");
        const GLint loc_has_texture = glGetUniformLocation(program, "u_has_texture");
        const GLint loc_id_lo = glGetUniformLocation(program, "u_id_lo");
        const GLint loc_id_hi = glGetUniformLocation(program, "u_id_hi");
        if (id_pass) {
            glUniform2f(glGetUniformLocation(program, "u_depth_range"),
                        static_cast<float>(cam.near_plane), static_cast<float>(cam.far_plane));
        } else {
            const Eigen::Vector3f sky = (cam.view.topLeftCorner<3, 3>() * sky_world_).cast<float>();
            glUniform3f(glGetUniformLocation(program, "u_sky"), sky.x(), sky.y(), sky.z());
            glUniform1i(glGetUniformLocation(program, "u_orthographic"), orthographic_ ? 1 : 0);
            glUniform1i(glGetUniformLocation(program, "u_texture"), 0);
        }
        for (std::size_t i = 0; i < parts.size(); ++i) {
            const GpuPart& gp = parts[i];
            if (!gp.vao.get()) continue;
            // Composed in double so that large file coordinates keep their precision.
            const Eigen::Matrix4d mv = cam.view * gp.transform;
            const Eigen::Matrix4f mvf = mv.cast<float>();
            Eigen::Matrix3d nm = mv.topLeftCorner<3, 3>().inverse().transpose();
            if (!nm.allFinite()) nm.setIdentity();
            const Eigen::Matrix3f nmf = nm.cast<float>();
            glUniformMatrix4fv(loc_mv, 1, GL_FALSE, mvf.data());
            glUniformMatrix3fv(loc_nm, 1, GL_FALSE, nmf.data());
            glBindVertexArray(gp.vao.get());
            if (!gp.has_normals) glVertexAttrib3f(1, 0.0f, 0.0f, 0.0f);
            if (!gp.has_uvs) glVertexAttrib2f(2, 0.0f, 0.0f);
            if (id_pass) {
                const int id = static_cast<int>(i % 65535) + 1;
                glUniform1f(loc_id_lo, static_cast<float>(id & 255));
                glUniform1f(loc_id_hi, static_cast<float>(id >> 8));
            } else {
                glUniform1i(loc_has_normals, gp.has_normals ? 1 : 0);
            }
            for (const DrawRange& r : gp.ranges) {
                if (r.triangle_count == 0) continue;
                if (!id_pass) {
                    glUniform4f(loc_color, r.color.x(), r.color.y(), r.color.z(), r.color.w());
                    glUniform1i(loc_has_texture, r.texture ? 1 : 0);
                    glActiveTexture(GL_TEXTURE0);
                    glBindTexture(GL_TEXTURE_2D, r.texture);
                }
                glDrawElements(
                    GL_TRIANGLES, static_cast<GLsizei>(r.triangle_count * 3), GL_UNSIGNED_INT,
                    reinterpret_cast<const void*>(static_cast<std::uintptr_t>(r.first_triangle) *
                                                  3 * sizeof(std::uint32_t)));
            }
        }
        glBindVertexArray(0);
        check_gl("drawing");
    }

    io::Image render_one(const std::vector<GpuPart>& parts, const io::Bounds& bounds, io::UpAxis up,
                         RenderOptions options, int samples) {
        const Camera cam = fit_camera(bounds, up, options);
        orthographic_ = options.projection == Projection::orthographic;
        const int w = options.width, h = options.height;
        const bool white = options.background == Background::white;

        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glDisable(GL_CULL_FACE);
        glDisable(GL_BLEND);
        glViewport(0, 0, w, h);
        glBindFramebuffer(GL_FRAMEBUFFER,
                          samples > 1 ? targets.multisample.fbo.get() : targets.resolve.fbo.get());
        glClearColor(white ? 1.0f : 0.0f, white ? 1.0f : 0.0f, white ? 1.0f : 0.0f,
                     white ? 1.0f : 0.0f);
        glClearDepthf(1.0f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        draw_parts(parts, cam, shade.get(), false);
        if (samples > 1) {
            glBindFramebuffer(GL_READ_FRAMEBUFFER, targets.multisample.fbo.get());
            glBindFramebuffer(GL_DRAW_FRAMEBUFFER, targets.resolve.fbo.get());
            glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            check_gl("resolving MSAA");
        }
        glBindFramebuffer(GL_READ_FRAMEBUFFER, targets.resolve.fbo.get());
        io::Image image = read_pixels(w, h);
        if (!white) unpremultiply(image);
        if (options.outline) draw_outlines(parts, cam, image);
        return image;
    }

    // The cleared background is (0, 0, 0, 0) and every fragment has alpha 1, so resolved edge
    // pixels are premultiplied; PNG wants straight alpha.
    static void unpremultiply(io::Image& image) {
        for (std::size_t i = 0; i < image.pixel_count(); ++i) {
            std::uint8_t* p = &image.pixels[i * 4];
            const int a = p[3];
            if (a == 0 || a == 255) continue;
            for (int c = 0; c < 3; ++c)
                p[c] = static_cast<std::uint8_t>(std::min(255, (p[c] * 255 + a / 2) / a));
        }
    }

    void draw_outlines(const std::vector<GpuPart>& parts, const Camera& cam, io::Image& image) {
        const int w = image.width, h = image.height;
        if (!targets.ids.fbo.get()) targets.ids = make_framebuffer(w, h, 0, true);
        glBindFramebuffer(GL_FRAMEBUFFER, targets.ids.fbo.get());
        glClearColor(0, 0, 0, 0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        draw_parts(parts, cam, ids.get(), true);
        const io::Image buf = read_pixels(w, h);
        const auto id_at = [&](int x, int y) {
            const std::uint8_t* p = buf.at(x, y);
            return p[0] | (p[1] << 8);
        };
        // Background is the farthest possible depth.
        const auto depth_at = [&](int x, int y) {
            const std::uint8_t* p = buf.at(x, y);
            return id_at(x, y) == 0 ? 2.0 : ((p[2] << 8) | p[3]) / 65535.0;
        };
        constexpr double kDepthJump = 0.03;  // of the near..far range
        std::vector<std::uint8_t> edge(image.pixel_count(), 0);
        const auto mark_nearer = [&](int x0, int y0, int x1, int y1) {
            const int a = id_at(x0, y0), b = id_at(x1, y1);
            const double da = depth_at(x0, y0), db = depth_at(x1, y1);
            if (a == b && (a == 0 || std::abs(da - db) <= kDepthJump)) return;
            if (da <= db)
                edge[static_cast<std::size_t>(y0) * w + x0] = 1;
            else
                edge[static_cast<std::size_t>(y1) * w + x1] = 1;
        };
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (x + 1 < w) mark_nearer(x, y, x + 1, y);
                if (y + 1 < h) mark_nearer(x, y, x, y + 1);
            }
        // Thicker lines on bigger images, grown only over part pixels so the silhouette's
        // coverage does not change.
        const int radius = std::max(0, static_cast<int>(std::lround(std::min(w, h) / 512.0)) - 1);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (id_at(x, y) == 0) continue;
                bool on = false;
                for (int dy = -radius; dy <= radius && !on; ++dy)
                    for (int dx = -radius; dx <= radius && !on; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        on = xx >= 0 && yy >= 0 && xx < w && yy < h &&
                             edge[static_cast<std::size_t>(yy) * w + xx];
                    }
                if (!on) continue;
                std::uint8_t* p = image.at(x, y);
                p[0] = p[1] = p[2] = 32;
            }
    }

    std::vector<io::Image> render_views(const io::Scene& scene, const std::vector<View>& views,
                                        const RenderOptions& options) {
        if (options.width > max_size || options.height > max_size)
            throw Error(ErrorKind::usage,
                        fmt::format("image size {}x{} exceeds this GL's limit of {}", options.width,
                                    options.height, max_size));
        if (options.width < 1 || options.height < 1)
            throw Error(ErrorKind::usage, "image size must be at least 1 x 1");
        if (scene.triangle_count() == 0)
            throw Error(ErrorKind::geometry, "nothing to render: the scene has no triangles");
        context.make_current();
        const int samples = std::clamp(options.samples, 1, std::max(1, int(max_samples)));
        ensure_targets(options.width, options.height, samples);
        const io::Bounds bounds = io::world_bounds(scene);
        sky_world_ = up_vector(scene.up_axis);
        std::map<std::string, GlTexture> textures;
        const std::vector<GpuPart> parts = upload(scene, options, textures);
        std::vector<io::Image> images;
        for (View v : views) {
            RenderOptions o = options;
            o.view = v;
            images.push_back(render_one(parts, bounds, scene.up_axis, o, samples));
        }
        return images;
    }

    static Eigen::Vector3d up_vector(io::UpAxis up) {
        switch (up) {
            case io::UpAxis::x: return Eigen::Vector3d::UnitX();
            case io::UpAxis::z: return Eigen::Vector3d::UnitZ();
            case io::UpAxis::y: break;
        }
        return Eigen::Vector3d::UnitY();
    }

    Eigen::Vector3d sky_world_ = Eigen::Vector3d::UnitY();
    bool orthographic_ = false;
};

Renderer::Renderer(const EglOptions& egl) : impl_(std::make_unique<Impl>(egl)) {
    spdlog::debug("renderer: {}", impl_->context.description());
}

Renderer::~Renderer() {
    // GL objects must go while their context is current.
    try {
        impl_->context.make_current();
    } catch (const Error&) {
    }
    impl_.reset();
}

io::Image Renderer::render(const io::Scene& scene, const RenderOptions& options) {
    return std::move(impl_->render_views(scene, {options.view}, options).front());
}

std::vector<io::Image> Renderer::render_views(const io::Scene& scene,
                                              const std::vector<View>& views,
                                              const RenderOptions& options) {
    return impl_->render_views(scene, views, options);
}

const std::string& Renderer::description() const { return impl_->context.description(); }

io::Image render_thumbnail(const io::Scene& scene, const RenderOptions& options,
                           const EglOptions& egl) {
    Renderer renderer(egl);
    return renderer.render(scene, options);
}

}  // namespace partasm::pipeline
