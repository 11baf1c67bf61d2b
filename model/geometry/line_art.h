#pragma once
// The line-art layer of the fold reference image: silhouettes (edges between a face turned toward
// the viewer and one turned away), open borders (hems, openings), creases (dihedral angle above a
// threshold), the ridges and valleys of the cloth's own shape (crest lines, curvature.h: the
// folds of a drape, sketched or not) and the ridges of sketched folds, coloured by polarity. In 3D
// for the view, and as visible 2D paths for SVG: each line is sampled every couple of pixels and a
// sample is kept when the first surface a ray from the camera meets is the line itself (hidden-line
// removal by ray casting against a TriangleBvh).
//
// Cost: O(E) for the 3D lines over E edges; O(S log F) for S samples of the visible paths.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/curvature.h"
#include "geometry/triangle_bvh.h"
#include "project_state.h"

namespace drapery {

// BodyOutline: the outline of the bodies the cloth hangs on (surfaceOutline), a layer of its own
// in layered exports.
enum class LineKind {
    Silhouette,
    Border,
    Crease,
    ConvexRidge,
    ConcaveRidge,
    Ridge,
    Valley,
    BodyOutline
};

struct LineArtParams {
    double creaseAngle = 40.0;  // degrees between face normals that make an edge a crease
    bool silhouettes = true;
    bool borders = true;
    bool creases = true;
    bool foldRidges = true;
    bool drapeLines = true;  // ridges and valleys from curvature
    bool operator==(const LineArtParams&) const = default;
};

// The lines a document's render settings ask for.
LineArtParams lineArtParams(const RenderSettings& render);

struct LineSegment3 {
    Vec3 a, b;
    LineKind kind = LineKind::Silhouette;
    // How strong the line is where it is, as a hand-drawn line's width shows it: 1 for every
    // line but the drape's ridges and valleys, whose weight is their curvature there over the
    // median of all their curvatures, within [0.5, 2].
    float weight = 1;
};

// Lines of the mesh as seen from `viewer` (a camera position). Editable folds give their chain;
// baked ones their stroke, moved onto the surface.
// `crests`, when given, are the mesh's crest lines already found (they do not depend on the
// view: a view keeps them while the camera moves); else they are found here.
std::vector<LineSegment3> lineArtSegments(const ClothMesh& mesh, const std::vector<Fold>& folds,
                                          const Vec3& viewer, const LineArtParams& params = {},
                                          const TriangleBvh* bvh = nullptr,
                                          const std::vector<CrestLine>* crests = nullptr);

struct LinePath {
    std::vector<std::array<double, 2>> points;  // viewport pixels, (0, 0) the top-left corner
    LineKind kind = LineKind::Silhouette;
    float weight = 1;  // its segments' weight, mean over its length (the SVG's stroke width)
};

// The outline of a triangle surface seen from `viewer`: its edges between a triangle turned to
// the viewer and one turned away, and its open edges, as segments of `kind`. Triangles are
// counter-clockwise seen from outside. O(T).
std::vector<LineSegment3> surfaceOutline(const std::vector<Vec3>& points,
                                         const std::vector<std::array<uint32_t, 3>>& triangles,
                                         const Vec3& viewer, LineKind kind);

// The parts of the segments the camera sees past `occluders` (tested every 2 px of their
// projection on a viewport of this size), as segments of the same kind and weight. Throws
// InvalidInputError for an invalid camera or viewport.
std::vector<LineSegment3> visibleSegments(const std::vector<LineSegment3>& segments,
                                          const TriangleBvh& occluders, const CameraState& camera,
                                          double viewportWidth, double viewportHeight);

// The visible parts of the lines through the camera, chained into polylines. Throws
// InvalidInputError for an invalid camera or viewport.
std::vector<LinePath> visibleLineArt(const ClothMesh& mesh, const std::vector<Fold>& folds,
                                     const CameraState& camera, double viewportWidth,
                                     double viewportHeight, const LineArtParams& params = {});

// Paths as an illustrator traces them (visibleLineArt ends with this): pieces of one kind whose
// ends lie within 3 px joined, shortest gap first (visibility and the mesh's edges break an
// outline into many); a line drawn twice made one (where a path runs within 3 px of a longer one
// of its kind and along it, until they part by 6 px, that run of it is dropped: a fold seen
// edge-on turns the surface twice and gives two contours a pixel or two apart), and the pieces
// left joined again (within 6 px where a run was cut off); scraps under 4 px dropped (a
// silhouette or hem flickering in and out of view along a fold; sketched folds' lines, what the
// user drew, are kept however short), then each path smoothed in
// screen space (two passes of ¼ ½ ¼, the ends kept), which takes the mesh's zig-zag out.
// O(P log P + L) for P paths L pixels long.
void tidyLinePaths(std::vector<LinePath>& paths);

// How each kind of line is drawn, and its layer in exports (SVG groups, OpenRaster layers).
struct LineStyle {
    LineKind kind;
    const char* id;     // SVG group id
    const char* title;  // layer name
    std::array<uint8_t, 3> rgb;
    double svgWidth;  // stroke width in the SVG, pixels
};
// Every kind, in drawing order (outlines first, sketched folds last, on top).
const std::array<LineStyle, 8>& lineStyles();
const LineStyle& lineStyle(LineKind kind);

// An SVG document of the paths (outlines dark, convex ridges red, concave blue), one group per
// kind so illustrators can hide or recolour a layer; a path's stroke width is its kind's times
// its weight.
std::string lineArtSvg(const std::vector<LinePath>& paths, double width, double height);

}  // namespace drapery
