// The report folder of an identification (wmrid identify --report): identification.json,
// identification.txt and, per run, its figures, built from the request (the logs) and the result.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "wmrid/identification/pipeline.hpp"
#include "wmrid/report/plot.hpp"

namespace wmrid::report {

// Per fitted run its residuals ("<run>_equation_error.png") or the output error's shooting
// residuals and innovations ("<run>_output_error.png"); per run, fitted or held out, its
// simulations under the logged DAC input against the log ("<run>_simulation.png"). `result`
// must come from id::Identify(request).
std::vector<std::pair<std::string, plot::Figure>> IdentificationFigures(const id::IdentifyRequest& request,
                                                                        const id::IdentifyResult& result);

// Writes `folder` (created if missing): identification.json (`json_text`, the command's JSON),
// identification.txt (id::TextReport) and the figures above as PNG, each file whole, then
// renamed. Every figure is rendered before the first file is written, so a drawing failure
// leaves nothing behind.
void WriteIdentificationReport(const id::IdentifyRequest& request, const id::IdentifyResult& result,
                               const std::string& json_text, const std::string& folder);

}  // namespace wmrid::report
