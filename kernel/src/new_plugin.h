// SPDX-License-Identifier: MIT
// `xplore new env|explorer|learner NAME [DIR]`: a complete out-of-tree plugin project,
// written from the templates in kernel/templates/ (built into the kernel): CMake with
// find_package(xplore) and xplore_add_conformance_tests, a source that implements the
// interface in the simplest correct way, a README with Gymnasium's sections, and a
// manifest that runs it. It builds against an installed SDK and passes `xplore check` as
// it is.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace xplore::kernel {

// The kinds `xplore new` makes.
const std::vector<std::string>& plugin_kinds();

// The component id the project of `kind` registers for a plugin called `name`.
std::string new_component_id(const std::string& kind, const std::string& name);

// Writes the project into `dir` (made if missing) and returns the files it wrote; throws
// std::invalid_argument for an unknown kind, a name that is not a C identifier in lower
// case, or a folder that exists and holds anything.
std::vector<std::filesystem::path> write_plugin_project(const std::string& kind, const std::string& name,
                                                        const std::filesystem::path& dir);

}  // namespace xplore::kernel
