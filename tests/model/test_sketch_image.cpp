// Strokes from scanned drawings: generated pages with known lines, degraded like real scans, must
// give each line back as one stroke within 3 px (Hausdorff) with the right polarity and nothing
// spurious; hostile files are refused with a message.

#include <QTemporaryDir>
#include <QTest>
#include <fstream>
#include <opencv2/ximgproc.hpp>

#include "errors.h"
#include "geometry/polyline.h"
#include "sketch/sketch_image.h"
#include "sketch_drawing.h"

using namespace drapery;
using namespace test;

namespace {

struct Match {
    int strokes = 0;           // strokes lying along the line
    double hausdorff = 1e300;  // of the best one
    bool convex = true;
};

// Every known line must be exactly one stroke within `tolerance`, and every stroke must lie on a
// known line.
void checkRecovered(const std::vector<DrawnLine>& lines, const SketchExtraction& ex,
                    double tolerance = 3.0) {
    std::vector<char> explained(ex.strokes.size(), 0);
    for (size_t li = 0; li < lines.size(); ++li) {
        Match m;
        for (size_t si = 0; si < ex.strokes.size(); ++si) {
            const auto pts = toCv(ex.strokes[si].points);
            if (directedHausdorff(pts, lines[li].points) > tolerance) continue;
            explained[si] = 1;
            ++m.strokes;
            const double h = hausdorff(pts, lines[li].points);
            if (h < m.hausdorff) {
                m.hausdorff = h;
                m.convex = ex.strokes[si].convex;
            }
        }
        const QByteArray where = "line " + QByteArray::number(int(li));
        QVERIFY2(m.strokes == 1,
                 where + ": " + QByteArray::number(m.strokes) + " strokes along it");
        QVERIFY2(m.hausdorff <= tolerance,
                 where + ": Hausdorff " + QByteArray::number(m.hausdorff));
        QVERIFY2(m.convex == (lines[li].ink != InkColour::Blue), where + ": wrong polarity");
    }
    for (size_t si = 0; si < ex.strokes.size(); ++si)
        QVERIFY2(explained[si],
                 "spurious stroke of length " + QByteArray::number(ex.strokes[si].length));
}

std::vector<DrawnLine> coloured(std::vector<DrawnLine> lines,
                                const std::vector<std::pair<cv::Scalar, InkColour>>& inks) {
    for (size_t i = 0; i < lines.size(); ++i) {
        lines[i].colour = inks[i % inks.size()].first;
        lines[i].ink = inks[i % inks.size()].second;
    }
    return lines;
}

void writeFile(const QString& path, const std::string& bytes) {
    std::ofstream out(path.toStdString(), std::ios::binary);
    out << bytes;
}

}  // namespace

Q_DECLARE_METATYPE(drapery::test::Degradation)

class TestSketchImage : public QObject {
    Q_OBJECT

private slots:
    void cleanLinesOfEveryWidth_data() {
        QTest::addColumn<double>("width");
        for (double w : {2.0, 4.0, 6.0, 8.0}) QTest::newRow(QByteArray::number(w) + " px") << w;
    }
    void cleanLinesOfEveryWidth() {
        QFETCH(double, width);
        auto lines = bandStrokes(1200, 900, 6, width, 7);
        const cv::Mat img = drawLines(1200, 900, lines);
        const auto ex = extractSketchStrokes(toSketchImage(img));
        checkRecovered(lines, ex);
        QCOMPARE(ex.width, 1200);
        QCOMPARE(ex.height, 900);
        // The width estimate follows the ink.
        QVERIFY2(std::abs(ex.strokes.front().lineWidth - width) <= std::max(1.5, 0.35 * width),
                 QByteArray::number(ex.strokes.front().lineWidth).constData());
    }

