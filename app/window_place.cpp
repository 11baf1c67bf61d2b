#include "window_place.h"

#include <QGuiApplication>
#include <QMainWindow>
#include <QScreen>
#include <QSettings>

namespace drapery {

void saveWindowPlace(const QMainWindow* window, QSettings& settings) {
    settings.setValue("window/geometry", window->saveGeometry());
    const bool whole = window->isMaximized() || window->isFullScreen();
    settings.setValue("window/rect", whole ? QRect() : window->geometry());
    settings.setValue("window/state", window->saveState());
}

void restoreWindowPlace(QMainWindow* window, const QSettings& settings) {
    if (!settings.contains("window/geometry")) {
        window->resize(1280, 860);
        return;
    }
    window->restoreGeometry(settings.value("window/geometry").toByteArray());
    window->restoreState(settings.value("window/state").toByteArray());
    // Qt keeps a title bar clear of the screen's top by moving a window whose frame touches it
    // down by a title bar: under a window manager a window at the top came back 20 px lower on
    // the next start. The client rectangle itself, where it is on a screen, puts it back exactly
    // (setGeometry places the client, not the frame).
    const QRect rect = settings.value("window/rect").toRect();
    if (!rect.isValid()) return;
    for (const QScreen* s : QGuiApplication::screens())
        if (s->availableGeometry().contains(rect.topLeft())) {
            window->setGeometry(rect);
            return;
        }
}

}  // namespace drapery
