#pragma once
// The one table of the cloth simulation's parameters (ClothParams, project_state.h): each scalar's
// project key, command-line flag, label, unit, tooltip and allowed range. The solver's validation,
// the project reader, drapery-cli's parser, the Simulation panel's widgets and the parameter
// command all take their limits from here, so a value one of them accepts the others accept too,
// and a value beyond a limit is refused everywhere with the same words.

#include <string>
#include <string_view>
#include <vector>

#include "project_state.h"

namespace drapery {

struct ClothParamSpec {
    const char* key;      // in the project's manifest ("cloth": {...})
    const char* flag;     // drapery-cli's option (null: set another way, as --wind x,y,z)
    const char* label;    // the panel's row
    const char* what;     // in messages: "the spring stiffness k"
    const char* unit;     // "N/m", "m/s", "" ...
    const char* tooltip;  // the panel's explanation
    double min, max;
    bool minOpen = false, maxOpen = false;  // open ends: the limit itself is refused
    bool integer = false;
    double (*get)(const ClothParams&);
    void (*set)(ClothParams&, double);

    bool accepts(double v) const;
    // "(0, 1e+07]", the way every message prints the range.
    std::string range() const;
    // "the spring stiffness k must lie in (0, 1e+07]"
    std::string refusal() const;
};

const std::vector<ClothParamSpec>& clothParamTable();
// The entry with this project key; throws std::out_of_range for an unknown one.
const ClothParamSpec& clothParam(std::string_view key);

// Throws InvalidInputError with spec.refusal() when v is not a number the spec accepts.
void checkClothParam(const ClothParamSpec& spec, double v);
// Every scalar against the table, then the vectors (gravity at most 100 m/s², a finite wind
// direction, non-zero when there is wind). Throws InvalidInputError naming the first problem.
void validateClothParams(const ClothParams& params);

}  // namespace drapery