    void degradedScans_data() {
        QTest::addColumn<double>("width");
        QTest::addColumn<Degradation>("degradation");
        QTest::addColumn<bool>("pencil");
        QTest::newRow("blur") << 3.0 << Degradation{2.0, 0, 0, 0, 0, 0} << false;
        QTest::newRow("noise") << 3.0 << Degradation{0, 14, 0, 0, 0, 0} << false;
        QTest::newRow("paper grain") << 3.0 << Degradation{0, 0, 25, 0, 0, 0} << false;
        QTest::newRow("uneven light") << 4.0 << Degradation{0, 0, 0, 0.55, 0, 0} << false;
        QTest::newRow("jpeg 30") << 2.0 << Degradation{0, 0, 0, 0, 30, 0} << false;
        QTest::newRow("rotated") << 4.0 << Degradation{0, 0, 0, 0, 0, 3.0} << false;
        QTest::newRow("pencil") << 2.0 << Degradation{0.8, 4, 8, 0.2, 0, 0} << true;
        QTest::newRow("phone photo") << 5.0 << Degradation{1.2, 8, 12, 0.45, 30, -2.0} << true;
        QTest::newRow("thick marker, poor scan")
            << 8.0 << Degradation{1.5, 10, 15, 0.3, 30, 1.5} << false;
    }
    void degradedScans() {
        QFETCH(double, width);
        QFETCH(Degradation, degradation);
        QFETCH(bool, pencil);
        auto lines = bandStrokes(1400, 1000, 8, width, 11);
        if (pencil) lines = coloured(lines, {{kPencil, InkColour::Dark}});
        cv::Mat img = drawLines(1400, 1000, lines);
        degrade(img, lines, degradation, 5);
        checkRecovered(lines, extractSketchStrokes(toSketchImage(img)));
    }

    void pageOnATableInAPhoto() {
        // A photo of the page lying on a dark, grained table: the table and the page's edge give
        // no strokes, the drawing on the page is found.
        const int w = 1400, h = 1000;
        auto lines = coloured(bandStrokes(900, 600, 4, 4, 21),
                              {{kBlack, InkColour::Dark}, {kRed, InkColour::Red}});
        for (auto& l : lines)
            for (auto& p : l.points) p += cv::Point2d(250, 200);
        cv::Mat img(h, w, CV_8UC3, cv::Scalar(40, 60, 85));  // wood
        cv::RNG rng(5);
        for (int i = 0; i < 160; ++i) {
            const int y = rng.uniform(0, h);
            cv::line(img, {0, y}, {w, y + rng.uniform(-30, 30)}, cv::Scalar(30, 48, 70),
                     rng.uniform(1, 4), cv::LINE_AA);
        }
        const std::vector<cv::Point> page{{200, 150}, {1210, 175}, {1195, 860}, {185, 840}};
        cv::fillConvexPoly(img, page, cv::Scalar(238, 240, 242), cv::LINE_AA);
        for (const DrawnLine& l : lines) {
            std::vector<cv::Point> fixed;
            for (const auto& p : l.points)
                fixed.emplace_back(int(std::lround(p.x * 16)), int(std::lround(p.y * 16)));
            cv::polylines(img, fixed, false, l.colour, int(l.width), cv::LINE_AA, 4);
        }
        degrade(img, lines, {1.0, 6, 8, 0.3, 60, 0}, 8);
        checkRecovered(lines, extractSketchStrokes(toSketchImage(img)));
    }

