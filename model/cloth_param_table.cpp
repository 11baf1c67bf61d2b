#include "cloth_param_table.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "errors.h"

namespace drapery {

namespace {

#define DRAPERY_FIELD(name)                              \
    [](const ClothParams& p) { return double(p.name); }, \
        [](ClothParams& p, double v) { p.name = decltype(p.name)(v); }

const std::vector<ClothParamSpec> kTable = {
    {"k", "--k", "k-value", "the spring stiffness k", "N/m",
     "Structural spring stiffness: larger is stiffer cloth with fewer folds "
     "(paper §3.1.1)",
     0, 1e7, true, false, false, DRAPERY_FIELD(k)},
    {"stretchRate", "--stretch", "Stretch rate", "the stretch rate", "",
     "Provot's limit: no spring longer than this times its rest length (paper §3.1.1)", 1, 10,
     false, false, false, DRAPERY_FIELD(stretchRate)},
    {"compressionLimit", "--compression", "Compression limit", "the compression limit", "",
     "No structural spring shorter than this times its rest length, so the cloth buckles into "
     "folds instead of shrinking; 0 turns it off",
     0, 1, false, true, false, DRAPERY_FIELD(compressionLimit)},
    {"bend", "--bend", "Bending", "the bending stiffness", "N/m",
     "Stiffness of the springs across two edges: larger keeps folds rounder and wider", 0, 1e7,
     false, false, false, DRAPERY_FIELD(bend)},
    {"damping", "--damping", "Damping", "damping", "",
     "Share of the velocity lost each step: larger settles sooner", 0, 1, false, true, false,
     DRAPERY_FIELD(damping)},
    {"friction", "--friction", "Friction", "friction", "",
     "Friction against the bodies and the ground: 0 slides, 1 sticks", 0, 1, false, false, false,
     DRAPERY_FIELD(friction)},
    {"windStrength", nullptr, "Wind", "the wind strength", "m/s",
     "Wind speed; Ctrl+drag in the view turns it", 0, 100, false, false, false,
     DRAPERY_FIELD(windStrength)},
    {"turbulence", "--turbulence", "Turbulence", "turbulence", "", "Relative strength of the gusts",
     0, 1, false, false, false, DRAPERY_FIELD(turbulence)},
    {"thickness", "--thickness", "Thickness", "the cloth thickness", "model units",
     "The least distance the cloth keeps from itself and from the bodies, in the mesh's units; "
     "0 takes a quarter of the mean edge length",
     0, 1e3, false, false, false, DRAPERY_FIELD(thickness)},
    {"metresPerUnit", nullptr, "Mesh units", "the model unit", "m",
     "The mesh's length unit in metres (the physics runs in metres)", 1e-6, 1e3, false, false,
     false, DRAPERY_FIELD(metresPerUnit)},
    {"steps", "--steps", "Frames per run", "the number of frames", "",
     "Frames of 1/60 s one run simulates", 1, 1e7, false, false, true, DRAPERY_FIELD(steps)},
};

#undef DRAPERY_FIELD

void require(bool ok, const std::string& message) {
    if (!ok) throw InvalidInputError(message);
}

}  // namespace

bool ClothParamSpec::accepts(double v) const {
    if (!std::isfinite(v)) return false;
    if (minOpen ? v <= min : v < min) return false;
    if (maxOpen ? v >= max : v > max) return false;
    return !integer || v == std::floor(v);
}

std::string ClothParamSpec::range() const {
    return std::string(minOpen ? "(" : "[") + messageNumber(min) + ", " + messageNumber(max) +
           (maxOpen ? ")" : "]");
}

std::string ClothParamSpec::refusal() const {
    return std::string(what) + " must be " + (integer ? "a whole number" : "a number") + " in " +
           range();
}

const std::vector<ClothParamSpec>& clothParamTable() {
    return kTable;
}

const ClothParamSpec& clothParam(std::string_view key) {
    for (const ClothParamSpec& s : kTable)
        if (key == s.key) return s;
    throw std::out_of_range("no cloth parameter " + std::string(key));
}

void checkClothParam(const ClothParamSpec& spec, double v) {
    require(spec.accepts(v), spec.refusal());
}

void validateClothParams(const ClothParams& p) {
    for (const ClothParamSpec& s : kTable) checkClothParam(s, s.get(p));
    require(finite(p.gravity) && p.gravity.norm() <= 100,
            "gravity must be a finite vector of at most 100 m/s²");
    require(finite(p.windDirection), "the wind direction must be finite");
    require(p.windStrength == 0 || p.windDirection.norm() > 0,
            "the wind needs a non-zero direction");
}

}  // namespace drapery
