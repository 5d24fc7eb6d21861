# SPDX-License-Identifier: MIT
# Read by cpack (CPACK_PROJECT_CONFIG_FILE) before it builds the packages.
if(CPACK_GENERATOR STREQUAL "DEB")
  # each package's description starts with its own summary line
  # (CPACK_COMPONENT_<C>_DESCRIPTION); CPackDeb would put the project's in front of both
  unset(CPACK_PACKAGE_DESCRIPTION_SUMMARY)
endif()
