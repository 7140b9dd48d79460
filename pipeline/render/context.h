// An offscreen OpenGL ES 3 context through EGL, without any window system: the EGL device
// platform (EGL_EXT_platform_device, how NVIDIA drivers run headless) or Mesa's surfaceless
// platform (EGL_MESA_platform_surfaceless, llvmpipe on machines without a GPU).
//
// EGL types stay inside render_context.cpp; this header is what pipeline/render/renderer.cpp sees.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace partasm::pipeline {

/// Which EGL display a context is created on.
struct EglOptions {
    /// -1 (default): automatic: the first hardware EGL device (a GPU: a device without
    /// EGL_MESA_device_software) through the device platform; when there is none, or it fails to
    /// initialise, Mesa's surfaceless platform. N >= 0: EGL device N of eglQueryDevicesEXT
    /// through the device platform, with no fallback.
    int device = -1;
};

/// One EGL device as eglQueryDevicesEXT reports it.
struct EglDeviceInfo {
    int index = 0;
    bool software = false;   ///< EGL_MESA_device_software (llvmpipe)
    std::string drm_node;    ///< DRM device file, may be empty
    std::string extensions;  ///< the device's extension string
};

/// The EGL devices of this process (empty when EGL_EXT_device_enumeration is missing).
std::vector<EglDeviceInfo> list_egl_devices();

/// An EGL display + OpenGL ES 3.0 context, current on the creating thread until another
/// context is made current. Not copyable; destroying it releases the context (and the display
/// when no other GlContext uses it).
class GlContext {
public:
    /// Throws Error(usage) for a device index that does not exist, Error(geometry) "EGL: ..."
    /// when no display can be initialised or no ES 3 context created.
    explicit GlContext(const EglOptions& options = {});
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    /// Makes the context current on the calling thread. Throws Error(geometry) on failure.
    void make_current();

    /// "EGL device 0 (NVIDIA ...): OpenGL ES 3.2 NVIDIA ..." or "EGL surfaceless: ...".
    const std::string& description() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace partasm::pipeline
