#include "io/open_raster.h"

#include <zlib.h>

#include <QBuffer>
#include <QDir>
#include <QImage>
#include <QtConcurrent/QtConcurrentMap>
#include <algorithm>

#include "errors.h"
#include "io/atomic_file.h"
#include "io/zip_archive.h"

namespace drapery {

namespace {

// A PNG of the rectangle (x0, y0, w, h) of an RGBA picture `stride` pixels wide: every row
// filtered by "Sub" (the difference from the pixel to its left, which turns a flat or smooth
// row into runs of zeros) and deflated at zlib's fastest level. Qt's writer (libpng) tries all
// five filters on every row: on an 8K layer that cost seconds, for a file a few per cent smaller.
std::string encodePng(const uint8_t* rgba, int stride, int x0, int y0, int w, int h) {
    const auto be32 = [](std::string& out, uint32_t v) {
        for (int s = 24; s >= 0; s -= 8) out += char((v >> s) & 0xff);
    };
    const auto chunk = [&](std::string& out, const char* type, const std::string& data) {
        be32(out, uint32_t(data.size()));
        const size_t start = out.size();
        out.append(type, 4);
        out += data;
        be32(out, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(out.data() + start),
                                 uInt(out.size() - start))));
    };
    std::string png("\x89PNG\r\n\x1a\n", 8);
    std::string ihdr;
    be32(ihdr, uint32_t(w));
    be32(ihdr, uint32_t(h));
    ihdr +=
        std::string("\x08\x06\x00\x00\x00", 5);  // 8 bits, RGBA, deflate, filter 0, no interlace
    chunk(png, "IHDR", ihdr);
    z_stream z{};
    if (deflateInit(&z, 1) != Z_OK) throw FileWriteError("cannot start a PNG");
    std::string idat;
    std::vector<uint8_t> row(size_t(w) * 4 + 1);
    std::vector<uint8_t> buffer(1 << 16);
    for (int y = 0; y < h; ++y) {
        const uint8_t* in = rgba + (size_t(y0 + y) * size_t(stride) + size_t(x0)) * 4;
        row[0] = 1;  // Sub
        for (size_t i = 0; i < size_t(w) * 4; ++i)
            row[i + 1] = uint8_t(in[i] - (i >= 4 ? in[i - 4] : 0));
        z.next_in = row.data();
        z.avail_in = uInt(row.size());
        const int flush = y + 1 == h ? Z_FINISH : Z_NO_FLUSH;
        do {
            z.next_out = buffer.data();
            z.avail_out = uInt(buffer.size());
            deflate(&z, flush);
            idat.append(reinterpret_cast<const char*>(buffer.data()), buffer.size() - z.avail_out);
        } while (z.avail_out == 0 || (flush == Z_FINISH && z.avail_in > 0));
    }
    if (h == 0) {
        z.avail_in = 0;
        z.next_out = buffer.data();
        z.avail_out = uInt(buffer.size());
        deflate(&z, Z_FINISH);
        idat.append(reinterpret_cast<const char*>(buffer.data()), buffer.size() - z.avail_out);
    }
    deflateEnd(&z);
    chunk(png, "IDAT", idat);
    chunk(png, "IEND", "");
    return png;
}

struct Crop {
    int x = 0, y = 0, w = 0, h = 0;
};

// The smallest rectangle holding every pixel of the layer that is not transparent (at least
// one pixel: an empty PNG is not a PNG).
Crop opaqueBox(const Picture& rgba, int width, int height) {
    int x0 = width, y0 = height, x1 = -1, y1 = -1;
    for (int y = 0; y < height; ++y) {
        const uint8_t* row = rgba.data() + size_t(y) * size_t(width) * 4;
        int first = -1, last = -1;
        for (int x = 0; x < width; ++x)
            if (row[4 * x + 3]) {
                if (first < 0) first = x;
                last = x;
            }
        if (first < 0) continue;
        x0 = std::min(x0, first), x1 = std::max(x1, last);
        y0 = std::min(y0, y), y1 = y;
    }
    if (x1 < 0) return {0, 0, 1, 1};
    return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

// Each layer's PNG (cropped to what it holds when `crop`, else whole), then the flattened
// picture's, encoded in parallel.
std::vector<std::string> encodeLayers(const std::vector<PictureLayer>& layers, int width,
                                      int height, const Picture& merged, bool crop,
                                      std::vector<Crop>* crops = nullptr) {
    const size_t n = size_t(width) * size_t(height) * 4;
    for (const PictureLayer& l : layers)
        if (l.rgba.size() != n)
            throw FileWriteError("layer '" + l.name + "' is not the picture's size");
    if (merged.size() != n) throw FileWriteError("the flattened picture is not its size");
    QList<int> jobs;
    for (int i = 0; i <= int(layers.size()); ++i) jobs.push_back(i);
    std::vector<Crop> boxes(layers.size() + 1, Crop{0, 0, width, height});
    const QList<std::string> png = QtConcurrent::blockingMapped(jobs, [&](int i) {
        const Picture& rgba = i < int(layers.size()) ? layers[size_t(i)].rgba : merged;
        if (crop && i < int(layers.size())) boxes[size_t(i)] = opaqueBox(rgba, width, height);
        const Crop& b = boxes[size_t(i)];
        return encodePng(rgba.data(), width, b.x, b.y, b.w, b.h);
    });
    if (crops) *crops = boxes;
    return {png.begin(), png.end()};
}

}  // namespace