    // Issue 28: a page's own border came back as long strokes where the page is on a table only
    // somewhat darker than the paper, and where a rotated scan shows the scanner's lid and black
    // corners around the page. The border is no stroke; the six drawn strokes are found.
    void pageBordersAreNotStrokes_data() {
        QTest::addColumn<int>("kind");
        QTest::newRow("grey table, photographed at an angle") << 0;
        QTest::newRow("rotated scan, lid and black corners") << 1;
        QTest::newRow("scan with the lid's shadow along one edge") << 2;
    }
    void pageBordersAreNotStrokes() {
        QFETCH(int, kind);
        const int w = 1400, h = 1000;
        auto lines = coloured(bandStrokes(860, 560, 6, 3, 31 + kind),
                              {{kBlack, InkColour::Dark}, {kBlue, InkColour::Blue}});
        for (auto& l : lines)
            for (auto& p : l.points) p += cv::Point2d(270, 220);
        cv::Mat img;
        std::vector<cv::Point> page;
        if (kind == 0) {
            img = cv::Mat(h, w, CV_8UC3, cv::Scalar(150, 158, 165));  // a grey desk, 0.65 paper
            page = {{180, 140}, {1230, 185}, {1210, 880}, {165, 850}};
        } else if (kind == 1) {
            img = cv::Mat(h, w, CV_8UC3, cv::Scalar(205, 205, 205));  // the lid
            page = {{150, 110}, {1250, 110}, {1250, 900}, {150, 900}};
        } else {
            img = cv::Mat(h, w, CV_8UC3, cv::Scalar(240, 240, 238));
            page = {{0, 0}, {w, 0}, {w, h}, {0, h}};
        }
        cv::fillConvexPoly(img, page, cv::Scalar(238, 240, 242), cv::LINE_AA);
        if (kind == 1) cv::polylines(img, page, true, cv::Scalar(150, 150, 150), 2, cv::LINE_AA);
        if (kind == 2)  // the lid's shadow: a dark band fading in from the left edge
            for (int x = 0; x < 70; ++x)
                cv::line(img, {x, 0}, {x, h}, cv::Scalar::all(60 + 2.5 * x), 1);
        for (const DrawnLine& l : lines) {
            std::vector<cv::Point> fixed;
            for (const auto& p : l.points)
                fixed.emplace_back(int(std::lround(p.x * 16)), int(std::lround(p.y * 16)));
            cv::polylines(img, fixed, false, l.colour, int(l.width), cv::LINE_AA, 4);
        }
        if (kind == 1) {
            // Scanned at a slant: the scan's corners, outside the glass, are black.
            const cv::Point2f centre(w / 2.0f, h / 2.0f);
            const cv::Mat r = cv::getRotationMatrix2D(centre, 3.0, 1.0);
            cv::warpAffine(img, img, r, img.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                           cv::Scalar::all(0));
            for (DrawnLine& l : lines)
                for (auto& p : l.points)
                    p = {r.at<double>(0, 0) * p.x + r.at<double>(0, 1) * p.y + r.at<double>(0, 2),
                         r.at<double>(1, 0) * p.x + r.at<double>(1, 1) * p.y + r.at<double>(1, 2)};
        }
        degrade(img, lines, {1.0, 5, 6, kind == 0 ? 0.3 : 0.1, 70, 0}, 11 + kind);
        checkRecovered(lines, extractSketchStrokes(toSketchImage(img)));
    }

    void inkColourGivesPolarity() {
        auto lines =
            coloured(bandStrokes(1200, 900, 6, 4, 3),
                     {{kRed, InkColour::Red}, {kBlue, InkColour::Blue}, {kBlack, InkColour::Dark}});
        cv::Mat img = drawLines(1200, 900, lines);
        degrade(img, lines, {1.0, 6, 10, 0.35, 40, 0}, 9);
        const auto ex = extractSketchStrokes(toSketchImage(img));
        checkRecovered(lines, ex);
        int red = 0, blue = 0, dark = 0;
        for (const auto& s : ex.strokes)
            (s.ink == InkColour::Red ? red : s.ink == InkColour::Blue ? blue : dark)++;
        QCOMPARE(red, 2);
        QCOMPARE(blue, 2);
        QCOMPARE(dark, 2);
    }

