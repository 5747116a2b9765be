// SPDX-License-Identifier: Apache-2.0
// `followd --version`: version, revision, build type, architecture, linkage and library versions.
#include <Eigen/Core>
#include <cstdio>
#include <opencv2/core/version.hpp>

#include "app/cli.hpp"
#include "core/build_info.hpp"

namespace followd::app {

void print_version() {
  std::printf("followd %s (git %s)\n", build::kVersion, build::kGitRevision);
  std::printf("build: %s, %s, %s\n", build::kBuildType[0] ? build::kBuildType : "unspecified",
              build::kTargetArch, build::kStatic ? "static" : "dynamic");
  std::printf("opencv %s, eigen %d.%d.%d, yaml-cpp %s, libserial %s\n", CV_VERSION, EIGEN_WORLD_VERSION,
              EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, build::kYamlCppVersion, build::kLibSerialVersion);
}

}  // namespace followd::app