const char* openRasterCompositeOp(BlendMode mode) {
    switch (mode) {
        case BlendMode::Multiply:
            return "svg:multiply";
        case BlendMode::Add:
            return "svg:plus";
        case BlendMode::Normal:
            break;
    }
    return "svg:src-over";
}

std::string encodeOpenRaster(const std::vector<PictureLayer>& layers, int width, int height,
                             const Picture& merged) {
    if (width <= 0 || height <= 0) throw FileWriteError("an OpenRaster picture needs a size");
    std::vector<Crop> crops;
    const std::vector<std::string> png = encodeLayers(layers, width, height, merged, true, &crops);
    const QImage flat(merged.data(), width, height, width * 4, QImage::Format_RGBA8888);
    const QImage small = (width > 256 || height > 256
                              ? flat.scaled(256, 256, Qt::KeepAspectRatio, Qt::SmoothTransformation)
                              : flat.copy())
                             .convertToFormat(QImage::Format_RGBA8888);
    const std::string thumbnail = encodePng(small.constBits(), int(small.bytesPerLine() / 4), 0, 0,
                                            small.width(), small.height());
    std::string stack =
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<image version=\"0.0.5\" w=\"" +
        std::to_string(width) + "\" h=\"" + std::to_string(height) + "\">\n <stack>\n";
    std::vector<std::string> names;
    for (size_t i = 0; i < layers.size(); ++i)
        names.push_back("data/layer" + std::to_string(i) + ".png");
    for (size_t k = layers.size(); k-- > 0;) {  // top first
        const PictureLayer& l = layers[k];
        stack += "  <layer name=\"" + QString::fromStdString(l.name).toHtmlEscaped().toStdString() +
                 "\" src=\"" + names[k] + "\" composite-op=\"" + openRasterCompositeOp(l.mode) +
                 "\" opacity=\"1.0\" visibility=\"" + (l.visible ? "visible" : "hidden") +
                 "\" x=\"" + std::to_string(crops[k].x) + "\" y=\"" + std::to_string(crops[k].y) +
                 "\"/>\n";
    }
    stack += " </stack>\n</image>\n";
    const std::string mimetype = "image/openraster";
    std::vector<ZipEntry> entries{{"mimetype", mimetype, false}, {"stack.xml", stack, true}};
    for (size_t i = 0; i < layers.size(); ++i) entries.push_back({names[i], png[i], false});
    entries.push_back({"mergedimage.png", png.back(), false});
    entries.push_back({"Thumbnails/thumbnail.png", thumbnail, false});
    return encodeZip(entries);
}

void writeLayerFolder(const std::string& folder, const std::vector<PictureLayer>& layers, int width,
                      int height, const Picture& merged) {
    const QString dir = QString::fromStdString(folder);
    if (!QDir().mkpath(dir)) throw FileWriteError("cannot make the folder " + folder);
    const std::vector<std::string> png = encodeLayers(layers, width, height, merged, false);
    for (size_t i = 0; i < layers.size(); ++i) {
        const PictureLayer& l = layers[i];
        QString name = QString("%1 %2%3%4.png")
                           .arg(i + 1, 2, 10, QChar('0'))
                           .arg(QString::fromStdString(l.name))
                           .arg(l.mode == BlendMode::Multiply ? " (multiply)"
                                : l.mode == BlendMode::Add    ? " (add)"
                                                              : "")
                           .arg(l.visible ? "" : " (hidden)");
        name.replace('/', '-');
        atomicWriteFile(QDir(dir).filePath(name).toStdString(), png[i]);
    }
    atomicWriteFile(QDir(dir).filePath("composite.png").toStdString(), png.back());
}

size_t writeLayers(LayerRenders&& renders, const std::string& oraPath, const std::string& folder) {
    const int w = renders.width, h = renders.height;
    // The flattened picture is the one the layers were split to stack to.
    const Picture merged = stackedPicture(renders);
    const std::vector<PictureLayer> layers = splitIntoLayers(std::move(renders));
    if (!oraPath.empty()) atomicWriteFile(oraPath, encodeOpenRaster(layers, w, h, merged));
    if (!folder.empty()) writeLayerFolder(folder, layers, w, h, merged);
    return layers.size();
}

}  // namespace drapery
