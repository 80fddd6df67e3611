// `raylab report DIR [DIR...] -o report.html` (docs/experiments.md "Report"): one offline HTML page from
// experiment folders (their experiment.json): provenance, tables, figures (SVG), images side by side per
// group with false-colour differences against their reference and zoomed crops, the checked claims and the
// references' noise floors. The files the page makes lie in <stem>_files/ beside it; the experiments' own
// images are referenced where they are, with paths relative to the page.
#pragma once

#include <string>
#include <vector>

namespace rl {

// Throws std::runtime_error naming the file: a folder without experiment.json, JSON that does not parse or
// lacks a field, an image or reference file that is missing.
void buildReport(const std::vector<std::string>& experimentDirs, const std::string& htmlPath);

}  // namespace rl
