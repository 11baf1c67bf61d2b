#pragma once
// OpenRaster (.ora, version 0.0.5): a zip whose first entry, stored, is the mimetype
// "image/openraster", then stack.xml (the layers, top first, each with its blend mode as a
// composite-op), one PNG per layer under data/, the flattened picture (mergedimage.png) and a
// thumbnail of at most 256 pixels (Thumbnails/thumbnail.png). Krita, GIMP and MyPaint open it.
// Or the same layers as numbered PNG files in a folder.

#include <string>
#include <vector>

#include "io/picture_layers.h"

namespace drapery {

// The file's bytes. `merged` is the flattened picture (RGBA, width × height). The layers' PNGs
// are encoded in parallel. Throws FileWriteError.
std::string encodeOpenRaster(const std::vector<PictureLayer>& layers, int width, int height,
                             const Picture& merged);

// The OpenRaster name of a blend mode: svg:src-over, svg:multiply, svg:plus.
const char* openRasterCompositeOp(BlendMode mode);

// "01 Background.png", "02 Cloth colour.png", "03 Shading (multiply).png", ... bottom first,
// and "composite.png", into `folder` (made if missing), each written atomically. A name says
// its blend mode when it is not normal, and "(hidden)" for a layer the picture does not show.
// Throws FileWriteError.
void writeLayerFolder(const std::string& folder, const std::vector<PictureLayer>& layers, int width,
                      int height, const Picture& merged);

// Splits the pictures into layers (io/picture_layers.h) and writes them: OpenRaster to
// `oraPath` (if not empty), PNG files to `folder` (if not empty). Returns the number of layers.
// Throws FileWriteError.
size_t writeLayers(LayerRenders&& renders, const std::string& oraPath, const std::string& folder);

}  // namespace drapery
