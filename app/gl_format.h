#pragma once
// The OpenGL surface format VTK needs (3.2 core, depth and stencil). Must be set before the
// QApplication is created. Multisampling is VTK's own: a multisampled Qt framebuffer could not
// be the target of VTK's blit.

#include <QSurfaceFormat>

namespace drapery {

inline void setDefaultGlFormat() {
    QSurfaceFormat format;
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setVersion(3, 2);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
    format.setRedBufferSize(8);
    format.setGreenBufferSize(8);
    format.setBlueBufferSize(8);
    format.setAlphaBufferSize(8);
    format.setDepthBufferSize(24);
    format.setStencilBufferSize(8);
    format.setSamples(0);
    QSurfaceFormat::setDefaultFormat(format);
}

}  // namespace drapery
