#pragma once
// Where the main window was: its geometry, docks and toolbars (settings "window/..."), saved on
// close and restored at the next start.

class QMainWindow;
class QSettings;

namespace drapery {

void saveWindowPlace(const QMainWindow* window, QSettings& settings);
// A first start (nothing saved) gets 1280 x 860.
void restoreWindowPlace(QMainWindow* window, const QSettings& settings);

}  // namespace drapery
