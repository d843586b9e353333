// Checks of how the values of an engine description fit together (private to src/config):
// shaft geometry, positions and overlaps of cams and journals, unique names, firing order,
// lift tables (one closed, increasing period), undercut cams.
#pragma once

#include "engine_reader.h"

namespace valvetrain_hil::config::detail {

void validate_engine(const model::EngineParameters& e, const SourceMarks& marks,
                     Diagnostics& diag);

}  // namespace valvetrain_hil::config::detail