    void crossingLinesStayWhole() {
        // An X and a T-less cross of different inks: each line is one stroke through the crossing.
        std::vector<DrawnLine> lines(3);
        lines[0].points = bezier({100, 100}, {300, 250}, {500, 450}, {700, 600});
        lines[1].points = bezier({100, 600}, {300, 450}, {500, 250}, {700, 100});
        lines[2].points = bezier({80, 230}, {300, 220}, {500, 240}, {720, 230});
        lines[2].colour = kBlue;
        lines[2].ink = InkColour::Blue;
        for (auto& l : lines) l.width = 5;
        cv::Mat img = drawLines(800, 700, lines);
        degrade(img, lines, {0.8, 5, 0, 0, 0, 0}, 1);
        checkRecovered(lines, extractSketchStrokes(toSketchImage(img)));
    }

    void brokenPencilLineIsJoined() {
        // A dashed line (gaps of 8 px every 60 px) is one stroke.
        DrawnLine full;
        full.points = bezier({80, 300}, {300, 200}, {600, 420}, {900, 300}, 400);
        full.width = 3;
        full.colour = kPencil;
        cv::Mat img(600, 1000, CV_8UC3, cv::Scalar(245, 245, 242));
        double along = 0;
        for (size_t i = 0; i + 1 < full.points.size(); ++i) {
            const double step = cv::norm(full.points[i + 1] - full.points[i]);
            if (std::fmod(along, 68.0) < 60.0)
                cv::line(img, cv::Point(int(full.points[i].x * 16), int(full.points[i].y * 16)),
                         cv::Point(int(full.points[i + 1].x * 16), int(full.points[i + 1].y * 16)),
                         kPencil, 3, cv::LINE_AA, 4);
            along += step;
        }
        const auto ex = extractSketchStrokes(toSketchImage(img));
        QVERIFY(ex.gapsBridged >= 10);
        checkRecovered({full}, ex);
    }

    void closedLoopIsOneClosedStroke() {
        DrawnLine loop;
        for (int i = 0; i <= 360; ++i)
            loop.points.emplace_back(400 + 220 * std::cos(i * M_PI / 180),
                                     300 + 150 * std::sin(i * M_PI / 180));
        loop.width = 4;
        cv::Mat img = drawLines(800, 600, {loop});
        const auto ex = extractSketchStrokes(toSketchImage(img));
        checkRecovered({loop}, ex);
        const auto& p = ex.strokes.front().points;
        QCOMPARE(p.front(), p.back());
    }

    void specksAndShortMarksAreDropped() {
        auto lines = bandStrokes(1000, 800, 3, 4, 2);
        cv::Mat img = drawLines(1000, 800, lines);
        cv::RNG rng(4);
        for (int i = 0; i < 300; ++i)
            cv::circle(img, cv::Point(rng.uniform(0, 1000), rng.uniform(0, 800)), rng.uniform(1, 3),
                       kBlack, -1);
        for (int i = 0; i < 10;
             ++i) {  // short ticks, shorter than the minimum length (2% of 1280 px)
            const cv::Point a(rng.uniform(0, 980), rng.uniform(0, 780));
            cv::line(img, a, a + cv::Point(12, 6), kBlack, 2, cv::LINE_AA);
        }
        const auto ex = extractSketchStrokes(toSketchImage(img));
        QVERIFY(ex.specksRemoved + ex.shortDropped >= 100);
        // The ticks may fall on a line; recovered lines still have to be clean, so only lines
        // without a tick or speck nearby are counted: check every stroke is long.
        for (const auto& s : ex.strokes) QVERIFY(s.length >= 0.02 * std::hypot(1000.0, 800.0));
        QVERIFY(ex.strokes.size() >= 3 && ex.strokes.size() <= 4);
    }

    void emptyPageHasNoStrokes() {
        cv::Mat img(900, 1200, CV_8UC3, cv::Scalar(235, 240, 245));
        std::vector<DrawnLine> none;
        degrade(img, none, {1.0, 10, 20, 0.5, 30, 0}, 3);
        const auto ex = extractSketchStrokes(toSketchImage(img));
        QCOMPARE(ex.strokes.size(), size_t(0));
        cv::Mat white(50, 50, CV_8UC3, cv::Scalar::all(255));
        QCOMPARE(extractSketchStrokes(toSketchImage(white)).strokes.size(), size_t(0));
    }

