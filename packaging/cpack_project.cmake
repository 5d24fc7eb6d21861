# Read by cpack (CPACK_PROJECT_CONFIG_FILE) before it builds the packages.
if(CPACK_GENERATOR STREQUAL "DEB")
  # each package's description starts with its own summary line
  # (CPACK_COMPONENT_<C>_DESCRIPTION); CPackDeb would put the project's in front of both
  unset(CPACK_PACKAGE_DESCRIPTION_SUMMARY)
  if(CPACK_XPLORE_NATIVE)
    message(WARNING "xplore: this build is compiled for this machine's CPU (XPLORE_NATIVE=ON, -march=native): "
                    "its packages may not run on other CPUs. For cluster nodes, configure a build with "
                    "-DXPLORE_NATIVE=OFF and package that.")
  endif()
endif()
