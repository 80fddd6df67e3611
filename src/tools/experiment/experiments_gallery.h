// `raylab experiment gallery`: the README's gallery (docs/gallery/) and the report's test fixture.
#pragma once

namespace rl {

class ExperimentOutput;

void runGallery(ExperimentOutput& out);

}  // namespace rl
