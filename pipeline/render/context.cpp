// The EGL display and OpenGL ES 3 context, surfaceless, with errors named.
#include "pipeline/render/context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <spdlog/spdlog.h>

#include <map>
#include <mutex>

#include "io/error.h"

namespace partasm::pipeline {

namespace {

Error egl_error(const std::string& what) {
    return Error(ErrorKind::geometry,
                 what + " (EGL error 0x" + fmt::format("{:04x}", eglGetError()) + ")");
}

struct EglProcs {
    PFNEGLQUERYDEVICESEXTPROC query_devices = nullptr;
    PFNEGLQUERYDEVICESTRINGEXTPROC query_device_string = nullptr;
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display = nullptr;
    std::string client_extensions;

    bool has(const char* ext) const {
        // Extension names are whole words of a space-separated list.
        const std::string needle = std::string(ext);
        std::size_t pos = 0;
        while ((pos = client_extensions.find(needle, pos)) != std::string::npos) {
            const std::size_t end = pos + needle.size();
            if ((pos == 0 || client_extensions[pos - 1] == ' ') &&
                (end == client_extensions.size() || client_extensions[end] == ' '))
                return true;
            pos = end;
        }
        return false;
    }
};

const EglProcs& egl_procs() {
    static const EglProcs procs = [] {
        EglProcs p;
        const char* ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
        p.client_extensions = ext ? ext : "";
        p.query_devices =
            reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        p.query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
            eglGetProcAddress("eglQueryDeviceStringEXT"));
        p.get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
            eglGetProcAddress("eglGetPlatformDisplayEXT"));
        return p;
    }();
    return procs;
}

std::vector<EGLDeviceEXT> query_devices() {
    const EglProcs& p = egl_procs();
    if (!p.query_devices || !p.has("EGL_EXT_device_enumeration")) return {};
    EGLint count = 0;
    if (!p.query_devices(0, nullptr, &count) || count <= 0) return {};
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
    if (!p.query_devices(count, devices.data(), &count)) return {};
    devices.resize(static_cast<std::size_t>(count));
    return devices;
}

EglDeviceInfo describe_device(EGLDeviceEXT device, int index) {
    const EglProcs& p = egl_procs();
    EglDeviceInfo info;
    info.index = index;
    if (p.query_device_string) {
        const char* ext = p.query_device_string(device, EGL_EXTENSIONS);
        info.extensions = ext ? ext : "";
        if (info.extensions.find("EGL_EXT_device_drm") != std::string::npos) {
            const char* node = p.query_device_string(device, EGL_DRM_DEVICE_FILE_EXT);
            info.drm_node = node ? node : "";
        }
    }
    info.software = info.extensions.find("EGL_MESA_device_software") != std::string::npos;
    return info;
}

// eglGetPlatformDisplay returns one handle per (platform, device) for the whole process and
// eglTerminate ends every context on it, so displays are reference-counted here.
std::mutex display_mutex;
std::map<EGLDisplay, int> display_users;

bool acquire_display(EGLDisplay display, EGLint* major, EGLint* minor) {
    std::lock_guard lock(display_mutex);
    if (!eglInitialize(display, major, minor)) return false;
    ++display_users[display];
    return true;
}

void release_display(EGLDisplay display) {
    std::lock_guard lock(display_mutex);
    auto it = display_users.find(display);
    if (it == display_users.end()) return;
    if (--it->second == 0) {
        display_users.erase(it);
        eglTerminate(display);
    }
}

}  // namespace

std::vector<EglDeviceInfo> list_egl_devices() {
    std::vector<EglDeviceInfo> out;
    const auto devices = query_devices();
    for (std::size_t i = 0; i < devices.size(); ++i)
        out.push_back(describe_device(devices[i], static_cast<int>(i)));
    return out;
}

