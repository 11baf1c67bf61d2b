// drapery: the editor. `drapery [FILE]` opens a project or mesh, or the default skirt.

#include <QApplication>
#include <QCommandLineParser>
#include <QTimer>

#include "embedded_models.h"
#include "gl_format.h"
#include "main_window.h"
#include "memory.h"
#include "recovery.h"

int main(int argc, char** argv) {
    drapery::startWithHugePages(argv);
    drapery::keepFreedMemoryForReuse();
    drapery::setDefaultGlFormat();
    QApplication app(argc, argv);
    QApplication::setOrganizationName("Drapery");
    QApplication::setApplicationName("Drapery");
    QApplication::setApplicationVersion(DRAPERY_VERSION);
    QApplication::setWindowIcon(QIcon(":/icons/drapery.svg"));

    QCommandLineParser parser;
    parser.setApplicationDescription("Sketch folds onto a 3D cloth model.");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(
        "file", "A .drapery project or a mesh (.obj .ply .off .stl .om .gltf .glb .fbx .dae).");
    QCommandLineOption model("model", "Start on an embedded default model: skirt or curtain.",
                             "name", "skirt");
    parser.addOption(model);
    QCommandLineOption screenshot("screenshot", "Save a picture of the window to FILE and quit.",
                                  "file");
    parser.addOption(screenshot);
    parser.process(app);

    drapery::MainWindow window;
    window.show();
    const QStringList files = parser.positionalArguments();
    if (files.isEmpty() || !window.openFile(files.first()))
        window.openEmbedded(parser.value(model));
    if (!parser.isSet(screenshot))
        QTimer::singleShot(0, &window, [&window] { window.recovery()->offer(true); });
    if (parser.isSet(screenshot)) {
        // For documentation and checks: let the window settle, grab it, quit.
        QTimer::singleShot(1500, &window, [&] {
            const bool ok = window.grab().save(parser.value(screenshot));
            QApplication::exit(ok ? 0 : 3);
        });
    }
    return app.exec();
}