    void largeImagesAreDownscaled() {
        auto lines = bandStrokes(3600, 2700, 6, 9, 8);
        const cv::Mat img = drawLines(3600, 2700, lines);
        SketchExtractParams p;
        p.maxWorkingSide = 1200;
        const auto ex = extractSketchStrokes(toSketchImage(img), p);
        QVERIFY(ex.workingScale < 0.34 && ex.workingScale > 0.33);
        checkRecovered(lines, ex, 4.0);  // one working pixel is three image pixels here
    }

    void decodesFilesAndRefusesOthers() {
        QTemporaryDir dir;
        auto lines = bandStrokes(600, 400, 2, 4, 1);
        const cv::Mat img = drawLines(600, 400, lines);
        for (const char* ext : {".png", ".jpg", ".bmp", ".tiff", ".webp"}) {
            const QString path = dir.filePath(QString("page") + ext);
            QVERIFY(cv::imwrite(path.toStdString(), img));
            const auto d = loadSketchImage(path.toStdString());
            QCOMPARE(d.image.width, 600);
            QCOMPARE(d.image.height, 400);
            QCOMPARE(extractSketchStrokes(d.image).strokes.size(), size_t(2));
        }
        // Transparent PNG: ink on a transparent page counts as ink on white paper.
        cv::Mat rgba(400, 600, CV_8UC4, cv::Scalar(0, 0, 0, 0));
        cv::line(rgba, {50, 200}, {550, 220}, cv::Scalar(0, 0, 0, 255), 4, cv::LINE_AA);
        const QString alpha = dir.filePath("alpha.png");
        QVERIFY(cv::imwrite(alpha.toStdString(), rgba));
        QCOMPARE(extractSketchStrokes(loadSketchImage(alpha.toStdString()).image).strokes.size(),
                 size_t(1));

        auto refused = [&](const std::string& bytes, const char* expected) {
            const QString path = dir.filePath("bad.bin");
            writeFile(path, bytes);
            try {
                loadSketchImage(path.toStdString());
            } catch (const FileFormatError& e) {
                QVERIFY2(std::string(e.what()).find(expected) != std::string::npos, e.what());
                return;
            }
            QFAIL(("accepted: " + std::string(expected)).c_str());
        };
        refused("", "empty");
        refused("solid 3d model\nfacet normal 0 0 1\n", "not an image");
        refused(
            std::string("\x89PNG\r\n\x1a\n", 8) + std::string("\0\0\0\rIHDR\0\0\0\0\0\0\0\0", 16),
            "empty (0");
        std::string huge("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16);
        huge += std::string("\x00\x01\x86\xa0\x00\x01\x86\xa0", 8);  // 100000 × 100000
        refused(huge + std::string(64, '\0'), "100000×100000");
        std::vector<uint8_t> png;
        cv::imencode(".png", img, png);
        refused(std::string(png.begin(), png.begin() + png.size() / 2), "damaged");
        // A JPEG cut off part way (issue 28: it decoded with its missing rows grey, and gave no
        // strokes or distorted ones without a word), baseline and progressive; cut anywhere
        // after its headers, and with junk where its end should be.
        for (const bool progressive : {false, true}) {
            std::vector<uint8_t> jpg;
            cv::imencode(".jpg", img, jpg, {cv::IMWRITE_JPEG_PROGRESSIVE, progressive ? 1 : 0});
            const std::string whole(jpg.begin(), jpg.end());
            for (const double share : {0.3, 0.6, 0.95})
                refused(whole.substr(0, size_t(share * double(whole.size()))), "stops before");
            refused(whole.substr(0, whole.size() - 2) + std::string(40, 'x'), "stops before");
            // The whole file, and the whole file with bytes after its end, still decode.
            for (const std::string& ok : {whole, whole + std::string(100, '\0')}) {
                const QString path = dir.filePath("ok.jpg");
                writeFile(path, ok);
                QCOMPARE(
                    extractSketchStrokes(loadSketchImage(path.toStdString()).image).strokes.size(),
                    size_t(2));
            }
        }
        try {
            loadSketchImage(dir.filePath("missing.png").toStdString());
            QFAIL("a missing file was accepted");
        } catch (const FileFormatError& e) {
            QVERIFY(std::string(e.what()).find("cannot open") != std::string::npos);
        }
    }

    void invalidParametersAreRefused() {
        const SketchImage img = toSketchImage(cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(255)));
        SketchExtractParams p;
        p.threshold = std::nan("");
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, extractSketchStrokes(img, p));
        p = {};
        p.maxGap = -1;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, extractSketchStrokes(img, p));
        SketchImage broken = img;
        broken.bgr.resize(7);
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, extractSketchStrokes(broken));
    }

    void thinningMatchesOpenCv() {
        // Random blobs, thick lines and single pixels: our border-only Zhang-Suen must give exactly
        // OpenCV's skeleton.
        cv::Mat mask = cv::Mat::zeros(300, 400, CV_8U);
        cv::RNG rng(12);
        for (int i = 0; i < 25; ++i)
            cv::line(mask, {rng.uniform(0, 400), rng.uniform(0, 300)},
                     {rng.uniform(0, 400), rng.uniform(0, 300)}, 255, rng.uniform(1, 12));
        for (int i = 0; i < 15; ++i)
            cv::circle(mask, {rng.uniform(0, 400), rng.uniform(0, 300)}, rng.uniform(1, 20), 255,
                       -1);
        for (int i = 0; i < 200; ++i)
            mask.at<uint8_t>(rng.uniform(0, 300), rng.uniform(0, 400)) = 255;
        // OpenCV never deletes pixels on the image's outer rim; we treat the outside as paper, so
        // ink touching the edge thins too. Compare on a page with an empty rim.
        mask.row(0).setTo(0), mask.row(mask.rows - 1).setTo(0), mask.col(0).setTo(0),
            mask.col(mask.cols - 1).setTo(0);
        cv::Mat reference;
        cv::ximgproc::thinning(mask, reference, cv::ximgproc::THINNING_ZHANGSUEN);
        const std::vector<uint8_t> ours = thinZhangSuen(
            std::vector<uint8_t>(mask.data, mask.data + mask.total()), mask.cols, mask.rows);
        int differ = 0;
        for (size_t i = 0; i < ours.size(); ++i)
            differ += (ours[i] != 0) != (reference.data[i] != 0);
        QCOMPARE(differ, 0);
        QVERIFY(cv::countNonZero(reference) > 1000);
    }

    void overlayPlacementRoundTrips() {
        OverlayPlacement pl{0.1, -0.05, 1.3, 0.5};
        for (auto p : {std::array<double, 2>{0, 0}, {123.5, 77}, {1599, 899}}) {
            const auto v = imageToViewport(pl, 1600, 900, 1000, 700, p);
            const auto back = viewportToImage(pl, 1600, 900, 1000, 700, v);
            QVERIFY(std::abs(back[0] - p[0]) < 1e-9 && std::abs(back[1] - p[1]) < 1e-9);
        }
        // At the default placement an image the viewport's size maps pixel centres to pixel
        // centres.
        const auto c = imageToViewport({}, 800, 600, 800, 600, {10, 20});
        QCOMPARE(c[0], 10.5);
        QCOMPARE(c[1], 20.5);
    }

    void resamplingKeepsEndsAndSpacing() {
        const auto r = resamplePolyline({{0, 0}, {10, 0}, {10, 7}}, 2.0);
        QCOMPARE(r.front(), (std::array<double, 2>{0, 0}));
        QCOMPARE(r.back(), (std::array<double, 2>{10, 7}));
        QCOMPARE(r.size(), size_t(10));  // 0,2,…,16 along 17 units, and the end
    }
};

QTEST_GUILESS_MAIN(TestSketchImage)
#include "test_sketch_image.moc"