struct GlContext::Impl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    EGLSurface surface = EGL_NO_SURFACE;  // 1x1 pbuffer only where surfaceless contexts are missing
    std::string description;

    ~Impl() { reset(); }

    void reset() {
        if (display == EGL_NO_DISPLAY) return;
        if (context != EGL_NO_CONTEXT && eglGetCurrentContext() == context)
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (surface != EGL_NO_SURFACE) eglDestroySurface(display, surface);
        if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
        release_display(display);
        display = EGL_NO_DISPLAY;
        context = EGL_NO_CONTEXT;
        surface = EGL_NO_SURFACE;
    }

    // Opens `candidate` and creates the context; false (with *why set, nothing held) when any
    // step fails, so that automatic selection can fall back to the next display.
    bool open(EGLDisplay candidate, const std::string& name, std::string* why) {
        try {
            open_or_throw(candidate, name);
            return true;
        } catch (const Error& e) {
            *why = e.what();
            reset();
            return false;
        }
    }

    void open_or_throw(EGLDisplay candidate, const std::string& name) {
        EGLint major = 0, minor = 0;
        if (candidate == EGL_NO_DISPLAY) throw egl_error(name + ": no display");
        if (!acquire_display(candidate, &major, &minor))
            throw egl_error(name + ": eglInitialize failed");
        display = candidate;
        if (!eglBindAPI(EGL_OPENGL_ES_API)) throw egl_error(name + ": no OpenGL ES API");
        const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE,
                                         EGL_OPENGL_ES3_BIT,
                                         EGL_SURFACE_TYPE,
                                         EGL_PBUFFER_BIT,
                                         EGL_RED_SIZE,
                                         8,
                                         EGL_GREEN_SIZE,
                                         8,
                                         EGL_BLUE_SIZE,
                                         8,
                                         EGL_ALPHA_SIZE,
                                         8,
                                         EGL_NONE};
        EGLConfig config = nullptr;
        EGLint configs = 0;
        if (!eglChooseConfig(display, config_attribs, &config, 1, &configs) || configs < 1)
            throw egl_error(name + ": no OpenGL ES 3 config");
        const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION,
                                          0, EGL_NONE};
        context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
        if (context == EGL_NO_CONTEXT)
            throw egl_error(name + ": cannot create an OpenGL ES 3 context");
        const char* display_ext = eglQueryString(display, EGL_EXTENSIONS);
        const bool surfaceless =
            display_ext &&
            std::string(display_ext).find("EGL_KHR_surfaceless_context") != std::string::npos;
        if (!surfaceless) {
            // All drawing goes to framebuffer objects; the pbuffer only satisfies eglMakeCurrent.
            const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
            surface = eglCreatePbufferSurface(display, config, pbuffer_attribs);
            if (surface == EGL_NO_SURFACE) throw egl_error(name + ": cannot create a pbuffer");
        }
        make_current();
        const auto gl_string = [](GLenum e) {
            const auto* s = reinterpret_cast<const char*>(glGetString(e));
            return std::string(s ? s : "?");
        };
        description = name + ": " + gl_string(GL_VERSION) + ", " + gl_string(GL_RENDERER);
    }

    void make_current() {
        if (!eglMakeCurrent(display, surface, surface, context))
            throw egl_error("EGL: cannot make the context current");
    }
};

GlContext::GlContext(const EglOptions& options) : impl_(std::make_unique<Impl>()) {
    const EglProcs& p = egl_procs();
    const auto devices = query_devices();
    const bool device_platform =
        p.get_platform_display && p.has("EGL_EXT_platform_device") && !devices.empty();
    std::string why;

    if (options.device >= 0) {
        if (options.device >= static_cast<int>(devices.size()))
            throw Error(
                ErrorKind::usage,
                fmt::format("EGL device {} does not exist: this machine has {} EGL "
                            "device(s) (indices 0..{})",
                            options.device, devices.size(), static_cast<int>(devices.size()) - 1));
        if (!device_platform)
            throw Error(ErrorKind::geometry,
                        "EGL: the device platform (EGL_EXT_platform_device) "
                        "is not available");
        const auto info = describe_device(devices[options.device], options.device);
        const std::string name =
            fmt::format("EGL device {}{}", options.device, info.software ? " (software)" : "");
        EGLDisplay d =
            p.get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[options.device], nullptr);
        if (!impl_->open(d, name, &why)) throw Error(ErrorKind::geometry, "EGL: " + why);
        return;
    }

    // Automatic: a GPU through the device platform first.
    if (device_platform) {
        for (std::size_t i = 0; i < devices.size(); ++i) {
            const auto info = describe_device(devices[i], static_cast<int>(i));
            if (info.software) continue;
            const std::string name = fmt::format("EGL device {}", i);
            EGLDisplay d = p.get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
            if (impl_->open(d, name, &why)) return;
            spdlog::debug("{}; trying the next display", why);
        }
    }
    if (p.get_platform_display && p.has("EGL_MESA_platform_surfaceless")) {
        EGLDisplay d =
            p.get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        if (impl_->open(d, "EGL surfaceless", &why)) return;
    } else {
        why = "neither a hardware EGL device nor Mesa's surfaceless platform is available";
    }
    throw Error(
        ErrorKind::geometry,
        "EGL: no display could be opened: " + why +
            " (install Mesa's EGL and llvmpipe: libegl-mesa0 libgl1-mesa-dri, or a GPU driver)");
}

GlContext::~GlContext() = default;

void GlContext::make_current() { impl_->make_current(); }

const std::string& GlContext::description() const { return impl_->description; }

}  // namespace partasm::pipeline
